//! The stochastic objectives (the paper's section 7) against a naive
//! brute-force expectimax over every strategy, on random small finite
//! tasks with random probabilities, through both belief paths (one word,
//! and wide bitsets).
//!
//! The oracle shares nothing with the planner: beliefs are dense vectors
//! of weights with a separate support (an outcome of probability 0 is
//! still possible), nothing is memoised or pruned, and every action and
//! sensing is tried at every node.

mod common;

use gwn_domains::explicit::{FiniteAction, FiniteDomain, FiniteSensor, FiniteTask, Odds};
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::objective::Objective;
use gwn_planner::search::Options;
use gwn_planner::stochastic::{self, Search};
use proptest::prelude::*;

/// A belief: which states are possible, and their weights.
#[derive(Clone, Debug)]
struct Belief {
    support: Vec<bool>,
    w: Vec<f64>,
}

impl Belief {
    fn mass(&self) -> f64 {
        self.w.iter().sum()
    }
    fn in_goal(&self, g: &[usize]) -> bool {
        (0..self.support.len()).all(|x| !self.support[x] || g.contains(&x))
    }
    fn goal_mass(&self, g: &[usize]) -> f64 {
        g.iter().map(|x| self.w[*x]).sum()
    }
}

fn prior(t: &FiniteTask) -> Belief {
    let n = t.states.len();
    let mut b = Belief {
        support: vec![false; n],
        w: vec![0.0; n],
    };
    for (k, x) in t.initial.iter().enumerate() {
        b.support[*x] = true;
        b.w[*x] = t.odds.prior(k, t.initial.len());
    }
    b
}

fn act(t: &FiniteTask, b: &Belief, a: usize) -> Belief {
    let n = b.w.len();
    let mut out = Belief {
        support: vec![false; n],
        w: vec![0.0; n],
    };
    for x in (0..n).filter(|x| b.support[*x]) {
        let e = &t.actions[a].effect[x];
        for (k, y) in e.iter().enumerate() {
            out.support[*y] = true;
            out.w[*y] += b.w[x] * t.odds.outcome(a, x, k, e.len());
        }
    }
    out
}

fn sense(t: &FiniteTask, b: &Belief, s: usize) -> Vec<Belief> {
    let n = b.w.len();
    let sensor = &t.sensors[s];
    (0..sensor.readings.len())
        .map(|d| {
            let mut out = Belief {
                support: vec![false; n],
                w: vec![0.0; n],
            };
            for x in (0..n).filter(|x| b.support[*x]) {
                let c = &sensor.consistent[x];
                if let Some(k) = c.iter().position(|r| *r == d) {
                    out.support[x] = true;
                    out.w[x] = b.w[x] * t.odds.reading(s, x, k, c.len());
                }
            }
            out
        })
        .filter(|o| o.support.iter().any(|s| *s))
        .collect()
}

/// Least expected steps (times the node's mass) of a plan that reaches a
/// goal on every run within `r` steps.
fn expected(t: &FiniteTask, b: &Belief, r: u32) -> Option<f64> {
    if t.goals.iter().any(|g| b.in_goal(g)) {
        return Some(0.0);
    }
    if r == 0 {
        return None;
    }
    let m = b.mass();
    let mut best: Option<f64> = None;
    let mut offer = |v: f64| best = Some(best.map_or(v, |b| b.min(v)));
    for a in 0..t.actions.len() {
        if let Some(v) = expected(t, &act(t, b, a), r - 1) {
            offer(m + v);
        }
    }
    for s in 0..t.sensors.len() {
        let parts: Option<Vec<f64>> = sense(t, b, s)
            .iter()
            .map(|p| expected(t, p, r - 1))
            .collect();
        if let Some(parts) = parts {
            offer(m + parts.iter().sum::<f64>());
        }
    }
    best
}

