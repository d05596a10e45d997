//! The gripper section of a squeeze table against the task and the runs
//! ([`super::verify`]).

use super::{circular_gap, Item};
use crate::squeeze::mechanics::wrap;
use crate::squeeze::{SqueezeTask, DEFAULT_COUNTS_PER_MM};
use gwn_runtime::gripper::config;
use gwn_runtime::{Action, Node, Plan};

/// The gripper section against the task and the runs: it decodes, has the
/// task's calibration and a grasp per goal, its wrist range reaches every
/// squeeze, and each goal's grasp is how the runs that end there hold the
/// part.
/// (`grasps`: whether to hold the goals' grasps to the runs.)
pub(super) fn gripper_problems(
    t: &SqueezeTask,
    plan: &Plan<'_>,
    at: &[Vec<Item>],
    grasps: bool,
) -> Vec<String> {
    let Some(c) = config::GripperConfig::decode(plan.rig_config()) else {
        return vec!["the gripper section does not decode".into()];
    };
    let mut out = Vec::new();
    let counts = t
        .sensor
        .as_ref()
        .map_or(DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm) as f32;
    if c.counts_per_mm != counts {
        out.push(format!(
            "the gripper section's calibration is {} counts/mm, the task's {counts}",
            c.counts_per_mm
        ));
    }
    if c.goals() != plan.goal_count() {
        out.push(format!(
            "the gripper section has {} grasps for the table's {} goals",
            c.goals(),
            plan.goal_count()
        ));
    }
    for i in 0..plan.action_count() {
        if let Some(Action::Squeeze { angle }) = plan.action(i) {
            if !c.reaches(angle) {
                out.push(format!(
                    "squeeze {i} at {:.3}° is outside the gripper section's wrist range [{}°, {}°]",
                    f64::from(angle).to_degrees(),
                    c.wrist_min_deg,
                    c.wrist_max_deg
                ));
            }
        }
    }
    for (i, items) in at.iter().enumerate().filter(|_| grasps) {
        let Some(Node::Done { goal }) = plan.node(i as u16) else {
            continue;
        };
        let Some(grasp) = c.grasp(goal) else { continue };
        let held = items
            .iter()
            .filter_map(|x| x.rel.or(x.held.map(|j| wrap(j - x.theta, t.period))))
            .find(|g| circular_gap(*g, f64::from(grasp), t.period) > GRASP_SLACK);
        if let Some(g) = held {
            out.push(format!(
                "node {i}: the runs hold the part at {:.3}°, the gripper section says {:.3}° for goal {goal}",
                g.to_degrees(),
                f64::from(grasp).to_degrees()
            ));
        }
    }
    out
}

/// How far (radians) a goal's grasp may be from the runs': the section
/// holds it as an `f32` from the sampled pose.
const GRASP_SLACK: f64 = 1e-3;
