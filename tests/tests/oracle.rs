//! The planner against a naive brute-force minimax on random finite tasks.

mod common;

use common::compile;
use gwn_domains::explicit::{FiniteAction, FiniteSensor, FiniteTask};
use gwn_domains::simulate::Nature;
use gwn_domains::task::Task;
use gwn_planner::search::Options;
use gwn_runtime::Plan;
use proptest::prelude::*;

const INF: u32 = u32::MAX;

fn members(mask: u32) -> Vec<usize> {
    (0..32).filter(|i| mask >> i & 1 == 1).collect()
}

/// Value iteration over every subset of the states, with no pruning and no
/// hashing: `v_d(X)` is the best worst case over strategies of depth `<= d`.
/// Iterates until nothing changes, which happens by depth `2^n`.
fn brute_force(t: &FiniteTask) -> Option<u32> {
    let n = t.states.len();
    let full = 1usize << n;
    let mask = |xs: &[usize]| xs.iter().fold(0u32, |m, x| m | 1 << x);
    let goals: Vec<u32> = t.goals.iter().map(|g| mask(g)).collect();
    let mut v = vec![INF; full];
    for (x, val) in v.iter_mut().enumerate().skip(1) {
        if goals.iter().any(|g| x as u32 & !g == 0) {
            *val = 0;
        }
    }
    for _depth in 0..full {
        let mut next = v.clone();
        for x in 1..full {
            if v[x] != INF {
                continue;
            }
            let states = members(x as u32);
            let mut best = INF;
            for a in &t.actions {
                let y = states.iter().fold(0u32, |m, s| m | mask(&a.effect[*s]));
                if v[y as usize] != INF {
                    best = best.min(v[y as usize] + 1);
                }
            }
            for s in &t.sensors {
                let mut worst = 0;
                for d in 0..s.readings.len() {
                    let part = states
                        .iter()
                        .filter(|x| s.consistent[**x].contains(&d))
                        .fold(0u32, |m, x| m | 1 << x);
                    if part != 0 {
                        worst = worst.max(v[part as usize]);
                    }
                }
                if worst != INF {
                    best = best.min(worst + 1);
                }
            }
            next[x] = best;
        }
        if next == v {
            break;
        }
        v = next;
    }
    Some(v[mask(&t.initial) as usize]).filter(|c| *c != INF)
}

fn subset(n: usize) -> impl Strategy<Value = Vec<usize>> {
    (1u32..(1 << n)).prop_map(members)
}

/// One or, sometimes, two of `0..n`: a nondeterministic outcome or a noisy
/// reading.
fn one_or_two(n: usize, p: f64) -> impl Strategy<Value = Vec<usize>> {
    (0..n, prop::option::weighted(p, 0..n)).prop_map(|(a, b)| {
        let mut v = vec![a];
        v.extend(b.filter(|b| *b != a));
        v.sort_unstable();
        v
    })
}