/// Highest probability (times the mass) of ending in the claimed goal
/// within `r` steps, then fewest expected steps: `(success, steps)`.
fn within(t: &FiniteTask, b: &Belief, r: u32) -> (f64, f64) {
    if t.goals.iter().any(|g| b.in_goal(g)) {
        return (b.mass(), 0.0);
    }
    let stop = t.goals.iter().map(|g| b.goal_mass(g)).fold(0.0, f64::max);
    let mut best = (stop, 0.0);
    if r == 0 {
        return best;
    }
    let m = b.mass();
    let mut offer = |v: (f64, f64)| {
        if v.0 > best.0 + 1e-12 || (v.0 >= best.0 - 1e-12 && v.1 < best.1 - 1e-12) {
            best = v;
        }
    };
    for a in 0..t.actions.len() {
        let (p, e) = within(t, &act(t, b, a), r - 1);
        offer((p, m + e));
    }
    for s in 0..t.sensors.len() {
        let parts = sense(t, b, s);
        let (p, e) = parts.iter().map(|p| within(t, p, r - 1)).fold((0.0, m), |acc, v| {
            (acc.0 + v.0, acc.1 + v.1)
        });
        offer((p, e));
    }
    best
}

/// A distribution over `n` outcomes: random, sometimes with a zero.
fn distribution(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![1 => Just(0u32), 4 => 1u32..=9], n).prop_map(|v| {
        let v = if v.iter().all(|x| *x == 0) {
            vec![1; v.len()]
        } else {
            v
        };
        let sum: u32 = v.iter().sum();
        v.iter().map(|x| f64::from(*x) / f64::from(sum)).collect()
    })
}

/// One or two of `0..n`, sorted.
fn outcomes(n: usize) -> impl Strategy<Value = Vec<usize>> {
    (0..n, prop::option::weighted(0.5, 0..n)).prop_map(|(a, b)| {
        let mut v = vec![a];
        v.extend(b.filter(|b| *b != a));
        v.sort_unstable();
        v
    })
}

/// Outcome lists for each state, with a distribution over each.
fn weighted_lists(states: usize, n: usize) -> BoxedStrategy<(Vec<Vec<usize>>, Vec<Vec<f64>>)> {
    prop::collection::vec(
        outcomes(n).prop_flat_map(|o| {
            let k = o.len();
            (Just(o), distribution(k))
        }),
        states,
    )
    .prop_map(|v| v.into_iter().unzip())
    .boxed()
}

fn task() -> impl Strategy<Value = FiniteTask> {
    (1usize..=5).prop_flat_map(|n| {
        let sensor =
            (2usize..=3).prop_flat_map(move |r| weighted_lists(n, r).prop_map(move |l| (r, l)));
        let goal = prop::collection::btree_set(0..n, 1..=2)
            .prop_map(|g| g.into_iter().collect::<Vec<_>>());
        let initial = prop::collection::btree_set(0..n, 1..=n)
            .prop_map(|g| g.into_iter().collect::<Vec<_>>())
            .prop_flat_map(|i| {
                let k = i.len();
                (Just(i), distribution(k))
            });
        (
            initial,
            prop::collection::vec(goal, 1..=2),
            prop::collection::vec(weighted_lists(n, n), 0..=3),
            prop::collection::vec(sensor, 0..=2),
        )
            .prop_map(move |((initial, prior), goals, actions, sensors)| {
                let odds = Odds {
                    prior,
                    actions: actions.iter().map(|(_, p)| p.clone()).collect(),
                    sensors: sensors.iter().map(|(_, (_, p))| p.clone()).collect(),
                    defaults: Vec::new(),
                };
                FiniteTask {
                    name: "random".into(),
                    states: (0..n).map(|i| format!("s{i}")).collect(),
                    initial,
                    goals,
                    actions: actions
                        .into_iter()
                        .enumerate()
                        .map(|(i, (effect, _))| FiniteAction {
                            name: format!("a{i}"),
                            effect,
                        })
                        .collect(),
                    sensors: sensors
                        .into_iter()
                        .enumerate()
                        .map(|(i, (r, (consistent, _)))| FiniteSensor {
                            name: format!("d{i}"),
                            readings: (0..r).map(|k| k.to_string()).collect(),
                            consistent,
                        })
                        .collect(),
                    odds,
                }
            })
    })
}

const CLOSE: f64 = 1e-9;

