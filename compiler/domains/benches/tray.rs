//! Tray planning with four beams on random star-shaped n-gons (see
//! `geometry::random_polygon`) in the batch's default tray: n = 12 and 50,
//! with sensing (the targets: 100 ms and 2 s).

use criterion::{criterion_group, criterion_main, Criterion};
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
        let tt = &t;
        let s = t
            .compile(&Options::default(), &mut |_| {})
            .expect("plan")
            .summary;
        let model = TrayModel::new(tt, true);
        eprintln!(
            "beams4_{n}: hull {} vertices, {} poses, {} tilt classes ({} kept), worst case {:?} steps, {} belief nodes",
            tt.part.hull.len(),
            model.poses.len(),
            model.classes,
            model.azimuths.len(),
            s.worst_case_steps,
            s.belief_nodes
        );
        group.bench_function(format!("beams4_{n}"), |b| {
            b.iter(|| t.compile(&Options::default(), &mut |_| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, tray);
criterion_main!(benches);