fn task() -> impl Strategy<Value = FiniteTask> {
    (1usize..=10).prop_flat_map(|n| {
        let action = prop::collection::vec(one_or_two(n, 0.3), n);
        let sensor = (2usize..=3).prop_flat_map(move |r| {
            prop::collection::vec(one_or_two(r, 0.25), n).prop_map(move |c| (r, c))
        });
        let goal = prop::collection::btree_set(0..n, 1..=3)
            .prop_map(|g| g.into_iter().collect::<Vec<_>>());
        (
            subset(n),
            prop::collection::vec(goal, 1..=2),
            prop::collection::vec(action, 0..=3),
            prop::collection::vec(sensor, 0..=2),
        )
            .prop_map(move |(initial, goals, actions, sensors)| FiniteTask {
                name: "random".into(),
                states: (0..n).map(|i| format!("s{i}")).collect(),
                initial,
                goals,
                actions: actions
                    .into_iter()
                    .enumerate()
                    .map(|(i, effect)| FiniteAction {
                        name: format!("a{i}"),
                        effect,
                    })
                    .collect(),
                sensors: sensors
                    .into_iter()
                    .enumerate()
                    .map(|(i, (r, consistent))| FiniteSensor {
                        name: format!("d{i}"),
                        readings: (0..r).map(|k| k.to_string()).collect(),
                        consistent,
                    })
                    .collect(),
                odds: Default::default(),
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn planner_matches_brute_force(t in task()) {
        let expected = brute_force(&t);
        let task = t;
        let compiled = compile(&task, &Options::default());
        prop_assert_eq!(compiled.summary.worst_case_steps, expected);
        prop_assert_eq!(compiled.summary.solvable, expected.is_some());
        prop_assert_eq!(compiled.table.is_some(), expected.is_some());
        if let Some(bytes) = &compiled.table {
            let plan = Plan::parse(bytes).unwrap();
            let (verdict, _) = task.verify(&plan);
            prop_assert!(verdict.ok, "{:?}", verdict.problems);
            prop_assert_eq!(Some(verdict.worst_case_steps), expected);
            prop_assert_eq!(Some(plan.max_depth()), expected);
            let report = task.simulate(&plan, &Nature::Adversarial, 4, 7).unwrap();
            prop_assert_eq!(report.successes, 4);
            prop_assert_eq!(Some(report.max_steps), expected);
            // Every initial state and every choice of nature, once each.
            let every = task.simulate(&plan, &Nature::Every, 100_000, 0).unwrap();
            prop_assert!(every.exhaustive);
            prop_assert_eq!(every.successes, every.trials);
            prop_assert_eq!(Some(every.max_steps), expected);
        } else {
            prop_assert!(compiled.summary.reason.is_some());
        }
    }
}

#[test]
fn oracle_agrees_with_the_paper() {
    let load = common::load_as::<FiniteTask>;
    assert_eq!(brute_force(&load("short-tall.toml")), Some(2));
    assert_eq!(brute_force(&load("short-tall-noisy.toml")), None);
    assert_eq!(brute_force(&load("cam-dial.toml")), Some(5));
}

/// The random tasks exercise both outcomes and plans longer than one step,
/// so the property above is not vacuous.
#[test]
fn random_tasks_are_varied() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut solvable, mut deep, mut sensing, mut subsumed) = (0, 0, 0, 0);
    let cases = 300;
    for _ in 0..cases {
        let t = task().new_tree(&mut runner).unwrap().current();
        let has_sensor = !t.sensors.is_empty();
        let summary = compile(&t, &Options::default()).summary;
        subsumed += usize::from(summary.stats.subsumed > 0);
        if let Some(d) = brute_force(&t) {
            solvable += 1;
            deep += usize::from(d >= 3);
            sensing += usize::from(has_sensor && d >= 2);
        }
    }
    eprintln!(
        "{solvable} solvable of {cases}, {deep} of depth >= 3, {sensing} with sensors, \
         {subsumed} with subsumed actions"
    );
    assert!(solvable > cases / 5 && solvable < cases * 4 / 5);
    assert!(deep > cases / 20);
    assert!(sensing > cases / 20);
    // Sensorless tasks drop results that contain a node already reached.
    assert!(subsumed > cases / 20);
}

/// `t` with `pad` states no action reaches put before its own, so that its
/// states' bits live past the first 64 and the planner takes its wide path.
fn padded(t: &FiniteTask, pad: usize) -> FiniteTask {
    let n = t.states.len();
    let at = |xs: &[usize]| xs.iter().map(|x| x + pad).collect::<Vec<_>>();
    FiniteTask {
        name: "padded".into(),
        states: (0..pad + n).map(|i| format!("s{i}")).collect(),
        initial: at(&t.initial),
        goals: t.goals.iter().map(|g| at(g)).collect(),
        actions: t
            .actions
            .iter()
            .map(|a| FiniteAction {
                name: a.name.clone(),
                effect: (0..pad)
                    .map(|p| vec![p])
                    .chain(a.effect.iter().map(|e| at(e)))
                    .collect(),
            })
            .collect(),
        sensors: t
            .sensors
            .iter()
            .map(|s| FiniteSensor {
                name: s.name.clone(),
                readings: s.readings.clone(),
                consistent: (0..pad)
                    .map(|_| (0..s.readings.len()).collect())
                    .chain(s.consistent.iter().cloned())
                    .collect(),
            })
            .collect(),
        odds: Default::default(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    /// More than 64 states: the multi-word belief sets against the oracle
    /// run on the unpadded task.
    #[test]
    fn wide_beliefs_match_brute_force(t in task(), pad in 64usize..=140) {
        let expected = brute_force(&t);
        let wide = padded(&t, pad);
        prop_assert!(wide.states.len() > 64);
        let compiled = compile(&wide, &Options::default());
        prop_assert_eq!(compiled.summary.worst_case_steps, expected);
        if let Some(bytes) = &compiled.table {
            let plan = Plan::parse(bytes).unwrap();
            let (verdict, _) = wide.verify(&plan);
            prop_assert!(verdict.ok, "{:?}", verdict.problems);
            prop_assert_eq!(Some(verdict.worst_case_steps), expected);
        }
    }
}
