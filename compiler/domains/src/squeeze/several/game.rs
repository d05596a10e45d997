//! The several-part model as a game: beliefs are bitsets of (part,
//! minimum) states, actions are the model's squeeze classes, sensings its
//! levels; and `gwn plan` for such a task.

use super::model::{GoalSet, Model};
use super::{check, greedy, SeveralTask};
use crate::squeeze::arcs::{self, TICKS};
use crate::squeeze::REGISTRATION;
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::compile::{self, CompileError, Compiled, Found, Rejected};
use gwn_planner::encode::{regoal_identified, EncodeError, Identities};
use gwn_planner::objective::Objective;
use gwn_planner::search::{Options, SearchError, Stats};

/// The exact search runs to this many nodes before the greedy plan
/// ([`greedy`]) takes over.
pub const EXACT_NODES: usize = 500_000;
use gwn_planner::{Describe, Encode, Expansion, Game};
use gwn_runtime::gripper::config;
use gwn_runtime::table::{encode_threshold, GoalInfo};
use gwn_runtime::{Action, Plan};
use std::f64::consts::PI;
use std::time::Instant;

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
    pub fn new(task: &'t SeveralTask) -> Result<Self, String> {
        Ok(SeveralDomain {
            task,
            model: Model::new(task)?,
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

fn identities(t: &SeveralTask, goals: &[GoalSet]) -> Identities {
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

fn format_error(m: String) -> CompileError {
    CompileError::Encode(EncodeError::Format(m))
}

/// No winning strategy, for `why` (exit 2).
fn refused(t: &SeveralTask, why: String, start: Instant) -> Result<Compiled, CompileError> {
    let d = SeveralDomain::new(t).map_err(format_error)?;
    let found: Found<SeveralDomain<'_>> = Found {
        strategy: None,
        stats: Stats::default(),
        reason: Some(why),
        method: "search",
        proven_shortest: true,
        lower_bound: None,
    };
    compile::finish(
        &d,
        REGISTRATION.kind,
        REGISTRATION.name,
        &t.name,
        1,
        found,
        start,
    )
}

/// `gwn plan` for a several-part task: the search on the model, the goals
/// renumbered in the order the table reaches them, the gripper section,
/// and the table kept only once [`check::verify`] passes it.
pub fn compile(
    t: &SeveralTask,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let start = Instant::now();
    if options.objective != Objective::Worst {
        return Err(format_error(format!(
            "--objective {}: a squeeze task with several parts is planned for the worst case only",
            options.objective
        )));
    }
    if t.kind != super::GoalKind::Orientation {
        if let Some(why) = &t.confusable {
            return refused(t, why.clone(), start);
        }
    }
    let d = SeveralDomain::new(t).map_err(format_error)?;
    if t.kind != super::GoalKind::Orientation {
        if let Some(why) = d.model.inseparable(t) {
            return refused(t, why, start);
        }
    }
    let goals = d.model.goals.len();
    let small = Options {
        max_nodes: options.max_nodes.min(EXACT_NODES),
        ..*options
    };
    let mut c = match crate::task::plan(&REGISTRATION, &d, &t.name, goals, &small, progress) {
        Err(CompileError::Search(SearchError::TooLarge { .. }))
            if options.max_nodes > EXACT_NODES =>
        {
            let (strategy, stats) = greedy::plan(&d).ok_or_else(|| {
                format_error(format!(
                    "the exact search passed {EXACT_NODES} nodes and the greedy plan got stuck (a set of states no move shrinks)"
                ))
            })?;
            let found = Found {
                strategy: Some(strategy),
                stats,
                reason: None,
                method: "greedy",
                proven_shortest: false,
                lower_bound: None,
            };
            compile::finish(
                &d,
                REGISTRATION.kind,
                REGISTRATION.name,
                &t.name,
                goals,
                found,
                start,
            )?
        }
        c => c?,
    };
    c.summary.parts = t.part_names();
    c.summary.notes.push(format!(
        "{} parts, {} (part, stable orientation) states, {} classes of squeeze angle; goal kind {}",
        t.shapes.len(),
        d.model.states.len(),
        d.model.actions.len(),
        t.kind.name()
    ));
    if let Some(table) = c.table.take() {
        let held = gripper_section(t, &d.model.goals, &table)?;
        c.replace_table(held)?;
        let plan = Plan::parse(c.table.as_deref().unwrap_or_default())
            .map_err(|e| format_error(format!("the table does not load: {e}")))?;
        let problems = check::verify(t, &plan).0.problems;
        if problems.is_empty() {
            c.summary.checked = true;
        } else {
            c.summary.rejected.push(Rejected {
                method: c.summary.method,
                problems,
            });
        }
    }
    Ok(c)
}

/// `table` with the gripper section: the encoder's calibration, the
/// wrist's range, and each goal's grasp (0 for an identification goal,
/// whose orientation is not known).
fn gripper_section(
    t: &SeveralTask,
    goals: &[GoalSet],
    table: &[u8],
) -> Result<Vec<u8>, CompileError> {
    let plan =
        Plan::parse(table).map_err(|e| format_error(format!("the table does not load: {e}")))?;
    let grasps: Vec<f32> = goals
        .iter()
        .map(|g| (g.grasp as f32).min(std::f32::consts::PI.next_down()))
        .collect();
    let angles: Vec<f64> = (0..plan.action_count())
        .filter_map(|i| match plan.action(i) {
            Some(Action::Squeeze { angle }) => Some(f64::from(angle).to_degrees()),
            _ => None,
        })
        .collect();
    let lo = angles.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let wrist = if angles.is_empty() {
        (0.0, 0.0)
    } else {
        (lo, hi)
    };
    let counts = t
        .sensor
        .as_ref()
        .map_or(crate::squeeze::DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm);
    let mut rig = vec![0u8; config::HEAD_BYTES + 4 * grasps.len()];
    config::write(
        counts as f32,
        (wrist.0 as f32, wrist.1 as f32),
        &grasps,
        &mut rig,
    )
    .ok_or_else(|| {
        format_error(format!(
            "{} grasps do not fit the gripper section",
            grasps.len()
        ))
    })?;
    let ids = identities(t, goals);
    Ok(regoal_identified(
        table,
        |_, g| g,
        grasps.len(),
        &rig,
        Some(&ids),
    )?)
}
