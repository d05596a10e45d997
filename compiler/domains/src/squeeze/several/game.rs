//! The several-part model as a game: beliefs are bitsets of (part,
//! minimum) states, actions are the model's squeeze classes, sensings its
//! levels.

use super::model::{GoalSet, Model};
use super::SeveralTask;
use crate::squeeze::arcs::{self, TICKS};
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::encode::Identities;
use gwn_planner::{Describe, Encode, Expansion, Game};
use gwn_runtime::table::{encode_threshold, GoalInfo};
use gwn_runtime::Action;
use std::f64::consts::PI;

/// A node: the states the part may be in, once squeezed.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Belief {
    pub set: Wide,
    /// False only at the root, before the first squeeze.
    pub squeezed: bool,
}

/// The first squeeze (at the world's angle 0), or a model action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Move {
    First,
    Squeeze(u16),
}

pub struct SeveralDomain<'t> {
    pub task: &'t SeveralTask,
    pub model: Model,
}

impl<'t> SeveralDomain<'t> {
    pub fn new(task: &'t SeveralTask, sensing: bool) -> Result<Self, String> {
        Ok(SeveralDomain {
            task,
            model: Model::with_sensing(task, sensing)?,
        })
    }

    fn n(&self) -> usize {
        self.model.states.len()
    }

    fn all(&self) -> Wide {
        Wide::from_members(self.n(), 0..self.n())
    }

    /// The jaw angle of `m` relative to the last squeeze (ticks of π).
    fn beta(&self, m: &Move) -> u32 {
        match m {
            Move::First => 0,
            Move::Squeeze(a) => self.model.actions[usize::from(*a)].0,
        }
    }

    fn state_name(&self, x: usize) -> String {
        let (p, k) = self.model.states[x];
        format!(
            "{}@{:.2}°",
            self.task.shapes[p].name,
            self.model.parts[p].grasp(k).to_degrees()
        )
    }
}

impl Game for SeveralDomain<'_> {
    type Belief = Belief;
    type Action = Move;
    type Sensor = u8;

    fn initial(&self) -> Belief {
        Belief {
            set: self.all(),
            squeezed: false,
        }
    }

    fn goal(&self, b: &Belief) -> Option<usize> {
        if !b.squeezed {
            return None;
        }
        self.model.goals.iter().position(|g| {
            let mut inside = true;
            b.set.for_each(|x| inside &= g.states.contains(&x));
            inside
        })
    }

    fn is_subset(&self, a: &Belief, b: &Belief) -> bool {
        a.squeezed == b.squeezed && a.set.is_subset(&b.set)
    }

    fn expand(&self, b: &Belief, out: &mut Expansion<Self>) {
        let n = self.n();
        if !b.squeezed {
            out.push_action(
                Move::First,
                Belief {
                    set: self.all(),
                    squeezed: true,
                },
            );
            return;
        }
        for (a, (_, effect)) in self.model.actions.iter().enumerate() {
            let mut r = Wide::empty(n);
            b.set.for_each(|x| {
                for y in &effect[x] {
                    r.insert(*y);
                }
            });
            out.push_action(
                Move::Squeeze(a as u16),
                Belief {
                    set: r,
                    squeezed: true,
                },
            );
        }
        for (l, level) in self.model.levels.iter().enumerate() {
            let branches = (0..level.bins).filter_map(|bin| {
                let mut r = Wide::empty(n);
                b.set.for_each(|x| {
                    let (lo, hi) = level.readings[x];
                    if lo <= bin && bin <= hi {
                        r.insert(x);
                    }
                });
                (!r.is_empty()).then_some((
                    bin,
                    Belief {
                        set: r,
                        squeezed: true,
                    },
                ))
            });
            out.push_sensing(l as u8, branches);
        }
    }

    fn sensor_rank(&self, s: &u8) -> u32 {
        u32::from(self.model.levels[usize::from(*s)].bins)
    }
}

impl Encode for SeveralDomain<'_> {
    /// The jaws' last angle in the world (ticks of π).
    type Frame = u32;

    fn frame_after(&self, frame: &u32, a: &Move) -> u32 {
        match a {
            Move::First => 0,
            Move::Squeeze(_) => arcs::add(*frame, self.beta(a)),
        }
    }

    fn action_record(&self, a: &Move, frame: &u32) -> Action {
        let t = match a {
            Move::First => 0,
            Move::Squeeze(_) => arcs::add(*frame, self.beta(a)),
        };
        let angle = (f64::from(t) / f64::from(TICKS) * PI) as f32;
        Action::Squeeze {
            angle: angle.min(std::f32::consts::PI.next_down()),
        }
    }

    fn sensor_record(&self, s: &u8, data: &mut Vec<u8>) -> gwn_runtime::Sensor {
        let level = &self.model.levels[usize::from(*s)];
        let first = (data.len() / gwn_runtime::table::THRESHOLD_BYTES) as u16;
        for (e, c) in level.edges.iter().zip(&level.counts) {
            data.extend(encode_threshold(*c, *e as f32));
        }
        gwn_runtime::Sensor::Separation {
            bins: level.bins,
            first,
        }
    }

    fn release(&self) -> Option<Action> {
        self.task.release.then_some(Action::Open)
    }

    /// The parts' names, and per goal the part it names (none for an
    /// orientation goal that parts share).
    fn identities(&self) -> Option<Identities> {
        Some(identities(self.task, &self.model.goals))
    }
}

/// The parts' names, and per goal the part it names.
pub fn identities(t: &SeveralTask, goals: &[GoalSet]) -> Identities {
    Identities {
        parts: t.part_names(),
        goals: goals
            .iter()
            .map(|g| GoalInfo {
                part: g.part.map(|p| p as u8),
                calibration: None,
            })
            .collect(),
    }
}

impl Describe for SeveralDomain<'_> {
    fn describe(&self, b: &Belief) -> String {
        if !b.squeezed {
            return "{any part, any orientation}".into();
        }
        format!("{{{}}}", self.member_names(b).join(", "))
    }

    fn member_names(&self, b: &Belief) -> Vec<String> {
        b.set
            .members()
            .into_iter()
            .map(|x| self.state_name(x))
            .collect()
    }

    fn action_label(&self, a: &Move) -> String {
        match a {
            Move::First => "SQUEEZE 0.00°".into(),
            Move::Squeeze(_) => format!(
                "SQUEEZE +{:.2}°",
                (f64::from(self.beta(a)) / f64::from(TICKS) * 180.0)
            ),
        }
    }

    fn sensor_label(&self, s: &u8) -> String {
        format!("SEPARATION/{}", self.model.levels[usize::from(*s)].bins)
    }

    fn reading_label(&self, s: &u8, branch: u8) -> String {
        let e = &self.model.levels[usize::from(*s)].edges;
        let b = usize::from(branch);
        match (b.checked_sub(1).and_then(|i| e.get(i)), e.get(b)) {
            (None, Some(hi)) => format!("<{hi:.2}mm"),
            (Some(lo), None) => format!(">={lo:.2}mm"),
            (Some(lo), Some(hi)) => format!("{lo:.2}-{hi:.2}mm"),
            (None, None) => "any".into(),
        }
    }
}
