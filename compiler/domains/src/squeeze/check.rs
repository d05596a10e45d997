//! Checking squeeze tables point by point (`gwn verify`).
//!
//! The check follows single orientations through the table with
//! [`super::settle::settle`], which descends the contact geometry of the hull
//! directly: no arcs, no ticks, no diameter-function pieces and nothing of
//! the planner. It starts from the whole circle of orientations (and 7,200
//! single ones spread over it): at each node a set of orientations is cut
//! where the node's behaviour may change (a squeeze's critical angles: its
//! breakpoints, maxima and friction-cone edges; a reading's threshold
//! crossings), each piece then follows one orientation of it, and each cut
//! itself is followed as a point. So the check is exact for the point
//! model, which `settle::tests` holds to changing only at those angles. The
//! host rig of `gwn simulate` ([`super::sim`]) follows orientations the
//! same way.

mod expand;
mod figures;
mod grasp;
mod labels;
mod window;

use expand::expand_all;
use grasp::gripper_problems;
use window::dedup;

use super::mechanics::{self, wrap};
use super::settle::Settler;
use super::SqueezeTask;
use crate::report::{Ends, Reach, Verdict};
use gwn_runtime::{Action, Node, Plan, Sensor};

/// Orientations sampled by `verify`, evenly over one period.
pub const SAMPLES: usize = 7200;
/// Final orientations closer than this (radians) are the same.
pub const SAME: f64 = 1e-5;

/// One orientation in flight: angle, jaw angle if grasped, steps so far.
#[derive(Clone, Copy, Debug)]
struct Item {
    theta: f64,
    /// The item stands for every orientation from `theta` to `theta +
    /// span` (0: the one orientation `theta`).
    span: f64,
    jaw: Option<f64>,
    /// The last squeeze's jaw angle, kept after the jaws open.
    held: Option<f64>,
    /// The jaws' angle in the part's frame at the last squeeze, the same
    /// for every orientation the item stands for (a part that slid to a
    /// stop, whatever the wrist's error): `None` where it follows from
    /// `held - theta` (no error, or the part stayed cocked).
    rel: Option<f64>,
    steps: u32,
    /// The probability of the runs the item stands for, under the task's
    /// prior (0 for the sampled orientations, which stand for none).
    mass: f64,
}

impl Item {
    /// Where the commanded jaws leave the part: for a part slid to a stop,
    /// `held - rel` (the wrist's error aside); else the item's start.
    fn nominal(&self, period: f64) -> f64 {
        match (self.rel, self.held) {
            (Some(r), Some(j)) => wrap(j - r, period),
            _ => self.theta,
        }
    }
}

pub(crate) fn circular_gap(a: f64, b: f64, p: f64) -> f64 {
    let d = wrap(a - b, p);
    d.min(p - d)
}

/// Readings the sensor may give for width `w`: the range of branches.
fn branches(t: &SqueezeTask, plan: &Plan<'_>, s: Sensor, w: f64) -> Option<(u8, u8)> {
    let spec = t.sensor.as_ref()?;
    let raw = |r: f64| (r * spec.counts_per_mm).round() as i32;
    let lo = plan.branch(s, raw(w - spec.tolerance_mm))?;
    let hi = plan.branch(s, raw(w + spec.tolerance_mm))?;
    Some((lo, hi))
}

/// What one node does to one orientation: its successors, or a problem.
fn successors(
    t: &SqueezeTask,
    settler: &Settler<'_>,
    plan: &Plan<'_>,
    node: Node,
    it: Item,
) -> Result<Vec<(u16, Item)>, String> {
    let hull = &t.part.hull;
    match node {
        Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp => Ok(Vec::new()),
        Node::Act { action, next } => match plan.action(action) {
            Some(Action::Squeeze { angle }) => {
                let a = f64::from(angle);
                let outcomes = settler.settle(a - it.theta);
                // Where the part may end in either of two places, each is
                // taken as equally likely (as the planner's model does).
                let mass = it.mass / outcomes.len().max(1) as f64;
                Ok(outcomes
                    .into_iter()
                    .map(|phi| {
                        let stayed = settler.cocked(phi)
                            && circular_gap(phi, a - it.theta, t.period) < 1e-12;
                        let item = Item {
                            theta: wrap(a - phi, t.period),
                            span: 0.0,
                            jaw: Some(a),
                            held: Some(a),
                            rel: (!stayed).then_some(wrap(phi, t.period)),
                            steps: it.steps + 1,
                            mass,
                        };
                        (next, item)
                    })
                    .collect())
            }
            Some(Action::Open) => Ok(vec![(
                next,
                Item {
                    jaw: None,
                    steps: it.steps + 1,
                    ..it
                },
            )]),
            Some(other) => Err(format!(
                "{} is not a squeeze",
                crate::render::action_name(other)
            )),
            None => Err("an unreadable action".into()),
        },
        Node::Sense { sensor, first_edge } => {
            let s = plan.sensor(sensor).ok_or("unreadable sensor")?;
            let jaw = it.jaw.ok_or("sensing with the jaws open")?;
            let w = mechanics::width(hull, it.rel.unwrap_or(jaw - it.theta));
            let (lo, hi) = branches(t, plan, s, w).ok_or("the task has no sensor for this plan")?;
            (lo..=hi)
                .map(|b| match plan.child(first_edge, b) {
                    Some(c) => Ok((
                        c,
                        Item {
                            steps: it.steps + 1,
                            mass: it.mass * figures::reading_share(t, plan, s, w, b),
                            ..it
                        },
                    )),
                    None => Err(format!(
                        "at orientation {:.4}° the width is {w:.3} mm and reading branch {b} has no continuation",
                        it.theta.to_degrees()
                    )),
                })
                .collect()
        }
    }
}

