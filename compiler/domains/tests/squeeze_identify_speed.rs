//! Planning time and table size of squeeze identification against the
//! number of parts (issue 21's speed figures). Ignored by default; run
//! `cargo test --release -p gwn-domains --test squeeze_identify_speed -- --ignored --nocapture`.

use gwn_domains::part::Part;
use gwn_domains::squeeze::mechanics::period;
use gwn_domains::squeeze::several::model::worst_sensings;
use gwn_domains::squeeze::several::{GoalKind, SeveralTask, Shape};
use gwn_domains::squeeze::SensorSpec;
use gwn_domains::task::Task;
use gwn_planner::search::Options;
use gwn_runtime::Plan;
use rand::SeedableRng;
use std::time::Instant;

/// `n` random 6-gons of radius 30 mm, named P0, P1, ...
fn parts(n: usize, seed: u64) -> Vec<Shape> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        if let Some(part) = Part::random(6, 30.0, &mut rng) {
            out.push(Shape {
                name: format!("P{}", out.len()),
                identity: out.len(),
                period: period(part.symmetry),
                part,
            });
        }
    }
    out
}

#[test]
#[ignore]
fn planning_time_against_the_number_of_parts() {
    let sensor = SensorSpec {
        tolerance_mm: 0.1,
        bins: 32,
        variable: false,
        counts_per_mm: 1000.0,
    };
    println!("parts kind states method steps sensings table_bytes plan_ms verified");
    for n in [2, 4, 8, 16] {
        for kind in [GoalKind::Identify, GoalKind::IdentifyOrientation] {
            let t = SeveralTask::new(
                format!("random-{n}"),
                parts(n, 7),
                Some(sensor.clone()),
                kind,
                false,
                None,
            );
            let start = Instant::now();
            let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let states = gwn_domains::squeeze::several::model::Model::new(&t)
                .unwrap()
                .states
                .len();
            match &c.table {
                Some(table) => {
                    let plan = Plan::parse(table).unwrap();
                    println!(
                        "{n} {} {states} {} {} {} {} {ms:.1} {}",
                        kind.name(),
                        c.summary.method,
                        c.summary.worst_case_steps.unwrap_or(0),
                        worst_sensings(&plan),
                        table.len(),
                        c.summary.checked
                    );
                }
                None => println!(
                    "{n} {} {states} none: {}",
                    kind.name(),
                    c.summary.reason.as_deref().unwrap_or("")
                ),
            }
        }
    }
}
