//! Squeeze tasks with several parts: planning, the independent check and
//! the simulator (issue 21).

use gwn_domains::part::geometry::Vec2;
use gwn_domains::part::Part;
use gwn_domains::simulate::Nature;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::mechanics::period;
use gwn_domains::squeeze::several::model::worst_sensings;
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
        identity: 0,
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

/// A task of `shapes`, each its own part (numbered in order).
fn task(mut shapes: Vec<Shape>, sensor: Option<SensorSpec>, kind: GoalKind) -> SeveralTask {
    for (k, s) in shapes.iter_mut().enumerate() {
        s.identity = k;
    }
    SeveralTask::new("t".into(), shapes, sensor, kind, false, None)
}

fn plan(t: &SeveralTask) -> Vec<u8> {
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(c.summary.checked, "{:?}", c.summary.rejected);
    c.table.expect("a winning strategy")
}

/// One of three parts is told apart, within Rao & Goldberg's bound of n
/// measurements, and the independent check passes the table for every
/// goal kind; a plan that orients is longer than one that only
/// identifies.
#[test]
fn three_parts_are_identified_within_rao_and_goldbergs_bound() {
    let mut steps = Vec::new();
    for kind in [
        GoalKind::Identify,
        GoalKind::IdentifyOrientation,
        GoalKind::Orientation,
    ] {
        let t = task(three(), Some(sensor(16)), kind);
        let table = plan(&t);
        let p = Plan::parse(&table).unwrap();
        let (v, _) = t.verify(&p);
        assert!(v.ok, "{kind:?}: {:?}", v.problems);
        assert!(worst_sensings(&p) <= 3, "{kind:?}");
        steps.push(v.worst_case_steps);
    }
    assert!(steps[0] < steps[1], "{steps:?}");
}

/// The table's goals name the parts: checked against a task whose parts
/// carry each other's names, the same table fails.
#[test]
fn verify_refuses_a_table_whose_goals_name_the_wrong_part() {
    let t = task(three(), Some(sensor(16)), GoalKind::Identify);
    let table = plan(&t);
    let p = Plan::parse(&table).unwrap();
    let mut swapped = three();
    swapped[0].name = "rectangle".into();
    swapped[1].name = "triangle".into();
    let wrong = task(swapped, Some(sensor(16)), GoalKind::Identify);
    let (v, _) = wrong.verify(&p);
    assert!(!v.ok);
    assert!(
        v.problems
            .iter()
            .any(|m| m.contains("which says part \"triangle\"")),
        "{:?}",
        v.problems
    );
}

/// Simulated runs end at a goal naming the true part (and, orienting,
/// holding it as the goal says), under random and every nature.
#[test]
fn simulated_runs_end_knowing_the_true_part() {
    for kind in [GoalKind::Identify, GoalKind::IdentifyOrientation] {
        let t = task(three(), Some(sensor(16)), kind);
        let table = plan(&t);
        let p = Plan::parse(&table).unwrap();
        for nature in [Nature::Random, Nature::Every] {
            let r = t.simulate(&p, &nature, 600, 1).unwrap();
            assert_eq!(r.successes, r.trials, "{kind:?} {:?}", r.first_failure);
            assert!(r.trials >= 300);
        }
    }
}

/// Without a sensor nothing tells the parts apart: no winning strategy,
/// said in the parts' names.
#[test]
fn without_a_sensor_identification_is_refused() {
    let t = task(three(), None, GoalKind::Identify);
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(c.table.is_none());
    let why = c.summary.reason.unwrap();
    assert!(
        why.contains("\"triangle\"") && why.contains("[sensor]"),
        "{why}"
    );
}

/// Two equilateral triangles 0.5 mm apart in side: every stable width of
/// one reads like the other's within a 1 mm tolerance, so no plan can tell
/// them apart; with a 0.05 mm tolerance one can.
#[test]
fn parts_whose_widths_read_alike_are_refused() {
    let tri = |name: &str, side: f64| {
        let h = side * 3f64.sqrt() / 2.0;
        shape(name, &[(0.0, 0.0), (side, 0.0), (side / 2.0, h)])
    };
    let pair = || vec![tri("small", 30.0), tri("large", 30.5)];
    let t = task(pair(), Some(sensor(16)), GoalKind::Identify);
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(c.table.is_none());
    let why = c.summary.reason.unwrap();
    assert!(
        why.contains("\"small\" and \"large\" cannot be told apart"),
        "{why}"
    );
    let mut fine = sensor(16);
    fine.tolerance_mm = 0.05;
    let t = task(pair(), Some(fine), GoalKind::Identify);
    let table = plan(&t);
    assert!(t.verify(&Plan::parse(&table).unwrap()).0.ok);
}

/// The physics validation draws the true part for every case and run; the
/// shipped kind of plan identifies and orients the part in rapier2d too.
#[test]
fn the_physics_validation_draws_the_true_part() {
    let t = task(three(), Some(sensor(16)), GoalKind::IdentifyOrientation);
    let s = gwn_domains::report::Settings {
        cases: 30,
        random_parts: false,
        plan_trials: 12,
        seed: 7,
        governor: true,
        whole_class: false,
        tilt_noise_deg: 0.0,
        tilt_magnitude_noise_deg: 0.0,
        servo_deg_per_s: 0.0,
        servo_accel_deg_per_s2: 0.0,
        servo_backlash_deg: 0.0,
        angle_noise_deg: None,
    };
    let (v, what) = t.validate(&s, &mut |_, _, _| {}).unwrap();
    assert_eq!(what, "squeezes");
    assert_eq!(v.cases, 30);
    assert!(v.agreement > 0.9, "{:?}", v.disagreements);
    assert_eq!(v.plan_success, Some(1.0), "{:?}", v.plan_failures);
    // Every run drew its part; every one ended naming it.
    let id = v.identification.expect("the plan names parts");
    assert_eq!((id.runs, id.right), (12, 12));
}

/// Symmetric parts, whose circles are π/2 (a square) and π/3 (an
/// equilateral triangle): the model turns jaw angles into each part's own
/// ticks, and the check (on the hull, not those ticks) passes the plan.
#[test]
fn symmetric_parts_are_identified_and_oriented() {
    let h = 30.0 * 3f64.sqrt() / 2.0;
    let shapes = vec![
        shape(
            "square",
            &[(0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0)],
        ),
        shape("equilateral", &[(0.0, 0.0), (30.0, 0.0), (15.0, h)]),
        shape(
            "rectangle",
            &[(0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0)],
        ),
    ];
    assert_eq!(shapes[0].part.symmetry, 4);
    assert_eq!(shapes[1].part.symmetry, 3);
    let t = task(shapes, Some(sensor(16)), GoalKind::IdentifyOrientation);
    let table = plan(&t);
    let p = Plan::parse(&table).unwrap();
    let (v, _) = t.verify(&p);
    assert!(v.ok, "{:?}", v.problems);
    let r = t.simulate(&p, &Nature::Every, 2000, 3).unwrap();
    assert_eq!(r.successes, r.trials, "{:?}", r.first_failure);
}
