//! The subset-pruning contract (`gwn_planner::SubsetPruning`), checked by
//! `gwn_planner::prune::check` on every domain that opts in, over pairs of
//! beliefs `Z ⊆ X`: random sets of states (finite, tray) and the beliefs a
//! search reaches with points removed (squeeze). (That the check catches a
//! game that breaks the contract is `gwn_planner::prune`'s own test.)

use gwn_domains::explicit::FiniteDomain;
use gwn_domains::finite::generate::{task, Shape};
use gwn_domains::part::Part;
use gwn_domains::squeeze::arcs::{Arcs, CircleArc};
use gwn_domains::squeeze::{Belief, SqueezeDomain, SqueezeTask};
use gwn_domains::tray::{TrayDomain, TrayModel};
use gwn_planner::prune;
use gwn_planner::search::{solve, Options};
use gwn_planner::Game;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random subset of `x` (each member kept with probability 1/2).
fn subset(x: u64, rng: &mut impl Rng) -> u64 {
    x & rng.random::<u64>()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn finite_sensorless_tasks_keep_the_contract(seed in any::<u64>(), n in 2usize..40) {
        let shape = Shape { states: n, actions: 3, sensors: 0, nondeterminism: 0.3, noise: 0.0 };
        let t = task(shape, seed);
        let d = FiniteDomain::<u64>::new(&t);
        prop_assert!(d.subset_pruning().is_some());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        for _ in 0..20 {
            let x = subset(all, &mut rng) | 1 << rng.random_range(0..n);
            let z = subset(x, &mut rng);
            if z != 0 {
                prop_assert_eq!(prune::check(&d, &z, &x), Ok(()));
            }
        }
    }
}

#[test]
fn finite_tasks_with_sensors_do_not_opt_in() {
    let shape = Shape {
        states: 8,
        actions: 2,
        sensors: 1,
        nondeterminism: 0.2,
        noise: 0.1,
    };
    let t = task(shape, 3);
    assert!(FiniteDomain::<u64>::new(&t).subset_pruning().is_none());
}

fn squeeze_task(seed: u64) -> Option<SqueezeTask> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(3..=12);
    let part = Part::random(n, 40.0, &mut rng)?;
    Some(SqueezeTask {
        name: "random".into(),
        period: gwn_domains::squeeze::mechanics::period(part.symmetry),
        part,
        friction: 0.0,
        sensor: None,
        prior: Default::default(),
        release: false,
        contact: gwn_domains::squeeze::mechanics::Contact::default(),
    })
}

/// Frictionless, sensorless squeezes: every pair of a reached belief and
/// the same with some of its points removed.
#[test]
fn squeeze_frictionless_sensorless_keeps_the_contract() {
    let mut pairs = 0;
    for seed in 0..30 {
        let Some(t) = squeeze_task(seed) else {
            continue;
        };
        let d = SqueezeDomain::new(&t);
        assert!(d.subset_pruning().is_some(), "seed {seed}");
        let solution = solve(&d, &Options::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for (x, _) in solution.beliefs().take(40) {
            let points = x.arcs.arcs();
            if points.len() < 2 || points.iter().any(|a| a.len != 0) {
                continue;
            }
            let kept: Vec<CircleArc> = points
                .iter()
                .copied()
                .filter(|_| rng.random_bool(0.5))
                .collect();
            if kept.is_empty() {
                continue;
            }
            let z = Belief {
                arcs: Arcs::new(kept),
                jaw: x.jaw,
            };
            assert_eq!(prune::check(&d, &z, x), Ok(()), "seed {seed}");
            pairs += 1;
        }
    }
    assert!(pairs > 100, "only {pairs} pairs checked");
}

/// Tray tasks planned without beams: random sets of reachable poses.
#[test]
fn tray_without_beams_keeps_the_contract() {
    let base = gwn_domains::tray::batch::default_tray().unwrap();
    let mut pairs = 0;
    for seed in 0..12 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let Some(part) = Part::random(3 + seed as usize % 6, 18.0, &mut rng) else {
            continue;
        };
        let t = gwn_domains::tray::TrayTask {
            part,
            ..base.clone()
        };
        let model = TrayModel::new(&t, false);
        let n = model.poses.len();
        if n > 64 {
            continue;
        }
        let d = TrayDomain::<u64>::new(&model);
        assert!(d.subset_pruning().is_some());
        let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        for _ in 0..30 {
            let x = subset(all, &mut rng) | 1 << rng.random_range(0..n);
            let z = subset(x, &mut rng);
            if z != 0 {
                assert_eq!(prune::check(&d, &z, &x), Ok(()), "seed {seed}");
                pairs += 1;
            }
        }
    }
    assert!(pairs > 100, "only {pairs} pairs checked");
}
