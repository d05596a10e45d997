//! How a search runs: its bounds and limits.

use crate::limits::Deadline;
use crate::objective::Objective;

#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Stop with `SearchError::TooLarge` beyond this many belief nodes.
    pub max_nodes: usize,
    /// Plan with the task's sensors; `false` plans without sensing
    /// (`gwn plan --no-sensing`). Read by the domains, which plan without their sensors when it is `false`.
    pub sensing: bool,
    /// Look only for strategies of at most this many steps: a node at depth
    /// `d` is kept only if `d` plus `Game::lower_bound` stays within it.
    pub bound: Option<u32>,
    /// Stop with `SearchError::Limit` past this deadline.
    pub time_limit: Option<Deadline>,
    /// Stop with `SearchError::Limit` beyond this many bytes resident.
    pub memory_limit: Option<usize>,
    /// What the plan is judged by (`gwn plan --objective`).
    pub objective: Objective,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_nodes: 5_000_000,
            sensing: true,
            bound: None,
            time_limit: None,
            memory_limit: None,
            objective: Objective::Worst,
        }
    }
}
