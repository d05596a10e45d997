//! The finite domain's game: beliefs are bitsets of type `B` over the
//! task's states.

use super::FiniteTask;
use gwn_planner::belief::StateSet;
use gwn_planner::{Describe, Encode, Expansion, Game, SubsetPruning};
use gwn_runtime::{Action, Sensor};

/// A finite task compiled to bitsets of type `B`.
pub struct FiniteDomain<'t, B> {
    task: &'t FiniteTask,
    n: usize,
    initial: B,
    goals: Vec<B>,
    /// `effects[a][x]`: the result of action `a` in state `x`.
    effects: Vec<Vec<B>>,
    /// `preimages[s][d]`: the states in which sensor `s` may read `d`.
    preimages: Vec<Vec<B>>,
}

impl<'t, B: StateSet> FiniteDomain<'t, B> {
    pub fn new(task: &'t FiniteTask) -> Self {
        let n = task.states.len();
        let set = |m: &[usize]| B::from_members(n, m.iter().copied());
        let preimages = task
            .sensors
            .iter()
            .map(|s| {
                (0..s.readings.len())
                    .map(|d| B::from_members(n, (0..n).filter(|x| s.consistent[*x].contains(&d))))
                    .collect()
            })
            .collect();
        FiniteDomain {
            task,
            n,
            initial: set(&task.initial),
            goals: task.goals.iter().map(|g| set(g)).collect(),
            effects: task
                .actions
                .iter()
                .map(|a| a.effect.iter().map(|e| set(e)).collect())
                .collect(),
            preimages,
        }
    }

    pub fn task(&self) -> &FiniteTask {
        self.task
    }
}

impl<B: StateSet> Game for FiniteDomain<'_, B> {
    type Belief = B;
    type Action = u16;
    type Sensor = u16;

    fn initial(&self) -> B {
        self.initial.clone()
    }

    fn goal(&self, b: &B) -> Option<usize> {
        self.goals.iter().position(|g| b.is_subset(g))
    }

    fn is_subset(&self, a: &B, b: &B) -> bool {
        a.is_subset(b)
    }

    fn expand(&self, b: &B, out: &mut Expansion<Self>) {
        for (a, effect) in self.effects.iter().enumerate() {
            let mut r = B::empty(self.n);
            b.for_each(|x| r.union_with(&effect[x]));
            out.push_action(a as u16, r);
        }
        for (s, pre) in self.preimages.iter().enumerate() {
            let branches = pre
                .iter()
                .enumerate()
                .map(|(d, p)| (d as u8, b.intersection(p)))
                .filter(|(_, r)| !r.is_empty());
            out.push_sensing(s as u16, branches);
        }
    }

    /// Without sensors: an action's result grows with its input, and a
    /// subset of a goal set is in it.
    fn subset_pruning(&self) -> Option<&dyn SubsetPruning<Self>> {
        self.preimages.is_empty().then_some(self as _)
    }
}

impl<B: StateSet> SubsetPruning<Self> for FiniteDomain<'_, B> {
    fn signature(&self, b: &B) -> u64 {
        b.fold()
    }
}

impl<B: StateSet> Encode for FiniteDomain<'_, B> {
    type Frame = ();

    fn frame_after(&self, _: &(), _: &u16) {}

    fn action_record(&self, a: &u16, _: &()) -> Action {
        Action::Finite { index: *a }
    }

    fn sensor_record(&self, s: &u16, _: &mut Vec<u8>) -> Sensor {
        Sensor::Finite {
            index: *s,
            readings: self.task.sensors[*s as usize].readings.len() as u8,
        }
    }
}

impl<B: StateSet> Describe for FiniteDomain<'_, B> {
    fn describe(&self, b: &B) -> String {
        self.task.set_name(b.members())
    }

    fn member_names(&self, b: &B) -> Vec<String> {
        b.members()
            .into_iter()
            .map(|s| self.task.states[s].clone())
            .collect()
    }

    fn action_label(&self, a: &u16) -> String {
        self.task.actions[*a as usize].name.clone()
    }

    fn sensor_label(&self, s: &u16) -> String {
        self.task.sensors[*s as usize].name.clone()
    }

    fn reading_label(&self, s: &u16, branch: u8) -> String {
        self.task.sensors[*s as usize].readings[branch as usize].clone()
    }
}
