//! A plan's exact figures under the task's probabilities (`gwn verify`),
//! computed from the table alone: each state's probability followed
//! forward, node by node (children always follow parents), as the check
//! follows the states themselves. Nothing is shared with the planner's
//! expectimax.

use super::check::Resolution;
use super::FiniteTask;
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

/// The figures of `plan` for `t`, or `None` when the table does not match
/// the task (the check reports why).
pub fn figures(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Option<Figures> {
    let n = usize::from(plan.node_count());
    let mut mass: Vec<BTreeMap<usize, f64>> = vec![BTreeMap::new(); n];
    let root = mass.get_mut(usize::from(plan.root()))?;
    for (k, x) in t.initial.iter().enumerate() {
        *root.entry(*x).or_default() += t.odds.prior(k, t.initial.len());
    }
    let mut f = Figures {
        success_probability: 0.0,
        expected_steps: 0.0,
    };
    for i in 0..n {
        if mass[i].is_empty() {
            continue;
        }
        let here: Vec<(usize, f64)> = mass[i].iter().map(|(x, p)| (*x, *p)).collect();
        let total: f64 = here.iter().map(|(_, p)| p).sum();
        match plan.node(i as u16)? {
            Node::Done { goal } => {
                let g = t.goals.get(usize::from(goal))?;
                f.success_probability += here
                    .iter()
                    .filter(|(x, _)| g.contains(x))
                    .map(|(_, p)| p)
                    .sum::<f64>();
            }
            Node::Act { action, next } => {
                f.expected_steps += total;
                let a = r.actions.get(usize::from(action)).copied().flatten()?;
                let act = &t.actions[a];
                for (x, p) in here {
                    let outcomes = &act.effect[x];
                    for (k, y) in outcomes.iter().enumerate() {
                        let q = t.odds.outcome(a, x, k, outcomes.len());
                        *mass[usize::from(next)].entry(*y).or_default() += p * q;
                    }
                }
            }
            Node::Sense { sensor, first_edge } => {
                f.expected_steps += total;
                let s = r.sensors.get(usize::from(sensor)).copied().flatten()?;
                let sen = &t.sensors[s];
                for (x, p) in here {
                    let readings = &sen.consistent[x];
                    for (k, d) in readings.iter().enumerate() {
                        let q = t.odds.reading(s, x, k, readings.len());
                        let c = plan.child(first_edge, *d as u8)?;
                        *mass[usize::from(c)].entry(x).or_default() += p * q;
                    }
                }
            }
        }
    }
    Some(f)
}
