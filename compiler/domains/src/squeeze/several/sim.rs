//! Nature for several-part squeeze plans: the true part is drawn first
//! (uniformly at random; in turn for `adversarial`; each part's every run
//! in turn for `every`), then that part runs in the single-part world
//! ([`crate::squeeze::sim`]). A run is right when the goal it ends at
//! names the true part and, for the kinds that orient, when the part lies
//! as that goal says.

use super::SeveralTask;
use crate::simulate::{Nature, SimError, Truth, World};
use crate::squeeze::sim::SqueezeWorld;
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, Node, Outcome, Plan, Sensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub struct SeveralWorld<'a> {
    task: &'a SeveralTask,
    plan: &'a Plan<'a>,
    nature: &'a Nature,
    worlds: Vec<SqueezeWorld<'a>>,
    rng: ChaCha8Rng,
    runs: usize,
    /// The true part of the current run.
    part: usize,
}

impl<'a> SeveralWorld<'a> {
    pub fn new(
        task: &'a SeveralTask,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        trials: usize,
        seed: u64,
    ) -> Result<SeveralWorld<'a>, SimError> {
        let per = trials.div_ceil(task.singles.len().max(1));
        let worlds = task
            .singles
            .iter()
            .enumerate()
            .map(|(p, t)| SqueezeWorld::new(t, plan, nature, per, seed.wrapping_add(p as u64 + 1)))
            .collect::<Result<_, _>>()?;
        Ok(SeveralWorld {
            task,
            plan,
            nature,
            worlds,
            rng: ChaCha8Rng::seed_from_u64(seed),
            runs: 0,
            part: 0,
        })
    }

    /// The true part of the current run (an index of the table's parts).
    pub fn part(&self) -> usize {
        self.part
    }
}

impl World for SeveralWorld<'_> {
    fn begin(&mut self) -> Result<Option<String>, SimError> {
        let n = self.worlds.len();
        let k = self.runs;
        self.runs += 1;
        let began = match self.nature {
            Nature::Every => loop {
                if let Some(b) = self.worlds[self.part].begin()? {
                    break Some(b);
                }
                if self.part + 1 == n {
                    break None;
                }
                self.part += 1;
            },
            Nature::Adversarial => {
                self.part = k % n;
                self.worlds[self.part].begin()?
            }
            _ => {
                self.part = self.rng.random_range(0..n);
                self.worlds[self.part].begin()?
            }
        };
        Ok(began.map(|b| format!("part \"{}\" {b}", self.task.shapes[self.part].name)))
    }

    fn act(&mut self, node: u16, action: Action) -> Result<(), SimError> {
        self.worlds[self.part].act(node, action)
    }

    fn sense(&mut self, node: u16, sensor: Sensor) -> Result<Reading, SimError> {
        self.worlds[self.part].sense(node, sensor)
    }

    fn judge(&self, node: u16, outcome: &Outcome) -> Option<String> {
        let name = &self.task.shapes[self.part].name;
        let goal = match self.plan.node(node) {
            Some(Node::Done { goal }) => goal,
            _ => return Some(format!("part \"{name}\" ended at node {node}, not a goal")),
        };
        let Some(info) = self.plan.goal_info(goal) else {
            return Some(format!(
                "part \"{name}\" ended at goal {goal}, which names no part"
            ));
        };
        match info.part.map(|q| self.plan.part_name(q)) {
            Some(Some(n)) if n == name => {}
            None if self.task.kind.oriented() => {}
            None => {
                return Some(format!(
                    "part \"{name}\" ended at goal {goal}, which names no part"
                ))
            }
            Some(n) => {
                return Some(format!(
                    "part \"{name}\" ended at goal {goal}, which says part \"{}\"",
                    n.unwrap_or("?")
                ))
            }
        }
        if self.task.kind.oriented() {
            return self.worlds[self.part]
                .judge(node, outcome)
                .map(|why| format!("part \"{name}\" {why}"));
        }
        None
    }

    fn truth(&self) -> Truth {
        Truth {
            part: Some(self.task.shapes[self.part].identity as u8),
            calibration: None,
        }
    }

    fn safe(&mut self) {
        self.worlds[self.part].safe();
    }

    fn exhausted(&self) -> bool {
        matches!(self.nature, Nature::Every)
            && self.part + 1 == self.worlds.len()
            && self.worlds[self.part].exhausted()
    }
}
