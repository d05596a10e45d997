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
}