/// Critical jaw angles inside `(lo, hi)`: `sorted` (in `[0, 2π)`)
/// repeated every turn.
fn within(sorted: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    let tau = 2.0 * std::f64::consts::PI;
    let mut out = Vec::new();
    let mut base = (lo / tau).floor() * tau;
    while base < hi && !sorted.is_empty() {
        let from = sorted.partition_point(|c| base + c <= lo);
        out.extend(
            sorted[from..]
                .iter()
                .map(|c| base + c)
                .take_while(|x| *x < hi),
        );
        base += tau;
    }
    out
}

/// The pieces that `cuts` (critical jaw angles, sorted) cut an item's
/// orientations into at jaw angle `a`: `(start, span)` of each, the cuts
/// themselves as pieces of span 0. Within a piece, the jaw angle `a - θ`
/// meets no cut.
fn pieces(it: &Item, a: f64, cuts: &[f64]) -> Vec<(f64, f64)> {
    let end = it.theta + it.span;
    let mut at: Vec<f64> = within(cuts, a - end, a - it.theta)
        .into_iter()
        .map(|phi| a - phi)
        .collect();
    at.reverse();
    let mut out = Vec::new();
    let mut start = it.theta;
    for c in at {
        if c > start {
            out.push((start, c - start));
        }
        out.push((c, 0.0));
        start = c;
    }
    if end > start {
        out.push((start, end - start));
    }
    out
}

/// Critical jaw angles for `verify`: of a squeeze ([`Settler::critical`])
/// and of a reading (where the width crosses a threshold's rounding edge
/// widened by the tolerance, [`Settler::crossings`]); sorted.
struct Cuts {
    squeeze: Vec<f64>,
    reading: Vec<f64>,
}

impl Cuts {
    fn new(t: &SqueezeTask, plan: &Plan<'_>, settler: &Settler<'_>) -> Cuts {
        let mut reading = Vec::new();
        if let Some(spec) = &t.sensor {
            for s in 0..plan.sensor_count() {
                if let Some(Sensor::Separation { bins, first }) = plan.sensor(s) {
                    for k in 0..u16::from(bins.saturating_sub(1)) {
                        if let Some((count, _)) = plan.threshold(first.saturating_add(k)) {
                            let edge = (f64::from(count) - 0.5) / spec.counts_per_mm;
                            for w in [edge - spec.tolerance_mm, edge + spec.tolerance_mm] {
                                reading.extend(settler.crossings(w));
                            }
                        }
                    }
                }
            }
        }
        reading.sort_by(f64::total_cmp);
        reading.dedup();
        Cuts {
            squeeze: settler.critical(),
            reading,
        }
    }
}

/// How a node cuts an item: at a jaw angle, by the squeeze's or the
/// reading's critical angles; not at all (a node acting on the whole item
/// alike); or not at all because it ends the run.
enum At<'c> {
    Cut(f64, &'c [f64]),
    Whole,
    Leaf,
}

