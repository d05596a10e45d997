//! The planners for large squeeze parts against the exact search, on
//! random parts: Goldberg's interval method (sensorless) gives the same
//! worst case wherever the search finishes, the bounded construction with
//! sensing is never worse than sensorless and rarely worse than the search,
//! with friction the interval method on arcs is never longer than the
//! friction search and meets its lower bound on most parts, the bounded
//! construction with friction and sensing is never worse than sensorless,
//! and every plan passes `verify`.

use gwn_domains::part::geometry::random_polygon;
use gwn_domains::part::Part;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::{mechanics, sensing, SensorSpec, SqueezeDomain, SqueezeTask};
use gwn_domains::task::Task;
use gwn_planner::search::{solve, Options, SearchError, Strategy};
use gwn_runtime::Plan;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn random_task(n: usize, seed: u64) -> Option<SqueezeTask> {
    random_sensing_task(n, seed, None)
}

fn random_sensing_task(n: usize, seed: u64, sensor: Option<SensorSpec>) -> Option<SqueezeTask> {
    random_friction_task(n, seed, 0.0, sensor)
}

fn random_friction_task(
    n: usize,
    seed: u64,
    friction: f64,
    sensor: Option<SensorSpec>,
) -> Option<SqueezeTask> {
    let points = random_polygon(n, 40.0, &mut ChaCha8Rng::seed_from_u64(seed));
    let part = Part::new(points, None, None, |m| TaskError {
        file: "random".into(),
        line: 0,
        column: 0,
        message: m,
    })
    .ok()?;
    Some(SqueezeTask {
        name: format!("random-{n}-{seed}"),
        period: mechanics::period(part.symmetry),
        part,
        friction,
        sensor,
        prior: Default::default(),
        release: false,
        contact: gwn_domains::squeeze::mechanics::Contact::default(),
    })
}

/// The strategy, encoded as `gwn plan` would, passes `verify`.
fn assert_verified<'a>(
    t: &SqueezeTask,
    d: &SqueezeDomain<'a>,
    strategy: &Strategy<SqueezeDomain<'a>>,
) {
    let table =
        gwn_planner::encode::encode(d, gwn_runtime::DomainKind::Squeeze, 1, strategy).unwrap();
    // With its gripper section, as `gwn plan` writes it.
    let table = gwn_domains::squeeze::grasps::gripper_section(t, &table).unwrap();
    let (verdict, _) = t.verify(&Plan::parse(&table).unwrap());
    assert!(verdict.ok, "{}: {:?}", t.name, verdict.problems);
}

#[test]
fn intervals_match_the_exact_search_and_verify() {
    let (mut compared, mut verified) = (0, 0);
    for n in [3, 4, 5, 6, 7, 8, 10, 12, 16, 20, 30, 45, 60, 100] {
        for seed in 0..24 {
            let Some(t) = random_task(n, 1000 * n as u64 + seed) else {
                continue;
            };
            let d = SqueezeDomain::new(&t);
            let found = d
                .by_intervals()
                .expect("the method applies without friction");
            let fast = found.strategy.as_ref().map(|s| s.worst_case());
            let lower = found.lower_bound.expect("a lower bound");
            assert!(
                fast.is_some_and(|f| lower <= f),
                "{}: {lower} > {fast:?}",
                t.name
            );
            assert_eq!(found.proven_shortest, fast == Some(lower));
            let options = Options {
                max_nodes: 100_000,
                ..Options::default()
            };
            match solve(&d, &options) {
                Ok(s) => {
                    assert_eq!(fast, s.worst_case(), "{}: intervals vs search", t.name);
                    compared += 1;
                }
                // Too large for the search: nothing to compare.
                Err(e) => assert!(matches!(e, SearchError::TooLarge { .. }), "{e}"),
            }
            let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
            assert!(
                c.summary.method.starts_with("intervals"),
                "{}",
                c.summary.method
            );
            let table = c.table.expect("random frictionless parts are orientable");
            let plan = Plan::parse(&table).unwrap();
            let (verdict, _) = t.verify(&plan);
            assert!(verdict.ok, "{}: {:?}", t.name, verdict.problems);
            verified += 1;
        }
    }
    assert!(compared >= 250, "only {compared} compared");
    assert!(verified >= 300, "only {verified} verified");
}

