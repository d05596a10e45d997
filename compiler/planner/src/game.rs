//! The interface between a task domain and the planner, in three parts:
//! - [`Game`]: what a node (a belief: the set of world states consistent
//!   with what the robot knows) is, which actions and sensings are worth
//!   trying from a node and what nodes they lead to, and when a node is won.
//!   The search ([`crate::search`]) knows nothing else about the world.
//! - [`Encode`]: how a strategy's actions and sensings become table records
//!   ([`crate::encode`]).
//! - [`Describe`]: beliefs, actions and readings as text.
//!
//! [`SubsetPruning`] is an optional speed-up a game may opt in to; its
//! contract is checked by [`crate::prune::check`].

use gwn_runtime::table::GoalInfo;
use gwn_runtime::{Action, Sensor};
use std::hash::Hash;

pub trait Game {
    /// A search node. Equal beliefs must hash equal: the planner merges them.
    type Belief: Clone + Eq + Hash + std::fmt::Debug;
    /// One choice of the robot; continuous domains pick a representative of
    /// each class of equivalent actions.
    type Action: Clone + Eq + Hash + std::fmt::Debug;
    type Sensor: Clone + Eq + Hash + std::fmt::Debug;

    fn initial(&self) -> Self::Belief;

    /// The goal that contains `b`, if any.
    fn goal(&self, b: &Self::Belief) -> Option<usize>;

    /// `a ⊆ b`, used to drop dominated actions.
    fn is_subset(&self, a: &Self::Belief, b: &Self::Belief) -> bool;

    /// Pushes the candidate moves from `b` into `out`: each action with its
    /// result, and each sensing with one `(branch, result)` per reading
    /// nature may give (readings with an empty result are left out). The
    /// planner prunes dominated actions and uninformative sensings itself.
    fn expand(&self, b: &Self::Belief, out: &mut Expansion<Self>);

    /// Among moves of equal worst case, the planner takes the sensing with
    /// the lowest rank (coarser readings first); actions rank 0.
    fn sensor_rank(&self, _s: &Self::Sensor) -> u32 {
        0
    }

    /// Opts in to subset pruning, where the game meets [`SubsetPruning`]'s
    /// contract (for some tasks of a domain only, say those without sensors).
    fn subset_pruning(&self) -> Option<&dyn SubsetPruning<Self>> {
        None
    }

    /// Fewest steps from `b` to a goal, or less: never more than the true
    /// value. The search uses it to look only within [`crate::search::Options::bound`].
    fn lower_bound(&self, _b: &Self::Belief) -> u32 {
        0
    }

    /// Whether [`Game::expand`] proposes every move that can matter, so that
    /// the search's strategy is provably shortest; false for a domain that
    /// keeps only some of its moves (a beam).
    fn exact(&self) -> bool {
        true
    }
}

/// An opt-in speed-up: the search may drop an action result when a subset
/// of it is already in the search (reached no later, the search being
/// breadth-first).
///
/// # Contract
/// Sound only for a game without sensings whose actions are monotone (from
/// `Z ⊆ X`, some action takes `Z` inside any result of `X`) and whose goals
/// are closed under subsets: the subset then wins within as few steps, so
/// the root's value is kept (the proof is in [`crate::search`]). The
/// signature is a filter: the search asks [`Game::is_subset`] only when the
/// bits of one signature are among the other's, so `a ⊆ b` must imply
/// `sig(a) & !sig(b) == 0`. [`crate::prune::check`] tests all four on
/// pairs of beliefs, and debug builds of the search assert the first and
/// the last as they go.
pub trait SubsetPruning<G: Game + ?Sized> {
    fn signature(&self, b: &G::Belief) -> u64;
}

/// How a strategy becomes table records.
pub trait Encode: Game {
    /// Where a node's belief sits in the world, for domains that hash
    /// beliefs up to a symmetry (the squeeze domain: up to rotation). The
    /// table needs concrete actions, so the encoder follows each node's frame
    /// along the strategy; sensing never changes it.
    type Frame: Clone + Eq + Hash + Default + std::fmt::Debug;

    /// The frame of an action's result, given the frame it was taken in.
    fn frame_after(&self, frame: &Self::Frame, a: &Self::Action) -> Self::Frame;

    /// The table record for an action taken in `frame`.
    fn action_record(&self, a: &Self::Action, frame: &Self::Frame) -> Action;
    /// The table record for a sensor; parameters go to the data section.
    fn sensor_record(&self, s: &Self::Sensor, data: &mut Vec<u8>) -> Sensor;

    /// An action the table appends before every `Done`, one step more (the
    /// squeeze domain's `Open` when the task releases the part).
    fn release(&self) -> Option<Action> {
        None
    }

