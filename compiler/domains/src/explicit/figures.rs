//! A plan's exact figures under the task's probabilities (`gwn verify`,
//! `gwn explain --info`), computed from the table alone: each state's
//! probability followed forward, node by node (children always follow
//! parents), as the check follows the states themselves. Nothing is
//! shared with the planner's expectimax.

use super::check::Resolution;
use super::FiniteTask;
use gwn_planner::chance::entropy_bits;
use gwn_runtime::{Node, Plan};
use std::collections::BTreeMap;

/// The probability that a run ends in the goal its end claims, and the
/// expected number of steps (each step is a visit to an `Act` or `Sense`
/// node, so the expectation is the sum of those nodes' probabilities).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Figures {
    pub success_probability: f64,
    pub expected_steps: f64,
}

/// A node's information: the probability that a run reaches it, the
/// entropy of the state there (bits), and the bits its move gains (a
/// sensing: the mutual information of reading and state; an action: the
/// entropy before minus after; none at an end).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NodeInfo {
    pub probability: f64,
    pub entropy_bits: f64,
    pub gained_bits: Option<f64>,
}

/// Per node, each state's probability of being there, and per node the
/// mass each move sends on (the weights of the successors this node
/// feeds), or `None` when the table does not match the task.
type Flow = (Vec<BTreeMap<usize, f64>>, Vec<Vec<Vec<f64>>>);

fn forward(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Option<Flow> {
    let n = usize::from(plan.node_count());
    let mut mass: Vec<BTreeMap<usize, f64>> = vec![BTreeMap::new(); n];
    let mut sent: Vec<Vec<Vec<f64>>> = vec![Vec::new(); n];
    let root = mass.get_mut(usize::from(plan.root()))?;
    for (k, x) in t.initial.iter().enumerate() {
        *root.entry(*x).or_default() += t.odds.prior(k, t.initial.len());
    }
    for i in 0..n {
        if mass[i].is_empty() {
            continue;
        }
        let here: Vec<(usize, f64)> = mass[i].iter().map(|(x, p)| (*x, *p)).collect();
        match plan.node(i as u16)? {
            Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp => {}
            Node::Act { action, next } => {
                let a = r.actions.get(usize::from(action)).copied().flatten()?;
                let act = &t.actions[a];
                let mut out: BTreeMap<usize, f64> = BTreeMap::new();
                for (x, p) in here {
                    let outcomes = &act.effect[x];
                    for (k, y) in outcomes.iter().enumerate() {
                        *out.entry(*y).or_default() += p * t.odds.outcome(a, x, k, outcomes.len());
                    }
                }
                for (y, p) in &out {
                    *mass[usize::from(next)].entry(*y).or_default() += p;
                }
                sent[i] = vec![out.into_values().collect()];
            }
            Node::Sense { sensor, first_edge } => {
                let s = r.sensors.get(usize::from(sensor)).copied().flatten()?;
                let sen = &t.sensors[s];
                let mut out: BTreeMap<usize, BTreeMap<usize, f64>> = BTreeMap::new();
                for (x, p) in here {
                    let readings = &sen.consistent[x];
                    for (k, d) in readings.iter().enumerate() {
                        let q = p * t.odds.reading(s, x, k, readings.len());
                        let c = plan.child(first_edge, *d as u8)?;
                        *mass[usize::from(c)].entry(x).or_default() += q;
                        *out.entry(*d).or_default().entry(x).or_default() += q;
                    }
                }
                sent[i] = out
                    .into_values()
                    .map(|m| m.into_values().collect())
                    .collect();
            }
        }
    }
    Some((mass, sent))
}

/// The figures of `plan` for `t`, or `None` when the table does not match
/// the task (the check reports why).
pub fn figures(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Option<Figures> {
    let (mass, _) = forward(t, r, plan)?;
    let mut f = Figures {
        success_probability: 0.0,
        expected_steps: 0.0,
    };
    for (i, here) in mass.iter().enumerate() {
        let total: f64 = here.values().sum();
        match plan.node(i as u16)? {
            Node::GiveUp => {}
            Node::Done { goal } | Node::Hopeful { goal, .. } => {
                let g = t.goals.get(usize::from(goal))?;
                f.success_probability += here
                    .iter()
                    .filter(|(x, _)| g.contains(x))
                    .map(|(_, p)| p)
                    .sum::<f64>();
            }
            Node::Act { .. } | Node::Sense { .. } => f.expected_steps += total,
        }
    }
    Some(f)
}

/// Every node's information (see [`NodeInfo`]).
pub fn node_info(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Option<Vec<NodeInfo>> {
    let (mass, sent) = forward(t, r, plan)?;
    Some(
        mass.iter()
            .zip(&sent)
            .map(|(here, out)| {
                let w: Vec<f64> = here.values().copied().collect();
                let m: f64 = w.iter().sum();
                let h = entropy_bits(&w);
                let after: f64 = out
                    .iter()
                    .map(|o| {
                        let share = if m > 0.0 {
                            o.iter().sum::<f64>() / m
                        } else {
                            0.0
                        };
                        share * entropy_bits(o)
                    })
                    .sum();
                NodeInfo {
                    probability: m,
                    entropy_bits: h,
                    gained_bits: (!out.is_empty()).then_some(h - after),
                }
            })
            .collect(),
    )
}

/// Figures stated and computed may differ by this much.
pub const CLOSE: f64 = 1e-9;

/// Where the plan's promise (a version-2 table) is not what the table and
/// the task give: its success probability, its expected steps, a hopeful
/// leaf's probability, or an uncertain end in a plan whose objective
/// promises certain ends (`worst`, `expected`).
pub fn promise_problems(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Vec<String> {
    let Some(promise) = plan.promise() else {
        return Vec::new();
    };
    let (Some(f), Some((mass, _))) = (figures(t, r, plan), forward(t, r, plan)) else {
        return Vec::new();
    };
    let mut problems = Vec::new();
    let differs = |what: &str, stated: f64, got: f64| {
        ((stated - got).abs() > CLOSE)
            .then(|| format!("the plan states {what} {stated}, the table gives {got}"))
    };
    problems.extend(differs(
        "a success probability of",
        promise.success,
        f.success_probability,
    ));
    problems.extend(differs(
        "expected steps of",
        promise.expected_steps,
        f.expected_steps,
    ));
    let certain_only = matches!(
        promise.objective,
        gwn_runtime::Objective::Worst | gwn_runtime::Objective::Expected
    );
    for (i, here) in mass.iter().enumerate() {
        let m: f64 = here.values().sum();
        match plan.node(i as u16) {
            Some(Node::Hopeful { .. } | Node::GiveUp) if certain_only && !here.is_empty() => {
                problems.push(format!(
                    "node {i} ends uncertain, but the plan's objective promises certain ends"
                ));
            }
            Some(Node::Hopeful { goal, leaf }) if m > 0.0 => {
                let in_goal: f64 = t.goals.get(usize::from(goal)).map_or(0.0, |g| {
                    here.iter()
                        .filter(|(x, _)| g.contains(x))
                        .map(|(_, p)| p)
                        .sum()
                });
                if let Some(stated) = plan.leaf_probability(leaf) {
                    problems.extend(differs(
                        &format!("at node {i} a goal probability of"),
                        stated,
                        in_goal / m,
                    ));
                }
            }
            Some(
                Node::Done { .. }
                | Node::Act { .. }
                | Node::Sense { .. }
                | Node::Hopeful { .. }
                | Node::GiveUp,
            )
            | None => {}
        }
    }
    problems
}
