//! An independent check of a table against a finite task (`gwn verify`).
//!
//! It shares nothing with the planner: no bitsets, no beliefs, no search.
//! It follows every world state through the table, node by node (children
//! always follow parents), taking every outcome an action may have and every
//! reading a sensor may give in that state, and checks that each path ends at
//! a `Done` whose goal holds the state, within the table's stated depth. A
//! stochastic plan's hopeful and give-up leaves end paths too: counted
//! apart (hopeful ends, and of them those whose claimed goal holds the
//! state; give-ups), never failures.
//! Tray tasks are checked the same way over their states, each tilt's
//! outcome recomputed by the mechanics ([`crate::tray::check`]).

use super::{FiniteAction, FiniteSensor, FiniteTask};
use crate::report::{Ends, Reach, Verdict};
use gwn_runtime::{Action, DomainKind, Node, Plan, Sensor};
use std::collections::{BTreeMap, BTreeSet};

/// Which of a finite task's actions and sensors each of a plan's action and
/// sensor records stands for (`None`: it matches none).
#[derive(Clone, Debug)]
pub struct Resolution {
    pub actions: Vec<Option<usize>>,
    pub sensors: Vec<Option<usize>>,
}

impl Resolution {
    /// A finite plan's records, by their indexes.
    pub fn finite(t: &FiniteTask, plan: &Plan<'_>) -> Resolution {
        Resolution {
            actions: (0..plan.action_count())
                .map(|i| match plan.action(i) {
                    Some(Action::Finite { index }) => {
                        (usize::from(index) < t.actions.len()).then_some(usize::from(index))
                    }
                    _ => None,
                })
                .collect(),
            sensors: (0..plan.sensor_count())
                .map(|i| match plan.sensor(i) {
                    Some(Sensor::Finite { index, readings }) => t
                        .sensors
                        .get(usize::from(index))
                        .filter(|s| s.readings.len() == usize::from(readings))
                        .map(|_| usize::from(index)),
                    _ => None,
                })
                .collect(),
        }
    }

    pub fn action<'t>(&self, t: &'t FiniteTask, i: u16) -> Option<&'t FiniteAction> {
        self.actions
            .get(usize::from(i))
            .copied()
            .flatten()
            .and_then(|k| t.actions.get(k))
    }

    pub fn sensor<'t>(&self, t: &'t FiniteTask, i: u16) -> Option<&'t FiniteSensor> {
        self.sensors
            .get(usize::from(i))
            .copied()
            .flatten()
            .and_then(|k| t.sensors.get(k))
    }
}

/// Checks a plan whose records `r` resolves to `t`'s actions and sensors.
pub fn check(
    t: &FiniteTask,
    r: &Resolution,
    plan: &Plan<'_>,
    kind: DomainKind,
) -> (Verdict, Reach) {
    let mut problems = header_problems(t, plan, kind);
    let (reach, pairs, ends) = forward(t, r, plan, &mut problems);
    let to_go = backward(t, r, plan, &reach);
    let worst = to_go
        .get(usize::from(plan.root()))
        .and_then(|m| m.values().max().copied())
        .unwrap_or(0);
    let verdict = Verdict::of_runs(plan, pairs, worst, problems).with_ends(ends);
    let reach = Reach {
        labels: reach
            .iter()
            .map(|m| t.set_name(m.iter().copied()))
            .collect(),
        states: reach.into_iter().map(|m| m.into_iter().collect()).collect(),
        steps_to_go: to_go
            .iter()
            .map(|m| m.values().max().copied().unwrap_or(0))
            .collect(),
    };
    (verdict, reach)
}

/// Whether the plan is for `kind` and has the task's goals.
fn header_problems(t: &FiniteTask, plan: &Plan<'_>, kind: DomainKind) -> Vec<String> {
    let mut problems = Vec::new();
    if plan.domain() != kind {
        problems.push(format!(
            "the plan is for the {:?} domain, the task for the {kind:?} domain",
            plan.domain()
        ));
    }
    if usize::from(plan.goal_count()) != t.goals.len() {
        problems.push(format!(
            "the plan has {} goals, the task {}",
            plan.goal_count(),
            t.goals.len()
        ));
    }
    problems
}

/// The states that reach each node from the initial ones, the (node,
/// state) pairs followed, and how many ended at stochastic leaves.
fn forward(
    t: &FiniteTask,
    r: &Resolution,
    plan: &Plan<'_>,
    problems: &mut Vec<String>,
) -> (Vec<BTreeSet<usize>>, usize, Ends) {
    let n = usize::from(plan.node_count());
    let mut reach: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
    if let Some(r) = reach.get_mut(usize::from(plan.root())) {
        r.extend(t.initial.iter().copied());
    }
    let mut pairs = 0;
    let mut ends = Ends::default();
    for i in 0..n {
        let here: Vec<usize> = reach[i].iter().copied().collect();
        pairs += here.len();
        if here.is_empty() {
            continue;
        }
        match plan.node(i as u16) {
            Some(node) => ends += visit(t, r, plan, (i, node), &here, &mut reach, problems),
            None => problems.push(format!("node {i} cannot be read")),
        }
    }
    (reach, pairs, ends)
}

