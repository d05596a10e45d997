//! A squeeze plan's gripper section (`gwn_runtime::gripper::config`): the
//! encoder calibration, the range of squeeze angles the wrist must reach,
//! and how the part is held at each goal. The grasps come from the
//! independent checker ([`super::check::goal_poses`]); each distinct grasp
//! becomes a goal of its own, so that the goal a run ends in tells the
//! controller how the part lies between the jaws.

use super::arcs::{self, Arcs};
use super::check::{circular_gap, goal_poses};
use super::domain::SqueezeDomain;
use super::{SqueezeTask, DEFAULT_COUNTS_PER_MM};
use gwn_planner::compile::CompileError;
use gwn_planner::encode::{regoal, EncodeError};
use gwn_runtime::gripper::config;
use gwn_runtime::{Action, Node, Plan, Sensor};

/// Grasps closer than this (radians) are the same.
const SAME_GRASP: f64 = 1e-3;

/// `table` with its `Done` nodes' goals one per distinct grasp and the
/// gripper section in place.
pub fn gripper_section(t: &SqueezeTask, table: &[u8]) -> Result<Vec<u8>, CompileError> {
    let format = |m: String| CompileError::Encode(EncodeError::Format(m));
    let plan = Plan::parse(table).map_err(|e| format(format!("the table does not load: {e}")))?;
    refuse_hopeful(&plan).map_err(format)?;
    let poses = goal_poses(t, &plan);
    // Goals the rigid sampler never reaches (only an overshoot past a
    // shallow minimum leads there): their grasp from the planner's model.
    let (modelled, reached) = model_grasps(t, &plan);
    let mut grasps: Vec<f64> = Vec::new();
    let mut goal_of = vec![0u16; usize::from(plan.node_count())];
    for i in 0..plan.node_count() {
        if let Some(Node::Done { .. }) = plan.node(i) {
            let grasp = match poses.get(usize::from(i)).copied().flatten() {
                Some((_, Some(g))) => g,
                // A plan that never squeezes holds nothing: a zero grasp.
                Some((_, None)) => 0.0,
                None => match (
                    modelled.get(usize::from(i)).copied().flatten(),
                    reached[usize::from(i)],
                ) {
                    (Some(g), _) => g,
                    // Reached by neither (only the search's widened cocked
                    // arcs lead there): never used, so any grasp will do.
                    (None, false) => grasps.first().copied().unwrap_or(0.0),
                    (None, true) => {
                        return Err(format(format!(
                            "the model leaves more than one orientation at goal node {i}"
                        )))
                    }
                },
            };
            let k = match grasps
                .iter()
                .position(|g| circular_gap(*g, grasp, t.period) < SAME_GRASP)
            {
                Some(k) => k,
                None => {
                    grasps.push(grasp);
                    grasps.len() - 1
                }
            };
            goal_of[usize::from(i)] = k as u16;
        }
    }
    if grasps.is_empty() {
        grasps.push(0.0);
    }
    let wrist = wrist_range(&plan);
    let counts = t
        .sensor
        .as_ref()
        .map_or(DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm);
    let g32: Vec<f32> = grasps
        .iter()
        .map(|g| (*g as f32).min(std::f32::consts::PI.next_down()))
        .collect();
    let mut rig = vec![0u8; config::HEAD_BYTES + 4 * g32.len()];
    config::write(
        counts as f32,
        (wrist.0 as f32, wrist.1 as f32),
        &g32,
        &mut rig,
    )
    .ok_or_else(|| {
        format(format!(
            "{} grasps do not fit the gripper section",
            g32.len()
        ))
    })?;
    Ok(regoal(
        table,
        |node, _| goal_of[usize::from(node)],
        grasps.len(),
        &rig,
    )?)
}

/// The range of squeeze angles the plan turns the wrist to (degrees).
fn wrist_range(plan: &Plan<'_>) -> (f64, f64) {
    let angles: Vec<f64> = (0..plan.action_count())
        .filter_map(|i| match plan.action(i) {
            Some(Action::Squeeze { angle }) => Some(f64::from(angle).to_degrees()),
            _ => None,
        })
        .collect();
    let lo = angles.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if angles.is_empty() {
        (0.0, 0.0)
    } else {
        (lo, hi)
    }
}

/// A goal here is a grasp, and a hopeful end would have to name the grasp
/// of the orientation it hopes for: not built yet, so no such table is
/// written rather than one that names a wrong grasp.
fn refuse_hopeful(plan: &Plan<'_>) -> Result<(), String> {
    if (0..plan.node_count()).any(|i| matches!(plan.node(i), Some(Node::Hopeful { .. }))) {
        return Err(
            "a squeeze plan that ends hopeful (within:K, chance:P below certainty) cannot yet name \
             the grasp it hopes for, so it is not written; plans whose every end is certain are \
             (--objective expected, or a larger K or P)"
                .into(),
        );
    }
    Ok(())
}

/// The grasp at each goal node by the planner's own model: the squeeze
/// function (with its overshoots) and the sensor's bins, followed through
/// the table in the world frame. `None` where the model leaves more than
/// one orientation, or the jaws open; and whether the model reaches each
/// node at all.
fn model_grasps(t: &SqueezeTask, plan: &Plan<'_>) -> (Vec<Option<f64>>, Vec<bool>) {
    let d = SqueezeDomain::new(t);
    let n = usize::from(plan.node_count());
    let mut at: Vec<Option<(Arcs, Option<u32>)>> = vec![None; n];
    let mut out = vec![None; n];
    let mut reached = vec![false; n];
    if let Some(root) = at.get_mut(usize::from(plan.root())) {
        *root = Some((Arcs::full(), None));
    }
    let merge = |slot: &mut Option<(Arcs, Option<u32>)>, x: Arcs, jaw: Option<u32>| {
        *slot = Some(match slot.take() {
            Some((y, j)) if j == jaw => (Arcs::new([y.arcs(), x.arcs()].concat()), jaw),
            // Different jaws: the model cannot say; keep what came first.
            Some(other) => other,
            None => (x, jaw),
        });
    };
    for i in 0..n {
        let Some((x, jaw)) = at[i].take() else {
            continue;
        };
        reached[i] = true;
        match plan.node(i as u16) {
            Some(Node::Done { .. }) => {
                out[i] = match (x.as_point(), jaw) {
                    (Some(theta), Some(j)) => Some(d.diameter.radians(arcs::sub(j, theta))),
                    _ => None,
                }
            }
            Some(Node::Act { action, next }) => {
                let child = &mut at[usize::from(next)];
                match plan.action(action) {
                    Some(Action::Squeeze { angle }) => {
                        let a = d.diameter.tick(f64::from(angle));
                        merge(child, d.squeeze.apply(&x, a), Some(a));
                    }
                    Some(Action::Open) => merge(child, x, None),
                    _ => {}
                }
            }
            Some(Node::Sense { sensor, first_edge }) => {
                let (Some(Sensor::Separation { bins, .. }), Some(j)) = (plan.sensor(sensor), jaw)
                else {
                    continue;
                };
                let Some(level) = d.levels.iter().find(|l| l.bins == bins) else {
                    continue;
                };
                for (b, phis) in level.consistent.iter().enumerate() {
                    let y = x.intersect(&phis.reflect(j));
                    if let (false, Some(c)) = (y.is_empty(), plan.child(first_edge, b as u8)) {
                        merge(&mut at[usize::from(c)], y, Some(j));
                    }
                }
            }
            // Stochastic leaves hold no grasp the section must name.
            Some(Node::Hopeful { .. } | Node::GiveUp) | None => {}
        }
    }
    (out, reached)
}
