//! A squeeze plan's figures from the check's own walk (`gwn verify`): the
//! probability each item stands for, from the task's prior over the
//! pieces the check cuts the circle into, followed through every squeeze
//! (split evenly where the part may end in two places) and every reading
//! (split by the share of the noise window, uniform in ±tolerance, that
//! falls in each branch's counts).

use super::super::arcs::TICKS;
use super::super::SqueezeTask;
use super::Item;
use crate::explicit::figures::{Figures, CLOSE};
use gwn_runtime::{Node, Plan, Sensor};

/// The share of the readings of a true width `w` (mm) that fall in branch
/// `b` of sensor `s`: the controller rounds `w` plus noise, uniform in
/// ±tolerance, to whole counts and compares them with the thresholds.
pub(super) fn reading_share(t: &SqueezeTask, plan: &Plan<'_>, s: Sensor, w: f64, b: u8) -> f64 {
    let (Some(spec), Sensor::Separation { bins, first }) = (&t.sensor, s) else {
        return 1.0;
    };
    // Branch k holds widths in [edge(k - 1), edge(k)): a count of at
    // least T is read from T - 1/2 counts on.
    let edge = |k: i32| -> f64 {
        if k < 0 {
            return f64::NEG_INFINITY;
        }
        if k >= i32::from(bins) - 1 {
            return f64::INFINITY;
        }
        plan.threshold(first.saturating_add(k as u16))
            .map_or(f64::INFINITY, |(c, _)| {
                (f64::from(c) - 0.5) / spec.counts_per_mm
            })
    };
    let (lo, hi) = (edge(i32::from(b) - 1), edge(i32::from(b)));
    let tol = spec.tolerance_mm;
    if tol <= 0.0 {
        return f64::from(u8::from(lo <= w && w < hi));
    }
    let overlap = (hi.min(w + tol) - lo.max(w - tol)).max(0.0);
    overlap / (2.0 * tol)
}

/// The plan's success probability and expected steps from the walk's
/// items (`at`, per node); `None` with friction (its probabilities are not
/// modelled) or where a hopeful end is reached (its claimed orientation is
/// not known to the table).
pub(super) fn figures(t: &SqueezeTask, plan: &Plan<'_>, at: &[Vec<Item>]) -> Option<Figures> {
    if t.friction > 0.0 {
        return None;
    }
    let mut f = Figures {
        success_probability: 0.0,
        expected_steps: 0.0,
    };
    for (i, items) in at.iter().enumerate() {
        let m: f64 = items.iter().map(|x| x.mass).sum();
        match plan.node(i as u16)? {
            Node::Done { .. } => f.success_probability += m,
            Node::Act { .. } | Node::Sense { .. } => f.expected_steps += m,
            Node::Hopeful { .. } if m > 0.0 => return None,
            Node::Hopeful { .. } | Node::GiveUp => {}
        }
    }
    Some(f)
}

/// How far the planner's figures may be from the check's: the planner
/// rounds each critical angle to its tick grid ([`TICKS`] to a period), so
/// each of the part's critical angles (at most 4 per hull vertex) may move
/// half a tick of prior mass into its neighbour, once per step.
fn allowance(t: &SqueezeTask, plan: &Plan<'_>) -> f64 {
    let tick = t.period / f64::from(TICKS);
    let copies = (std::f64::consts::TAU / t.period).round().max(1.0);
    let cuts = 4.0 * t.part.hull.len() as f64;
    let depth = f64::from(plan.max_depth()) + 1.0;
    CLOSE + cuts * 0.5 * tick * t.prior.max_density() * copies * depth * depth
}

/// Where the plan's promise (a version-2 table) is not what the walk
/// gives, within [`allowance`].
pub(super) fn promise_problems(
    t: &SqueezeTask,
    plan: &Plan<'_>,
    at: &[Vec<Item>],
    f: &Figures,
) -> Vec<String> {
    let Some(promise) = plan.promise() else {
        return Vec::new();
    };
    let close = allowance(t, plan);
    let mut problems = Vec::new();
    for (what, stated, got) in [
        (
            "a success probability of",
            promise.success,
            f.success_probability,
        ),
        (
            "expected steps of",
            promise.expected_steps,
            f.expected_steps,
        ),
    ] {
        if (stated - got).abs() > close {
            problems.push(format!(
                "the plan states {what} {stated}, the table gives {got} (allowing {close:.1e} for the planner's tick grid)"
            ));
        }
    }
    let certain_only = matches!(
        promise.objective,
        gwn_runtime::Objective::Worst | gwn_runtime::Objective::Expected
    );
    for (i, items) in at.iter().enumerate() {
        if let Some(Node::Hopeful { .. } | Node::GiveUp) = plan.node(i as u16) {
            if certain_only && !items.is_empty() {
                problems.push(format!(
                    "node {i} ends uncertain, but the plan's objective promises certain ends"
                ));
            }
        }
    }
    problems
}