impl Cuts {
    fn at(&self, plan: &Plan<'_>, node: Node, it: &Item) -> Result<At<'_>, String> {
        Ok(match node {
            Node::Act { action, .. } => match plan.action(action) {
                Some(Action::Squeeze { angle }) => At::Cut(f64::from(angle), &self.squeeze),
                _ => At::Whole,
            },
            Node::Sense { .. } => {
                At::Cut(it.jaw.ok_or("sensing with the jaws open")?, &self.reading)
            }
            Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp => At::Leaf,
        })
    }
}

/// What [`verify`] follows: the items at each node, the problems met on
/// the way, and the counts it reports.
struct Walk {
    at: Vec<Vec<Item>>,
    problems: Vec<String>,
    pairs: usize,
    worst: u32,
    labels: Vec<String>,
    ends: Ends,
}

pub fn verify(t: &SqueezeTask, plan: &Plan<'_>) -> (Verdict, Reach) {
    let Walk {
        at,
        problems,
        pairs,
        worst,
        labels,
        ends,
    } = walk(t, plan, true, true);
    let mut verdict = Verdict::of_runs(plan, pairs, worst, problems).with_ends(ends);
    if let Some(f) = figures::figures(t, plan, &at) {
        verdict.add(figures::promise_problems(t, plan, &at, &f));
        verdict.success_probability = Some(f.success_probability);
        verdict.expected_steps = Some(f.expected_steps);
    }
    verdict.add(gripper_problems(t, plan, &at, true));
    verdict.add(super::fields::problems(t, plan));
    let steps_to_go = steps_to_go(plan, &at);
    (
        verdict,
        Reach {
            states: Vec::new(),
            labels,
            steps_to_go,
        },
    )
}

/// One part's runs through a table of a several-part task
/// ([`super::several::check`]): what [`verify`] finds of them, with the
/// goal rule (one orientation at each goal) and the gripper section's
/// grasps only when `oriented`.
pub(crate) struct Followed {
    pub problems: Vec<String>,
    pub pairs: usize,
    pub worst: u32,
    /// The `Done` nodes the runs end at.
    pub ends: Vec<u16>,
    pub labels: Vec<String>,
    pub steps_to_go: Vec<u32>,
}

pub(crate) fn follow(t: &SqueezeTask, plan: &Plan<'_>, oriented: bool) -> Followed {
    let w = walk(t, plan, oriented, true);
    let mut problems = w.problems;
    problems.extend(gripper_problems(t, plan, &w.at, oriented));
    let ends = (0..plan.node_count())
        .filter(|i| matches!(plan.node(*i), Some(Node::Done { .. })))
        .filter(|i| !w.at[usize::from(*i)].is_empty())
        .collect();
    Followed {
        problems,
        pairs: w.pairs,
        worst: w.worst,
        ends,
        steps_to_go: steps_to_go(plan, &w.at),
        labels: w.labels,
    }
}

/// Follows the whole circle (and the samples, if `samples`) through the
/// table; `goals`: whether each goal must hold one orientation.
fn walk(t: &SqueezeTask, plan: &Plan<'_>, goals: bool, samples: bool) -> Walk {
    let settler = Settler::for_task(t);
    let n = usize::from(plan.node_count());
    let mut problems: Vec<String> = Vec::new();
    if plan.domain() != gwn_runtime::DomainKind::Squeeze {
        problems.push(format!(
            "the plan is for the {:?} domain, the task is squeeze",
            plan.domain()
        ));
    }
    let mut at: Vec<Vec<Item>> = vec![Vec::new(); n];
    if let Some(root) = at.get_mut(usize::from(plan.root())) {
        // The whole circle, and evenly spread orientations beside it.
        let first = if samples { 0 } else { SAMPLES };
        root.extend((first..=SAMPLES).map(|i| Item {
            theta: i as f64 / SAMPLES as f64 * t.period,
            span: if i == SAMPLES { t.period } else { 0.0 },
            jaw: None,
            held: None,
            rel: None,
            steps: 0,
            mass: if i == SAMPLES { 1.0 } else { 0.0 },
        }));
    }
    let cuts = Cuts::new(t, plan, &settler);
    let mut pairs = 0;
    let mut worst = 0;
    let mut labels = vec![String::new(); n];
    let mut ends = Ends::default();
    for i in 0..n {
        let mut items = std::mem::take(&mut at[i]);
        dedup(&mut items, t.period, t.contact.angle_error > 0.0);
        pairs += items.len();
        labels[i] = labels::label(t, &items);
        let Some(node) = plan.node(i as u16) else {
            problems.push(format!("node {i} cannot be read"));
            continue;
        };
        if node.is_leaf() {
            match node {
                Node::Done { .. } if goals => {
                    problems.extend(goal_problems(t, i, &items, &labels[i]))
                }
                Node::Done { .. } => {}
                // A hopeful leaf's goal holds where the orientation is
                // known there, as a goal's must; not holding is no problem.
                Node::Hopeful { .. } => {
                    let right = goal_problems(t, i, &items, &labels[i]).is_empty();
                    ends.hopeful += items.len();
                    ends.hopeful_right += if right { items.len() } else { 0 };
                }
                Node::GiveUp => ends.gave_up += items.len(),
                Node::Act { .. } | Node::Sense { .. } => {}
            }
            worst = items.iter().map(|x| x.steps).fold(worst, u32::max);
            at[i] = items;
            continue;
        }
        let (next, problem) = expand_all(t, &settler, plan, node, &items, &cuts);
        // Room first: the root's thousands of samples go to one child.
        let mut room: rustc_hash::FxHashMap<u16, usize> = rustc_hash::FxHashMap::default();
        for (c, _) in &next {
            *room.entry(*c).or_default() += 1;
        }
        for (c, k) in room {
            if let Some(v) = at.get_mut(usize::from(c)) {
                v.reserve(k);
            }
        }
        for (c, x) in next {
            at[usize::from(c)].push(x);
        }
        if let Some(p) = problem {
            problems.push(format!("node {i}: {p}"));
        }
        at[i] = items;
    }
    Walk {
        at,
        problems,
        pairs,
        worst,
        labels,
        ends,
    }
}

/// Whether the runs that end at goal node `i` (`items`, named `label`)
/// end in one orientation, released if the task says so.
fn goal_problems(t: &SqueezeTask, i: usize, items: &[Item], label: &str) -> Vec<String> {
    let mut problems = Vec::new();
    if let Some(first) = items.first() {
        // Held, the part is where the jaws hold it: in their frame. Let go,
        // it lies where the last jaws were, known to the wrist's error.
        let spread = if items.iter().all(|x| x.jaw.is_some()) {
            let rel = |x: &Item| x.rel.unwrap_or(x.held.unwrap_or(0.0) - x.theta);
            let r0 = rel(first);
            items
                .iter()
                .map(|x| {
                    circular_gap(rel(x), r0, t.period).max(if x.rel.is_some() {
                        0.0
                    } else {
                        x.span
                    })
                })
                .fold(0.0, f64::max)
        } else {
            let spread = items
                .iter()
                .map(|x| {
                    circular_gap(x.theta, first.theta, t.period)
                        .max(circular_gap(x.theta + x.span, first.theta, t.period))
                        .max(x.span)
                })
                .fold(0.0, f64::max);
            (spread - 2.0 * t.contact.angle_error).max(0.0)
        };
        if spread > SAME {
            problems.push(format!(
                "node {i} is a goal but the orientation may be any of {label}"
            ));
        }
    }
    if t.release && items.iter().any(|x| x.jaw.is_some()) {
        problems.push(format!(
            "node {i}: the task releases the part (goal.release), and runs end here with the jaws closed"
        ));
    }
    problems
}

fn steps_to_go(plan: &Plan<'_>, at: &[Vec<Item>]) -> Vec<u32> {
    let n = at.len();
    let mut to_go = vec![0u32; n];
    for i in (0..n).rev() {
        let reached = |c: u16| !at.get(usize::from(c)).is_none_or(|v| v.is_empty());
        to_go[i] = match plan.node(i as u16) {
            Some(Node::Act { next, .. }) => 1 + to_go[usize::from(next)],
            Some(Node::Sense { sensor, first_edge }) => {
                let count = plan.sensor(sensor).map_or(0, Sensor::branches);
                1 + (0..count)
                    .filter_map(|b| plan.child(first_edge, b))
                    .filter(|c| reached(*c))
                    .map(|c| to_go[usize::from(c)])
                    .max()
                    .unwrap_or(0)
            }
            Some(Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp) | None => 0,
        };
    }
    to_go
}

/// Where each `Done` node leaves the part, as [`verify`] follows the
/// table (so every goal any orientation reaches has one): its orientation,
/// and the jaws' angle in the part's frame at the last squeeze (how the
/// part is held, or was before a release).
pub fn goal_poses(t: &SqueezeTask, plan: &Plan<'_>) -> Vec<Option<(f64, Option<f64>)>> {
    // The cut pieces alone: exact, and a goal's runs all end alike.
    let w = walk(t, plan, true, false);
    w.at.iter()
        .enumerate()
        .map(|(i, items)| match plan.node(i as u16) {
            Some(Node::Done { .. }) => items.first().map(|x| {
                let rel = x.rel.or(x.held.map(|j| wrap(j - x.theta, t.period)));
                // A slid part lies within the wrist's error of where the
                // commanded jaws leave it: there.
                (x.nominal(t.period), rel)
            }),
            // Hopeful leaves claim no pose: nothing proves where they end.
            Some(Node::Act { .. } | Node::Sense { .. } | Node::Hopeful { .. } | Node::GiveUp)
            | None => None,
        })
        .collect()
}

/// The orientation each goal node leaves the part in.
pub fn goal_orientations(t: &SqueezeTask, plan: &Plan<'_>) -> Vec<Option<f64>> {
    goal_poses(t, plan)
        .into_iter()
        .map(|p| p.map(|(theta, _)| theta))
        .collect()
}