fn show<D: gwn_planner::Game<Action = u16, Sensor = u16>>(c: &gwn_planner::search::Choice<D>) -> String {
    use gwn_planner::search::Choice;
    match c {
        Choice::Done { goal } => format!("done {goal}"),
        Choice::Hope { goal, probability } => format!("hope {goal} {probability}"),
        Choice::GiveUp => "give up".into(),
        Choice::Act { action, next } => format!("a{action} -> {next}"),
        Choice::Sense { sensor, branches } => format!("d{sensor} -> {branches:?}"),
    }
}

/// The planner's value and plan for `objective` within `depth`, on beliefs
/// of type `B`, against the oracle.
fn check<B: StateSet>(t: &FiniteTask, objective: Objective, depth: u32) -> Result<(), TestCaseError> {
    let d = FiniteDomain::<B>::new(t);
    let bound = match objective {
        Objective::Within(k) => k,
        _ => depth,
    };
    let found = Search::new(&d, &Options::default())
        .solve(objective, bound)
        .unwrap();
    let root = prior(t);
    match objective {
        Objective::Expected => {
            let want = expected(t, &root, depth);
            prop_assert_eq!(found.is_some(), want.is_some());
            if let (Some(f), Some(want)) = (found, want) {
                prop_assert!((f.value.steps - want).abs() < CLOSE, "{} vs {want}", f.value.steps);
                prop_assert!((f.value.success - 1.0).abs() < CLOSE);
                let v = stochastic::evaluate(&d, &f.strategy, false).unwrap();
                prop_assert!((v.steps - want).abs() < CLOSE && (v.success - 1.0).abs() < CLOSE);
                prop_assert!(f.strategy.worst_case() <= depth);
            }
        }
        Objective::Within(k) => {
            let (p, e) = within(t, &root, k);
            let f = found.expect("within always has a plan");
            prop_assert!((f.value.success - p).abs() < CLOSE, "{} vs {p}", f.value.success);
            prop_assert!((f.value.steps - e).abs() < 1e-6, "{} vs {e}", f.value.steps);
            let v = stochastic::evaluate(&d, &f.strategy, false).unwrap();
            prop_assert!(
                (v.success - p).abs() < CLOSE && (v.steps - f.value.steps).abs() < CLOSE,
                "walked {v:?}, stated {:?}, oracle {p} {e}, {:?}",
                f.value,
                f.strategy.nodes.iter().map(|n| (n.belief.members(), n.steps_to_go, show(&n.choice))).collect::<Vec<_>>()
            );
            prop_assert!(f.strategy.worst_case() <= k);
        }
        Objective::Chance(target) => {
            let k = (0..=depth).find(|k| within(t, &root, *k).0 >= target - 1e-12);
            prop_assert_eq!(found.as_ref().map(|f| f.depth_bound), k);
            if let (Some(f), Some(k)) = (found, k) {
                let (p, _) = within(t, &root, k);
                prop_assert!((f.value.success - p).abs() < CLOSE);
                prop_assert!(f.strategy.worst_case() <= k);
            }
        }
        Objective::Worst => unreachable!("not a stochastic objective"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn expectimax_matches_brute_force(t in task(), depth in 0u32..=4, k in 0u32..=3, p in 0.3f64..=1.0) {
        for objective in [Objective::Expected, Objective::Within(k), Objective::Chance(p)] {
            check::<u64>(&t, objective, depth)?;
            check::<Wide>(&t, objective, depth)?;
        }
    }
}

/// The random tasks make the property above bite: certain plans that
/// sense, hopeful ends, and tasks where the chance objective is met early.
#[test]
fn random_tasks_are_varied() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut certain, mut hopeful, mut deep) = (0, 0, 0);
    let cases = 300;
    for _ in 0..cases {
        let t = task().new_tree(&mut runner).unwrap().current();
        let root = prior(&t);
        if let Some(e) = expected(&t, &root, 4) {
            certain += 1;
            deep += usize::from(e > 1.0 + 1e-9);
        }
        let (p, _) = within(&t, &root, 2);
        hopeful += usize::from(p > 0.0 && p < 1.0 - 1e-9);
    }
    eprintln!("{certain} with a certain plan, {deep} of expected steps > 1, {hopeful} hopeful");
    assert!(certain > cases / 5 && certain < cases * 9 / 10);
    assert!(deep > cases / 20);
    assert!(hopeful > cases / 10);
}
