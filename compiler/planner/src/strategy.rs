//! A plan as the planner hands it to the encoder: a DAG of nodes, each
//! with its belief and its choice (an end, an action or a sensing).

use crate::game::Game;

/// A winning strategy as a DAG; node 0 is the root and every child has a
/// larger index than its parent.
#[derive(Debug)]
pub struct Strategy<D: Game> {
    pub nodes: Vec<PlanNode<D>>,
}

#[derive(Debug)]
pub struct PlanNode<D: Game> {
    pub belief: D::Belief,
    /// Worst-case steps from here to a goal.
    pub steps_to_go: u32,
    pub choice: Choice<D>,
}

#[derive(Debug)]
pub enum Choice<D: Game> {
    Done {
        goal: usize,
    },
    /// An end where goal `goal` holds with `probability` (stochastic
    /// objectives only).
    Hope {
        goal: usize,
        probability: f64,
    },
    /// An end where the plan knows no goal can be reached.
    GiveUp,
    Act {
        action: D::Action,
        next: usize,
    },
    Sense {
        sensor: D::Sensor,
        branches: Vec<(u8, usize)>,
    },
}

impl<D: Game> Strategy<D> {
    pub fn worst_case(&self) -> u32 {
        self.nodes.first().map_or(0, |n| n.steps_to_go)
    }

    /// A strategy from nodes in any order whose root (node 0) has the
    /// most steps to go: ordered by decreasing steps to go (so every child
    /// follows its parent; ties by index, the root first), links
    /// renumbered. For domains that build plans of their own.
    pub fn from_unordered(nodes: Vec<PlanNode<D>>) -> Strategy<D> {
        let mut order: Vec<usize> = (0..nodes.len()).collect();
        order.sort_by_key(|i| (std::cmp::Reverse(nodes[*i].steps_to_go), *i));
        let mut position = vec![0; nodes.len()];
        for (k, i) in order.iter().enumerate() {
            position[*i] = k;
        }
        let mut slots: Vec<Option<PlanNode<D>>> = nodes.into_iter().map(Some).collect();
        let nodes = order
            .iter()
            .filter_map(|i| slots[*i].take())
            .map(|mut n| {
                n.choice = match n.choice {
                    Choice::Act { action, next } => Choice::Act {
                        action,
                        next: position[next],
                    },
                    Choice::Sense { sensor, branches } => Choice::Sense {
                        sensor,
                        branches: branches
                            .into_iter()
                            .map(|(b, c)| (b, position[c]))
                            .collect(),
                    },
                    end => end,
                };
                n
            })
            .collect();
        Strategy { nodes }
    }
}
