//! The finite domain's game: beliefs are bitsets of type `B` over the
//! task's states.

use super::FiniteTask;
use gwn_planner::belief::StateSet;
use gwn_planner::{Chance, Describe, Encode, Expansion, Game, SubsetPruning, Weighted};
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
    /// Per state, the fewest actions to a goal state when every outcome
    /// goes the robot's way (`u32::MAX`: none): no plan's run from that
    /// state takes fewer steps.
    optimistic: Vec<u32>,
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
            optimistic: optimistic(task),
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

impl<B: StateSet> Chance for FiniteDomain<'_, B> {
    fn prior(&self) -> Weighted<B> {
        let odds = &self.task.odds;
        let n = self.task.initial.len();
        Weighted {
            support: self.initial.clone(),
            weights: (0..n).map(|k| odds.prior(k, n)).collect(),
        }
    }

    fn act(&self, w: &Weighted<B>, a: &u16) -> Weighted<B> {
        let a = usize::from(*a);
        let action = &self.task.actions[a];
        let mut mass: Vec<(usize, f64)> = Vec::new();
        let mut k = 0;
        w.support.for_each(|x| {
            let wx = w.weights[k];
            k += 1;
            let outcomes = &action.effect[x];
            for (j, y) in outcomes.iter().enumerate() {
                mass.push((*y, wx * self.task.odds.outcome(a, x, j, outcomes.len())));
            }
        });
        weighted(self.n, mass)
    }

    fn sense(&self, w: &Weighted<B>, s: &u16, out: &mut Vec<(u8, Weighted<B>)>) {
        let s = usize::from(*s);
        let sensor = &self.task.sensors[s];
        for d in 0..sensor.readings.len() {
            let mut mass = Vec::new();
            let mut k = 0;
            w.support.for_each(|x| {
                let wx = w.weights[k];
                k += 1;
                let readings = &sensor.consistent[x];
                if let Some(j) = readings.iter().position(|r| *r == d) {
                    mass.push((x, wx * self.task.odds.reading(s, x, j, readings.len())));
                }
            });
            if !mass.is_empty() {
                out.push((d as u8, weighted(self.n, mass)));
            }
        }
    }

    fn goal_mass(&self, w: &Weighted<B>, g: usize) -> f64 {
        let goal = &self.goals[g];
        let mut k = 0;
        let mut m = 0.0;
        w.support.for_each(|x| {
            if goal.contains(x) {
                m += w.weights[k];
            }
            k += 1;
        });
        m
    }

    fn goal_count(&self) -> usize {
        self.goals.len()
    }

    fn defaults(&self) -> Vec<String> {
        self.task.odds.defaults.clone()
    }

    /// Each state's optimistic distance to a goal state, weighted: a run
    /// ends only once its true state is in the goal it claims.
    fn steps_lower_bound(&self, w: &Weighted<B>) -> f64 {
        let m = w.mass();
        if m <= 0.0 {
            return 0.0;
        }
        let mut k = 0;
        let mut sum = 0.0;
        w.support.for_each(|x| {
            let d = self.optimistic[x];
            if d != u32::MAX {
                sum += w.weights[k] * f64::from(d);
            }
            k += 1;
        });
        sum / m
    }
}

/// Per state, the fewest actions to a state of some goal set with every
/// outcome chosen for the robot (Bellman-Ford on the effect lists).
fn optimistic(task: &FiniteTask) -> Vec<u32> {
    let n = task.states.len();
    let mut d = vec![u32::MAX; n];
    for g in &task.goals {
        for x in g {
            d[*x] = 0;
        }
    }
    loop {
        let mut changed = false;
        for a in &task.actions {
            for x in 0..n {
                let best = a.effect[x].iter().map(|y| d[*y]).min().unwrap_or(u32::MAX);
                if best != u32::MAX && best + 1 < d[x] {
                    d[x] = best + 1;
                    changed = true;
                }
            }
        }
        if !changed {
            return d;
        }
    }
}

/// The weighted belief of `(state, mass)` pairs, masses of a state added.
fn weighted<B: StateSet>(n: usize, mut mass: Vec<(usize, f64)>) -> Weighted<B> {
    mass.sort_by_key(|(x, _)| *x);
    let mut support = B::empty(n);
    let mut weights: Vec<f64> = Vec::with_capacity(mass.len());
    let mut last = None;
    for (x, m) in mass {
        if last == Some(x) {
            if let Some(w) = weights.last_mut() {
                *w += m;
            }
        } else {
            support.insert(x);
            weights.push(m);
            last = Some(x);
        }
    }
    Weighted { support, weights }
}
