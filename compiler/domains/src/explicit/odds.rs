//! Nature's probabilities in an explicit task (the paper's section 7):
//! a prior over the initial states, each action's outcomes in each state,
//! and each sensor's readings in each state. Every one is optional: where
//! a task gives none, nature is uniform over the listed outcomes.

/// Probabilities, each list in the order of the task's own (sorted)
/// list it weighs; an empty list, or one missing, is uniform.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Odds {
    /// Over `FiniteTask::initial`.
    pub prior: Vec<f64>,
    /// `actions[a][x][k]`: of action `a` in state `x` ending in
    /// `effect[x][k]`.
    pub actions: Vec<Vec<Vec<f64>>>,
    /// `sensors[s][x][k]`: of sensor `s` reading `consistent[x][k]` in
    /// state `x`.
    pub sensors: Vec<Vec<Vec<f64>>>,
    /// Where the task gave none, the default taken, in words.
    pub defaults: Vec<String>,
}

impl Odds {
    /// The prior probability of the `k`-th of `n` initial states.
    pub fn prior(&self, k: usize, n: usize) -> f64 {
        self.prior.get(k).copied().unwrap_or(1.0 / n as f64)
    }

    /// The probability that action `a` in state `x` ends in the `k`-th of
    /// its `n` outcomes.
    pub fn outcome(&self, a: usize, x: usize, k: usize, n: usize) -> f64 {
        pick(&self.actions, a, x, k).unwrap_or(1.0 / n as f64)
    }

    /// The probability that sensor `s` in state `x` reads the `k`-th of
    /// its `n` consistent readings.
    pub fn reading(&self, s: usize, x: usize, k: usize, n: usize) -> f64 {
        pick(&self.sensors, s, x, k).unwrap_or(1.0 / n as f64)
    }
}

fn pick(v: &[Vec<Vec<f64>>], i: usize, x: usize, k: usize) -> Option<f64> {
    v.get(i)?.get(x)?.get(k).copied()
}
