//! The explicit-state engine: a task given as its states, actions and
//! sensors one by one (the paper's section 3: `a: U × X → P(X)`,
//! `s: X → P(D)`), planned over bitsets of its states ([`FiniteDomain`]),
//! checked state by state ([`check`]) and simulated ([`sim`]). Finite task
//! files ([`crate::finite`]) and the tray model ([`crate::tray::model`])
//! are both made into one.

pub mod check;
pub mod domain;
pub mod figures;
pub mod sim;

pub use domain::FiniteDomain;

pub mod odds;

pub use odds::Odds;

/// A validated finite task; all indexes are in range and lists are sorted.
#[derive(Clone, Debug, PartialEq)]
pub struct FiniteTask {
    pub name: String,
    pub states: Vec<String>,
    pub initial: Vec<usize>,
    pub goals: Vec<Vec<usize>>,
    pub actions: Vec<FiniteAction>,
    pub sensors: Vec<FiniteSensor>,
    /// Nature's probabilities; uniform where the task gives none.
    pub odds: Odds,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FiniteAction {
    pub name: String,
    /// For each state, the states it may end in (never empty).
    pub effect: Vec<Vec<usize>>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FiniteSensor {
    pub name: String,
    pub readings: Vec<String>,
    /// For each state, the readings nature may give in it (never empty).
    pub consistent: Vec<Vec<usize>>,
}

impl FiniteTask {
    /// `{A, B}` from state indexes.
    pub fn set_name(&self, states: impl IntoIterator<Item = usize>) -> String {
        let names: Vec<&str> = states
            .into_iter()
            .map(|s| self.states[s].as_str())
            .collect();
        format!("{{{}}}", names.join(", "))
    }
}
