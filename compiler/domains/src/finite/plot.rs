//! The finite domain's picture: its whole task graph (the paper's Figure
//! 2), with the plan in bold over it, for `gwn dot --task`.

use crate::explicit::{FiniteDomain, FiniteTask};
use crate::graph::{Edge, Graph, Look, Vertex};
use crate::render::arcs_of;
use crate::task::Task;
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::{Describe, Expansion, Game};
use gwn_runtime::Plan;
use std::collections::HashSet;

/// Task graphs larger than this are left out of `dot` output.
pub const TASK_GRAPH_LIMIT: usize = 60;

/// Every belief reachable from the start, with every action and sensing
/// from it (self-loops included), up to [`TASK_GRAPH_LIMIT`] beliefs; the
/// plan's nodes and arcs bold, the rest grey.
pub fn task_graph(t: &FiniteTask, plan: &Plan<'_>) -> Option<Graph> {
    let domain = FiniteDomain::<Wide>::new(t);
    let mut beliefs: indexmap::IndexSet<Wide> = indexmap::IndexSet::new();
    let mut arcs: indexmap::IndexSet<(usize, usize, String, bool)> = indexmap::IndexSet::new();
    beliefs.insert(domain.initial());
    let mut exp = Expansion::default();
    let mut head = 0;
    while head < beliefs.len() {
        let b = beliefs[head].clone();
        if domain.goal(&b).is_none() {
            exp.clear();
            domain.expand(&b, &mut exp);
            for (a, r) in exp.actions.drain(..) {
                let to = beliefs.insert_full(r).0;
                arcs.insert((head, to, domain.action_label(&a), false));
            }
            for (s, range) in exp.sensings.drain(..) {
                for (d, r) in &exp.branches[range] {
                    let to = beliefs.insert_full(r.clone()).0;
                    let label = format!(
                        "{}={}",
                        domain.sensor_label(&s),
                        domain.reading_label(&s, *d)
                    );
                    arcs.insert((head, to, label, true));
                }
            }
        }
        if beliefs.len() > TASK_GRAPH_LIMIT {
            return None;
        }
        head += 1;
    }
    // The belief of each plan node, as verification found it.
    let labels = t.labels(plan);
    let reach = labels.reach.as_ref()?;
    let of_plan: Vec<Option<usize>> = reach
        .states
        .iter()
        .map(|s| beliefs.get_index_of(&Wide::from_members(t.states.len(), s.iter().copied())))
        .collect();
    let mut solution: HashSet<(usize, usize, String)> = HashSet::new();
    for i in 0..plan.node_count() {
        let Some(Some(from)) = of_plan.get(usize::from(i)).copied() else {
            continue;
        };
        for (c, label) in arcs_of(plan, &labels, i) {
            if let Some(Some(to)) = of_plan.get(usize::from(c)).copied() {
                solution.insert((from, to, label));
            }
        }
    }
    let in_plan: HashSet<usize> = of_plan.iter().flatten().copied().collect();
    let mut g = Graph::new("task", "b");
    for (k, b) in beliefs.iter().enumerate() {
        g.nodes.push(Vertex {
            label: domain.describe(b),
            goal: domain.goal(b).is_some(),
            look: if in_plan.contains(&k) {
                Look::Bold
            } else {
                Look::Faded
            },
            row: 0,
        });
    }
    for (from, to, label, sensing) in arcs {
        let bold = solution.contains(&(from, to, label.clone()));
        g.edges.push(Edge {
            from,
            to,
            label,
            and: sensing,
            look: if bold { Look::Bold } else { Look::Faded },
        });
    }
    Some(g)
}
