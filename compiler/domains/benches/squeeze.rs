//! Squeeze planning on random n-gons (star-shaped, see
//! `geometry::random_polygon`): sensorless plans for n = 10, 100 and 1000
//! and a 16-bin sensing plan for n = 100, frictionless.

use criterion::{criterion_group, criterion_main, Criterion};
use gwn_domains::part::geometry::random_polygon;
use gwn_domains::part::Part;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::{mechanics, SensorSpec, SqueezeTask};
use gwn_domains::task::Task;
use gwn_planner::search::Options;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn task(n: usize, sensor: Option<SensorSpec>) -> SqueezeTask {
    let points = random_polygon(n, 40.0, &mut ChaCha8Rng::seed_from_u64(n as u64));
    let part = Part::new(points, None, None, |m| TaskError {
        file: "bench".into(),
        line: 0,
        column: 0,
        message: m,
    })
    .expect("random polygons are valid");
    SqueezeTask {
        name: format!("random-{n}-gon"),
        period: mechanics::period(part.symmetry),
        part,
        friction: 0.0,
        sensor,
        prior: Default::default(),
        release: false,
        contact: gwn_domains::squeeze::mechanics::Contact::default(),
    }
}

fn squeeze(c: &mut Criterion) {
    let sixteen = SensorSpec {
        tolerance_mm: 1.0,
        bins: 16,
        variable: false,
        counts_per_mm: 1000.0,
    };
    let cases = [
        ("sensorless_10", task(10, None)),
        ("sensorless_100", task(100, None)),
        ("sensorless_1000", task(1000, None)),
        ("sensing16_100", task(100, Some(sixteen))),
    ];
    let mut group = c.benchmark_group("plan_squeeze");
    group.sample_size(10);
    for (name, t) in &cases {
        let s = t
            .compile(&Options::default(), &mut |_| {})
            .expect("plan")
            .summary;
        let st = t;
        eprintln!(
            "{name}: hull {} vertices, worst case {:?} steps, {} belief nodes",
            st.part.hull.len(),
            s.worst_case_steps,
            s.stats.belief_nodes
        );
        group.bench_function(*name, |b| {
            b.iter(|| t.compile(&Options::default(), &mut |_| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, squeeze);
criterion_main!(benches);