/// Follows the states `here` through node `i`: into its successors'
/// `reach`, or checked against its goal; counts them if `i` is a
/// stochastic leaf.
fn visit(
    t: &FiniteTask,
    r: &Resolution,
    plan: &Plan<'_>,
    (i, node): (usize, Node),
    here: &[usize],
    reach: &mut [BTreeSet<usize>],
    problems: &mut Vec<String>,
) -> Ends {
    match node {
        Node::Hopeful { goal, .. } => {
            let Some(g) = t.goals.get(usize::from(goal)) else {
                problems.push(format!("node {i}: goal {goal} is not in the task"));
                return Ends::default();
            };
            return Ends {
                hopeful: here.len(),
                hopeful_right: here.iter().filter(|x| g.contains(x)).count(),
                gave_up: 0,
            };
        }
        Node::GiveUp => {
            return Ends {
                gave_up: here.len(),
                ..Ends::default()
            }
        }
        Node::Done { goal } => match t.goals.get(usize::from(goal)) {
            Some(g) => {
                let bad: Vec<usize> = here.iter().copied().filter(|x| !g.contains(x)).collect();
                if !bad.is_empty() {
                    problems.push(format!(
                        "node {i} claims goal {} but the state may be {}",
                        t.set_name(g.iter().copied()),
                        t.set_name(bad)
                    ));
                }
            }
            None => problems.push(format!("node {i}: goal {goal} is not in the task")),
        },
        Node::Act { action: a, next } => match r.action(t, a) {
            Some(act) => {
                for x in here {
                    reach[usize::from(next)].extend(act.effect[*x].iter().copied());
                }
            }
            None => problems.push(format!("node {i}: action {a} does not match the task")),
        },
        Node::Sense {
            sensor: s,
            first_edge,
        } => match r.sensor(t, s) {
            Some(sen) => {
                for x in here {
                    for &d in &sen.consistent[*x] {
                        match plan.child(first_edge, d as u8) {
                            Some(c) => {
                                reach[usize::from(c)].insert(*x);
                            }
                            None => problems.push(format!(
                                "node {i}: {} may read {} in state {}, and the plan has no branch for it",
                                sen.name, sen.readings[d], t.states[*x]
                            )),
                        }
                    }
                }
            }
            None => problems.push(format!("node {i}: sensor {s} does not match the task")),
        },
    }
    Ends::default()
}

/// Worst case, backwards: per (node, state), the longest run to a Done.
fn backward(
    t: &FiniteTask,
    r: &Resolution,
    plan: &Plan<'_>,
    reach: &[BTreeSet<usize>],
) -> Vec<BTreeMap<usize, u32>> {
    let n = usize::from(plan.node_count());
    let mut to_go: Vec<BTreeMap<usize, u32>> = vec![BTreeMap::new(); n];
    for i in (0..n).rev() {
        for &x in &reach[i] {
            let d = match plan.node(i as u16) {
                Some(Node::Act { action: a, next }) => r.action(t, a).map_or(0, |act| {
                    1 + act.effect[x]
                        .iter()
                        .map(|y| to_go[usize::from(next)].get(y).copied().unwrap_or(0))
                        .max()
                        .unwrap_or(0)
                }),
                Some(Node::Sense {
                    sensor: s,
                    first_edge,
                }) => r.sensor(t, s).map_or(0, |sen| {
                    1 + sen.consistent[x]
                        .iter()
                        .filter_map(|d| plan.child(first_edge, *d as u8))
                        .map(|c| to_go[usize::from(c)].get(&x).copied().unwrap_or(0))
                        .max()
                        .unwrap_or(0)
                }),
                Some(Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp) | None => 0,
            };
            to_go[i].insert(x, d);
        }
    }
    to_go
}

/// Names a plan's records after `t`'s actions, sensors, readings and goals,
/// where the records refer to them by index (finite records, and the tray's
/// beams).
pub fn name_records(t: &FiniteTask, plan: &Plan<'_>, labels: &mut crate::render::Labels) {
    for (i, name) in labels.actions.iter_mut().enumerate() {
        if let Some(Action::Finite { index }) = plan.action(i as u16) {
            *name = t
                .actions
                .get(usize::from(index))
                .map_or(format!("action#{index}?"), |a| a.name.clone());
        }
    }
    for (i, (name, readings)) in labels
        .sensors
        .iter_mut()
        .zip(labels.readings.iter_mut())
        .enumerate()
    {
        if let Some(Sensor::Finite { index, .. } | Sensor::Beam { index }) = plan.sensor(i as u16) {
            let s = t.sensors.get(usize::from(index));
            *name = s.map_or(format!("sensor#{index}?"), |s| s.name.clone());
            for (b, r) in readings.iter_mut().enumerate() {
                if let Some(text) = s.and_then(|s| s.readings.get(b)) {
                    *r = text.clone();
                }
            }
        }
    }
    for (g, name) in labels.goals.iter_mut().enumerate() {
        if let Some(set) = t.goals.get(g) {
            *name = format!("goal {g} {}", t.set_name(set.iter().copied()));
        }
    }
}
