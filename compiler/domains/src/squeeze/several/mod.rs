//! Squeeze tasks with several parts (issue 21): which of some known parts
//! is in the jaws, and how it lies, from squeezes and finger-separation
//! readings (Rao & Goldberg, "Shape from diameter", IJRR 1994).
//!
//! Frictionless only. The state is (part, orientation); after the first
//! squeeze it is (part, minimum of that part's squeeze function) in the
//! jaws' frame, a finite set ([`model`]). The planner is the AND/OR search
//! on bitsets of those states ([`game`]); the table holds absolute squeeze
//! angles, followed through the jaws' frames, and its goals name the part
//! they hold. `verify` follows every part through the table with the
//! single-part point check ([`crate::squeeze::check`]), independent of the
//! model ([`check`]); `simulate` draws the true part ([`sim`]).

pub mod check;
pub mod game;
pub mod greedy;
pub mod model;
pub mod plan;
pub mod sim;
pub mod validate;

use super::{SensorSpec, SqueezeTask};
use crate::part::Part;
use crate::report::{Reach, Settings, Validation, Verdict};
use crate::simulate::{Nature, SimError, World};
use crate::task::{PlotError, Registration, ValidateError};
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::Plan;

/// What a several-part task's goals ask for (`[goal] kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalKind {
    /// `"identify"`: which part, whatever its orientation.
    Identify,
    /// `"orientation"`: how the part is held, whichever part it is.
    Orientation,
    /// `"identify+orientation"` (the default): both.
    IdentifyOrientation,
}

impl GoalKind {
    pub fn name(self) -> &'static str {
        match self {
            GoalKind::Identify => "identify",
            GoalKind::Orientation => "orientation",
            GoalKind::IdentifyOrientation => "identify+orientation",
        }
    }

    pub fn parse(s: &str) -> Option<GoalKind> {
        [
            GoalKind::Identify,
            GoalKind::Orientation,
            GoalKind::IdentifyOrientation,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }

    /// Whether a goal must know the orientation.
    pub fn oriented(self) -> bool {
        self != GoalKind::Identify
    }
}

/// One outline the planner plans with: a part's drawing, or one of its
/// tolerance variants ([`crate::part::Catalog::tolerance_sample`]).
#[derive(Clone, Debug)]
pub struct Shape {
    /// The part's (identity's) name: variants share their part's.
    pub name: String,
    /// The part's index in the table's part list.
    pub identity: usize,
    pub part: Part,
    /// Period of its orientation circle (radians).
    pub period: f64,
}

/// A validated squeeze task with several parts.
#[derive(Clone, Debug)]
pub struct SeveralTask {
    pub name: String,
    pub shapes: Vec<Shape>,
    pub sensor: Option<SensorSpec>,
    pub kind: GoalKind,
    pub release: bool,
    /// Why the parts cannot be told apart, where two are congruent.
    pub confusable: Option<String>,
    /// Each shape as a single-part task (for the point check and the
    /// simulator).
    pub singles: Vec<SqueezeTask>,
    /// The parts' names, as the table lists them.
    pub identities: Vec<String>,
    /// Outlines within a part's tolerance never planned with, which
    /// `verify` also follows: (part, outline as a single-part task).
    pub held_out: Vec<(usize, SqueezeTask)>,
}

impl SeveralTask {
    pub fn new(
        name: String,
        shapes: Vec<Shape>,
        sensor: Option<SensorSpec>,
        kind: GoalKind,
        release: bool,
        confusable: Option<String>,
    ) -> SeveralTask {
        let singles = shapes.iter().map(|s| single(s, &sensor, release)).collect();
        let mut identities: Vec<String> = Vec::new();
        for s in &shapes {
            if identities.len() <= s.identity {
                identities.resize(s.identity + 1, String::new());
            }
            identities[s.identity].clone_from(&s.name);
        }
        SeveralTask {
            name,
            identities,
            held_out: Vec::new(),
            shapes,
            sensor,
            kind,
            release,
            confusable,
            singles,
        }
    }

    /// The parts' names, as the table lists them.
    pub fn part_names(&self) -> Vec<String> {
        self.identities.clone()
    }

    /// With outlines held out for `verify` (shapes of their parts).
    pub fn with_held_out(mut self, held: Vec<Shape>) -> SeveralTask {
        self.held_out = held
            .iter()
            .map(|s| (s.identity, single(s, &self.sensor, self.release)))
            .collect();
        self
    }
}

/// A shape as a single-part task.
fn single(s: &Shape, sensor: &Option<SensorSpec>, release: bool) -> SqueezeTask {
    SqueezeTask {
        name: s.name.clone(),
        part: s.part.clone(),
        friction: 0.0,
        sensor: sensor.clone(),
        period: s.period,
        prior: Default::default(),
        release,
        contact: super::mechanics::Contact::EXACT_WRIST,
    }
}

impl crate::task::Task for SeveralTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn registration(&self) -> &'static Registration {
        &super::REGISTRATION
    }

    fn compile(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError> {
        plan::compile(self, options, progress)
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        check::verify(self, plan)
    }

    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        Ok(Box::new(sim::SeveralWorld::new(
            self, plan, nature, trials, seed,
        )?))
    }

    /// Each part's outline, diameter and squeeze function, in a folder
    /// per part (`1-triangle/`, ...).
    fn plot(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
        let mut out = Vec::new();
        let drawings = self
            .shapes
            .iter()
            .zip(&self.singles)
            .enumerate()
            .filter(|(k, (s, _))| !self.shapes[..*k].iter().any(|e| e.identity == s.identity));
        for (_, (s, single)) in drawings {
            let k = s.identity;
            let safe: String = s
                .name
                .chars()
                .map(|c| {
                    if c.is_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let sub = dir.join(format!("{}-{safe}", k + 1));
            std::fs::create_dir_all(&sub)
                .map_err(|e| PlotError::Write(format!("{}: {e}", sub.display())))?;
            out.extend(super::plot::write_part(single, &sub).map_err(PlotError::Write)?);
        }
        Ok(out)
    }

    fn validate(
        &self,
        settings: &Settings,
        progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        if settings.random_parts {
            return Err(ValidateError::Refused(
                "--random-parts draws one random part; a squeeze task with several parts is validated on its own parts",
            ));
        }
        Ok((validate::validate(self, settings, progress), "squeezes"))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
