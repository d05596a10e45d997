//! How planning grows with the parts and beam places the state holds
//! (issue 21): planning time, states and table size of identification
//! among 2, 4, 8 and 16 L-shaped parts, and of sensor design over 2 to 16
//! places of one beam. Ignored by default; the figures in
//! the README (section "Several parts, sensor design and calibration") come from
//! `cargo test --release -p gwn-domains --test tray_speed -- --ignored --nocapture`.

use gwn_domains::part::Part;
use gwn_domains::task::Task;
use gwn_domains::tray::mechanics::{Wall, WALLS};
use gwn_domains::tray::placement::{Placement, When};
use gwn_domains::tray::several::SetPart;
use gwn_domains::tray::{Beam, GoalKind, Goals, SetGoal, TraySet, TrayTask};
use gwn_planner::search::Options;
use gwn_runtime::tray::{TrayConfig, DEFAULT_SERVO};
use std::time::Instant;

/// A 300 x 240 mm tray with a beam along each wall: south and west at
/// `d` mm, north and east 16 mm farther.
fn base(part: Part, d: [f64; 2]) -> TrayTask {
    TrayTask {
        name: "speed".into(),
        part,
        width: 300.0,
        height: 240.0,
        wall_friction: 0.3,
        tilt_deg: 10.0,
        bottom_friction: 0.0,
        tilt_given: true,
        beams: WALLS
            .iter()
            .map(|w| {
                let off = if matches!(w, Wall::North | Wall::East) {
                    16.0
                } else {
                    0.0
                };
                Beam {
                    wall: *w,
                    near: d[0] + off,
                    far: d[1] + off,
                }
            })
            .collect(),
        start: WALLS.to_vec(),
        goal: GoalKind::Pose,
        rig: TrayConfig::new(10.0, 500, DEFAULT_SERVO),
    }
}

/// `n` L-shaped parts like the Allen wrench (6 mm thick, a 20 mm short
/// arm), the `k`-th with a long arm of `30 + 3k` mm.
fn parts(n: usize) -> Vec<Part> {
    (0..n)
        .map(|k| {
            let a = 30.0 + 3.0 * k as f64;
            let v = [[0., 0.], [a, 0.], [a, 6.], [6., 6.], [6., 20.], [0., 20.]];
            Part::new(
                v.iter()
                    .map(|p| nalgebra::Vector2::new(p[0], p[1]))
                    .collect(),
                None,
                None,
                |m| panic!("{m}"),
            )
            .unwrap()
        })
        .collect()
}

/// Plans `t`: (seconds, states, worst case, table bytes).
fn measure(t: &TraySet) -> (f64, usize, Option<u32>, usize) {
    let states = t.model(true).finite.states.len();
    let start = Instant::now();
    let options = Options {
        max_nodes: 500_000,
        ..Options::default()
    };
    let c = t.compile(&options, &mut |_| {});
    let secs = start.elapsed().as_secs_f64();
    match c {
        Ok(c) => (
            secs,
            states,
            c.summary.worst_case_steps,
            c.table.map_or(0, |b| b.len()),
        ),
        // The node limit: reported as no plan, the time as spent.
        Err(_) => (secs, states, None, 0),
    }
}

#[test]
#[ignore = "prints figures; run in release"]
fn planning_time_and_table_size_grow_with_the_parts_and_places() {
    println!("parts | states | worst case | table bytes | plan s");
    for n in [2, 4, 8, 16] {
        let ps = parts(n);
        let t = TraySet {
            base: base(ps[0].clone(), [22.0, 26.0]),
            names: (0..n).map(|k| format!("P{k}")).collect(),
            parts: ps
                .into_iter()
                .enumerate()
                .map(|(identity, part)| SetPart { identity, part })
                .collect(),
            goal: Goals::Set(SetGoal::Identify),
            placement: None,
            confusable: None,
        };
        let (s, states, worst, bytes) = measure(&t);
        println!("{n} | {states} | {worst:?} | {bytes} | {s:.3}");
    }
    println!("places | states | worst case | table bytes | plan s");
    let wrench = gwn_domains::part::Part::new(
        [
            [0., 0.],
            [50., 0.],
            [50., 6.],
            [6., 6.],
            [6., 20.],
            [0., 20.],
        ]
        .iter()
        .map(|p| nalgebra::Vector2::new(p[0], p[1]))
        .collect(),
        None,
        None,
        |m| panic!("{m}"),
    )
    .unwrap();
    for n in [2, 4, 8, 16] {
        let places: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let d = 4.0 + 40.0 * k as f64 / (n - 1) as f64;
                [d, d + 4.0]
            })
            .collect();
        let mut b = base(wrench.clone(), [10.0, 14.0]);
        b.beams.retain(|x| x.wall != Wall::North);
        let t = TraySet {
            base: b,
            names: Vec::new(),
            parts: vec![SetPart {
                identity: 0,
                part: wrench.clone(),
            }],
            goal: Goals::One(GoalKind::Pose),
            placement: Some(Placement {
                beam: 0,
                places,
                when: When::First,
            }),
            confusable: None,
        };
        let (s, states, worst, bytes) = measure(&t);
        println!("{n} | {states} | {worst:?} | {bytes} | {s:.3}");
    }
}