    /// The table's rig configuration (calibration); empty by default.
    fn rig_config(&self) -> Vec<u8> {
        Vec::new()
    }

    /// The parts the plan tells apart and, per goal, the part it holds
    /// and what it calibrated (the table's identity section); `None` for
    /// a task of one part and no calibration (the table stays version 1
    /// or 2).
    fn identities(&self) -> Option<Identities> {
        None
    }
}

/// Beliefs and moves as text, for explanations, pictures and the reason
/// nature wins.
pub trait Describe: Game {
    fn describe(&self, b: &Self::Belief) -> String;
    /// The members of a belief (states, or intervals in continuous domains).
    fn member_names(&self, b: &Self::Belief) -> Vec<String>;
    fn action_label(&self, a: &Self::Action) -> String;
    fn sensor_label(&self, s: &Self::Sensor) -> String;
    fn reading_label(&self, s: &Self::Sensor, branch: u8) -> String;
}

/// A game that can be planned, encoded and explained.
pub trait Domain: Game + Encode + Describe {}

impl<D: Game + Encode + Describe> Domain for D {}

/// Counts of action results a domain pruned as "confusing nodes" (the
/// paper's section 6: beyond the scope of its model, so avoided), by kind.
/// The kinds are the domain's own names; in the order first counted,
/// or as given to [`Confusing::in_order`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Confusing(Vec<(&'static str, usize)>);

impl Confusing {
    /// Adds `n` results of `kind`.
    pub fn add(&mut self, kind: &'static str, n: usize) {
        match self.0.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, c)) => *c += n,
            None => self.0.push((kind, n)),
        }
    }

    pub fn get(&self, kind: &str) -> usize {
        self.0
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(0, |(_, c)| *c)
    }

    /// Every kind with its count.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, usize)> + '_ {
        self.0.iter().copied()
    }

    /// Whether nothing was pruned.
    pub fn is_empty(&self) -> bool {
        self.0.iter().all(|(_, c)| *c == 0)
    }

    /// The same counts with `kinds` first, in that order (zero where not
    /// counted), then any others.
    pub fn in_order(&self, kinds: &[&'static str]) -> Confusing {
        let mut out = Confusing(kinds.iter().map(|k| (*k, self.get(k))).collect());
        for (k, c) in self.iter() {
            if !kinds.contains(&k) {
                out.0.push((k, c));
            }
        }
        out
    }

    fn clear(&mut self) {
        self.0.clear();
    }
}

impl std::ops::AddAssign<&Confusing> for Confusing {
    fn add_assign(&mut self, o: &Confusing) {
        for (k, c) in o.iter() {
            self.add(k, c);
        }
    }
}

impl serde::Serialize for Confusing {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, c) in &self.0 {
            map.serialize_entry(k, c)?;
        }
        map.end()
    }
}

/// Reused buffers for [`Game::expand`], so expansion does not allocate.
pub struct Expansion<D: Game + ?Sized> {
    pub actions: Vec<(D::Action, D::Belief)>,
    /// Each sensing and the range of its branches in `branches`.
    pub sensings: Vec<(D::Sensor, std::ops::Range<usize>)>,
    pub branches: Vec<(u8, D::Belief)>,
    /// Action results the domain dropped as confusing.
    pub confusing: Confusing,
    /// Set by a domain whose action results are already distinct and
    /// minimal under [`Game::is_subset`]: the planner then skips its own
    /// pairwise check.
    pub minimal: bool,
}

impl<D: Game + ?Sized> Default for Expansion<D> {
    fn default() -> Self {
        Expansion {
            actions: Vec::new(),
            sensings: Vec::new(),
            branches: Vec::new(),
            confusing: Confusing::default(),
            minimal: false,
        }
    }
}

impl<D: Game + ?Sized> Expansion<D> {
    pub fn clear(&mut self) {
        self.actions.clear();
        self.sensings.clear();
        self.branches.clear();
        self.confusing.clear();
        self.minimal = false;
    }

    pub fn push_action(&mut self, a: D::Action, result: D::Belief) {
        self.actions.push((a, result));
    }

    /// Adds a sensing; `branches` yields `(branch, result)` pairs.
    pub fn push_sensing(
        &mut self,
        s: D::Sensor,
        branches: impl IntoIterator<Item = (u8, D::Belief)>,
    ) {
        let start = self.branches.len();
        self.branches.extend(branches);
        self.sensings.push((s, start..self.branches.len()));
    }
}

/// The parts a plan tells apart and what each goal holds (the table's
/// identity section, version 3).
#[derive(Clone, Debug, PartialEq)]
pub struct Identities {
    /// The parts' names, as the task file gives them.
    pub parts: Vec<String>,
    /// One per goal, in goal order.
    pub goals: Vec<GoalInfo>,
}
