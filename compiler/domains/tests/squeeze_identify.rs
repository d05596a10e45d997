//! Squeeze tasks with several parts: planning, the independent check and
//! the simulator (issue 21).

use gwn_domains::part::geometry::Vec2;
use gwn_domains::part::Part;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::mechanics::period;
use gwn_domains::squeeze::several::{GoalKind, SeveralTask, Shape};
use gwn_domains::squeeze::SensorSpec;
use gwn_domains::task::Task;
use gwn_planner::search::Options;
use gwn_runtime::Plan;

fn shape(name: &str, pts: &[(f64, f64)]) -> Shape {
    let part = Part::new(
        pts.iter().map(|(x, y)| Vec2::new(*x, *y)).collect(),
        None,
        None,
        |m| TaskError {
            file: "test".into(),
            line: 0,
            column: 0,
            message: m,
        },
    )
    .unwrap();
    Shape {
        name: name.into(),
        period: period(part.symmetry),
        part,
    }
}

fn three() -> Vec<Shape> {
    vec![
        shape("triangle", &[(0.0, 0.0), (50.0, 0.0), (12.0, 30.0)]),
        shape(
            "rectangle",
            &[(0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0)],
        ),
        shape(
            "quad",
            &[(24.1, 21.2), (-23.6, 26.0), (-25.7, -5.7), (0.9, -29.6)],
        ),
    ]
}

fn sensor(bins: u8) -> SensorSpec {
    SensorSpec {
        tolerance_mm: 1.0,
        bins,
        variable: false,
        counts_per_mm: 1000.0,
    }
}

#[test]
fn scratch() {
    for kind in [
        GoalKind::Identify,
        GoalKind::IdentifyOrientation,
        GoalKind::Orientation,
    ] {
        let t = SeveralTask::new("three".into(), three(), Some(sensor(16)), kind, false, None);
        let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
        println!(
            "{kind:?} {:?} {:?} rejected {:?}",
            c.summary.worst_case_steps, c.summary.reason, c.summary.rejected
        );
        if let Some(table) = &c.table {
            let plan = Plan::parse(table).unwrap();
            let (v, _) = t.verify(&plan);
            println!(
                "verify {} {:?}",
                v.ok,
                &v.problems[..v.problems.len().min(5)]
            );
        }
    }
}

#[test]
fn scratch2() {
    let t = SeveralTask::new(
        "three".into(),
        three(),
        None,
        GoalKind::Identify,
        false,
        None,
    );
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    println!("{:?} {:?}", c.summary.solvable, c.summary.reason);
    let mut s = sensor(16);
    s.tolerance_mm = 8.0;
    let t = SeveralTask::new(
        "three".into(),
        three(),
        Some(s),
        GoalKind::Identify,
        false,
        None,
    );
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    println!("{:?} {:?}", c.summary.solvable, c.summary.reason);
    let mut s = sensor(16);
    s.tolerance_mm = 3.0;
    let t = SeveralTask::new(
        "three".into(),
        three(),
        Some(s),
        GoalKind::Identify,
        false,
        None,
    );
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    println!(
        "{:?} {:?} {:?}",
        c.summary.solvable, c.summary.reason, c.summary.worst_case_steps
    );
}
