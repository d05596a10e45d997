//! Tray planning with four beams on random star-shaped n-gons (see
//! `geometry::random_polygon`) in the batch's default tray: n = 12 and 50,
//! with sensing (the targets: 100 ms and 2 s).

use criterion::{criterion_group, Criterion};
use gwn_domains::part::Part;
use gwn_domains::task::Task;
use gwn_domains::tray::batch::default_tray;
use gwn_domains::tray::{TrayModel, TrayTask};
use gwn_planner::search::Options;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The first orientable random n-gon from `seed` on.
fn task(n: usize, seed: u64) -> TrayTask {
    let base = default_tray().expect("the default tray is valid");
    for s in seed.. {
        let Some(part) = Part::random(n, 18.75, &mut ChaCha8Rng::seed_from_u64(s)) else {
            continue;
        };
        let t = TrayTask {
            name: format!("random-{n}-gon"),
            part,
            ..base.clone()
        };
        let solvable = t
            .compile(&Options::default(), &mut |_| {})
            .map(|c| c.summary.solvable)
            .unwrap_or(false);
        if solvable {
            return t;
        }
    }
    unreachable!("the seeds run out")
}

fn tray(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_tray");
    group.sample_size(10);
    for n in [12, 50] {
        let t = task(n, n as u64);
        eprintln!("beams4_{n}: {}", figures(&t, 1));
        group.bench_function(format!("beams4_{n}"), |b| {
            b.iter(|| t.compile(&Options::default(), &mut |_| {}))
        });
    }
    group.finish();
}

/// A task's model and plan, with the median and worst of `runs` plans.
fn figures(t: &TrayTask, runs: usize) -> serde_json::Value {
    let mut ms: Vec<f64> = (0..runs)
        .map(|_| {
            let start = std::time::Instant::now();
            std::hint::black_box(t.compile(&Options::default(), &mut |_| {}).ok());
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    let s = t
        .compile(&Options::default(), &mut |_| {})
        .expect("plan")
        .summary;
    let model = TrayModel::new(t, true);
    serde_json::json!({
        "vertices": t.part.vertices.len(),
        "hull": t.part.hull.len(),
        "poses": model.poses.len(),
        "classes": model.classes,
        "kept": model.azimuths.len(),
        "steps": s.worst_case_steps,
        "belief_nodes": s.stats.belief_nodes,
        "runs": runs,
        "median_ms": ms[runs / 2],
        "worst_ms": ms[runs - 1],
    })
}

criterion_group!(benches, tray);

fn main() {
    // cargo xtask figures wants the figures only: 11 plans of each part.
    match std::env::var_os("GWN_BENCH_JSON") {
        None => {
            benches();
            Criterion::default().configure_from_args().final_summary();
        }
        Some(path) => {
            let rows: Vec<_> = [12, 50]
                .into_iter()
                .map(|n| figures(&task(n, n as u64), 11))
                .collect();
            let text = serde_json::to_string_pretty(&rows).expect("JSON");
            std::fs::write(&path, text).expect("GWN_BENCH_JSON is writable");
        }
    }
}
