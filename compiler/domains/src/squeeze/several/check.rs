//! `gwn verify` for a squeeze task with several parts, independent of the
//! planner's model: each part is followed through the table by the
//! single-part point check ([`crate::squeeze::check`], which settles
//! orientations on the hull's contact geometry), and every `Done` node a
//! part reaches must be a goal that names that part (and, for the kinds
//! that orient, hold one orientation with the gripper section's grasp).
//! The sensing fields are computed from the task here: bins over every
//! part's widths.

use super::model::{bin_counts, edges, width_range};
use super::SeveralTask;
use crate::report::{Reach, Verdict};
use crate::squeeze::check::follow;
use crate::squeeze::SqueezeTask;
use gwn_runtime::{Node, Plan, Sensor};

/// How far (relative, at least 1 mm) a threshold's `f32` millimetres may
/// be from the task's edge.
const MM_SLACK: f64 = 1e-6;

pub fn verify(t: &SeveralTask, plan: &Plan<'_>) -> (Verdict, Reach) {
    let n = usize::from(plan.node_count());
    let mut problems: Vec<String> = Vec::new();
    let mut pairs = 0;
    let mut worst = 0;
    let mut labels = vec![String::new(); n];
    let mut steps_to_go = vec![0u32; n];
    // Every outline followed: (part, task, how it is named, whether its
    // nodes are labelled); the first of each part is its drawing.
    let mut outlines: Vec<(usize, &SqueezeTask, String, bool)> = Vec::new();
    let mut count = vec![0usize; t.identities.len()];
    for (s, single) in t.shapes.iter().zip(&t.singles) {
        let k = count[s.identity];
        count[s.identity] += 1;
        let who = match k {
            0 => format!("part \"{}\"", s.name),
            _ => format!("part \"{}\" (planned outline {k})", s.name),
        };
        outlines.push((s.identity, single, who, k == 0));
    }
    for (k, (i, single)) in t.held_out.iter().enumerate() {
        let who = format!("part \"{}\" (held-out outline {})", t.identities[*i], k + 1);
        outlines.push((*i, single, who, false));
    }
    for (i, single, who, drawing) in outlines {
        let name = &t.identities[i];
        let f = follow(single, plan, t.kind.oriented());
        for m in f.problems {
            // The gripper section's own fields are the same for every
            // part: said once.
            let m = if m.starts_with("the gripper section") || m.starts_with("squeeze ") {
                m
            } else {
                format!("{who}: {m}")
            };
            if !problems.contains(&m) {
                problems.push(m);
            }
        }
        pairs += f.pairs;
        worst = worst.max(f.worst);
        for (n, l) in f.labels.iter().enumerate().filter(|_| drawing) {
            if !l.is_empty() {
                let sep = if labels[n].is_empty() { "" } else { "; " };
                labels[n] = format!("{}{sep}{name} {l}", labels[n]);
            }
        }
        for (n, s) in f.steps_to_go.iter().enumerate() {
            steps_to_go[n] = steps_to_go[n].max(*s);
        }
        for node in f.ends {
            let Some(Node::Done { goal }) = plan.node(node) else {
                continue;
            };
            problems.extend(goal_problem(t, plan, node, goal, name, &who));
        }
    }
    let mut verdict = Verdict::of_runs(plan, pairs, worst, problems);
    verdict.add(fields(t, plan));
    (
        verdict,
        Reach {
            states: Vec::new(),
            labels,
            steps_to_go,
        },
    )
}

/// Part `p` ends at goal node `node`: the goal must name it, by the
/// table's list of part names (an orientation goal may name none, when
/// parts share its grasp).
fn goal_problem(
    t: &SeveralTask,
    plan: &Plan<'_>,
    node: u16,
    goal: u16,
    name: &str,
    who: &str,
) -> Option<String> {
    let Some(info) = plan.goal_info(goal) else {
        return Some(format!(
            "node {node}: goal {goal} names no part (the table has no goals section)"
        ));
    };
    match info.part.map(|q| plan.part_name(q)) {
        Some(Some(n)) if n == name => None,
        None if t.kind.oriented() => None,
        None => Some(format!(
            "node {node}: {who} ends at goal {goal}, which names no part"
        )),
        Some(n) => Some(format!(
            "node {node}: {who} ends at goal {goal}, which says part \"{}\"",
            n.unwrap_or("(not in the table's list)")
        )),
    }
}

/// Each separation sensor has one of the task's bin counts and the task's
/// bin edges over every part's widths (in mm and in counts), the data
/// section holds nothing else, and the jaws open only if the task says so.
fn fields(t: &SeveralTask, plan: &Plan<'_>) -> Vec<String> {
    let mut out = Vec::new();
    let range = width_range(t);
    let mut read = 0usize;
    for s in 0..plan.sensor_count() {
        let Some(Sensor::Separation { bins, first }) = plan.sensor(s) else {
            continue;
        };
        read += usize::from(bins.saturating_sub(1));
        let Some(spec) = &t.sensor else {
            out.push(format!(
                "sensor {s} reads the finger separation, and the task has no [sensor]"
            ));
            continue;
        };
        if !bin_counts(spec).contains(&bins) {
            out.push(format!("sensor {s} has {bins} bins, not one of the task's"));
            continue;
        }
        let cpm = spec.counts_per_mm;
        for (k, edge) in edges(range, bins).into_iter().enumerate() {
            let Some((counts, mm)) = plan.threshold(first.saturating_add(k as u16)) else {
                out.push(format!("sensor {s} threshold {k} cannot be read"));
                continue;
            };
            let expected = (edge * cpm).round();
            if f64::from(counts) != expected
                || (f64::from(mm) - edge).abs() > MM_SLACK * edge.abs().max(1.0)
            {
                out.push(format!(
                    "sensor {s} threshold {k} is {counts} counts ({mm:.3} mm), where the task's bin edge over the parts' widths is {edge:.3} mm ({expected} counts)"
                ));
            }
        }
    }
    out.extend(crate::squeeze::fields::table_problems(
        plan, read, t.release,
    ));
    out
}