#[test]
fn bounded_sensing_plans_are_sound_and_near_the_exact_ones() {
    let sensor = SensorSpec {
        tolerance_mm: 0.5,
        bins: 16,
        variable: false,
        counts_per_mm: 1000.0,
    };
    let (mut compared, mut equal, mut extra) = (0, 0, 0);
    for n in [5, 8, 12, 20, 40] {
        for seed in 0..12 {
            let Some(t) = random_sensing_task(n, 7000 * n as u64 + seed, Some(sensor.clone()))
            else {
                continue;
            };
            let d = SqueezeDomain::new(&t);
            let blind = SqueezeDomain::with_sensing(&t, false)
                .by_intervals()
                .and_then(|f| f.strategy)
                .map(|s| s.worst_case())
                .expect("a sensorless plan");
            let (strategy, _) = sensing::plan(&d).expect("a bounded plan");
            let bounded = strategy.worst_case();
            assert!(
                bounded <= blind,
                "{}: {bounded} > sensorless {blind}",
                t.name
            );
            assert_verified(&t, &d, &strategy);
            let options = Options {
                max_nodes: 100_000,
                ..Options::default()
            };
            if let Ok(exact) = solve(&d, &options) {
                let best = exact.worst_case().expect("orientable");
                assert!(
                    best <= bounded,
                    "{}: the search's {best} > {bounded}",
                    t.name
                );
                compared += 1;
                equal += usize::from(best == bounded);
                extra += (bounded - best) as usize;
            }
        }
    }
    eprintln!("bounded sensing plans: {equal} of {compared} as short as the search's, {extra} steps more in all");
    assert!(compared >= 40, "only {compared} compared");
    // A heuristic, but a close one: most plans are shortest.
    assert!(equal * 10 >= compared * 7, "{equal} of {compared} shortest");
}

#[test]
fn friction_intervals_are_sound_and_never_longer_than_the_search() {
    let (mut planned, mut proven, mut compared, mut shorter) = (0, 0, 0, 0);
    for n in [3, 4, 5, 6, 8, 10, 14, 20, 40, 100] {
        for seed in 0..12 {
            let friction = [0.05, 0.1, 0.2, 0.3][seed as usize % 4];
            let Some(t) = random_friction_task(n, 3000 * n as u64 + seed, friction, None) else {
                continue;
            };
            let d = SqueezeDomain::new(&t);
            let Some(found) = d.by_intervals() else {
                continue;
            };
            let Some(strategy) = found.strategy else {
                // No plan: every orientation is cocked somewhere. Then the
                // search must not find one either.
                let options = Options {
                    max_nodes: 2_000,
                    ..Options::default()
                };
                if let Ok(s) = solve(&d, &options) {
                    assert_eq!(s.worst_case(), None, "{}: the search orients it", t.name);
                }
                continue;
            };
            let steps = strategy.worst_case();
            let lower = found.lower_bound.expect("a lower bound");
            assert!(lower <= steps, "{}: {lower} > {steps}", t.name);
            assert_eq!(found.proven_shortest, lower == steps);
            assert_verified(&t, &d, &strategy);
            planned += 1;
            proven += usize::from(found.proven_shortest);
            let options = Options {
                max_nodes: 2_000,
                ..Options::default()
            };
            if let Ok(Some(best)) = solve(&d, &options).map(|s| s.worst_case()) {
                assert!(
                    steps <= best || !found.proven_shortest,
                    "{}: proven {steps}, the search found {best}",
                    t.name
                );
                compared += 1;
                shorter += usize::from(steps < best);
            }
        }
    }
    eprintln!(
        "friction: {planned} planned, {proven} proven shortest, {compared} compared with the \
         search, {shorter} shorter than it"
    );
    assert!(planned >= 60, "only {planned} planned");
    assert!(proven * 10 >= planned * 8, "{proven} of {planned} proven");
    assert!(compared >= 30, "only {compared} compared");
}

#[test]
fn bounded_friction_sensing_plans_are_sound_and_never_longer_than_sensorless() {
    let sensor = SensorSpec {
        tolerance_mm: 0.5,
        bins: 16,
        variable: false,
        counts_per_mm: 1000.0,
    };
    let (mut planned, mut shorter) = (0, 0);
    for n in [6, 10, 20, 40, 100, 300] {
        for seed in 0..6 {
            let friction = [0.03, 0.1][seed as usize % 2];
            let Some(t) =
                random_friction_task(n, 5000 * n as u64 + seed, friction, Some(sensor.clone()))
            else {
                continue;
            };
            let Some(blind) = SqueezeDomain::with_sensing(&t, false)
                .by_intervals()
                .and_then(|f| f.strategy)
                .map(|s| s.worst_case())
            else {
                continue;
            };
            let d = SqueezeDomain::new(&t);
            let (strategy, _) = sensing::plan(&d).expect("a bounded plan");
            let bounded = strategy.worst_case();
            assert!(
                bounded <= blind,
                "{}: {bounded} > sensorless {blind}",
                t.name
            );
            assert_verified(&t, &d, &strategy);
            // The whole planner finds a plan too (the friction search's "no
            // plan" once hid this one), never longer than sensorless.
            let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
            let steps = c.summary.worst_case_steps.expect("a plan");
            assert!(
                steps <= blind,
                "{}: gwn plan {steps} > sensorless {blind}",
                t.name
            );
            planned += 1;
            shorter += usize::from(bounded < blind);
        }
    }
    eprintln!("friction with sensing: {planned} planned, {shorter} shorter than sensorless");
    assert!(planned >= 25, "only {planned} planned");
    assert!(shorter >= 5, "sensing shortened only {shorter}");
}
