//! The squeeze-grasping domain (the paper's section 5): a sequence of
//! squeezes by a parallel-jaw gripper, with the finger separation read after
//! a squeeze where it helps, orients a polygon and leaves it grasped.
//!
//! A node is a set of orientations (a union of arcs, [`arcs`]) and, when the
//! task has a sensor, the jaws' angle in the same frame, since a reading
//! depends on it. Nodes are hashed up to rotation: the world frame is free,
//! so a squeeze's result is turned to a canonical position and the turn is
//! kept in the action; the table encoder follows the frames to write
//! absolute gripper angles. Without friction the canonical position is the
//! jaws' frame: every result is then a set of the squeeze function's minima,
//! so equal results meet in one frame and are squeezed on bitsets
//! ([`points`]).
//!
//! # Actions
//! A squeeze at jaw angle `α` maps each orientation through the squeeze
//! function ([`mechanics`]). Its outcome changes only where an end of one of
//! the node's arcs meets a boundary of the squeeze function shifted by `α`,
//! so those critical angles cut the circle of `α` into finitely many
//! classes. Without friction, every action in a class gives the same set up
//! to rotation (an equivalence class): we take the class's midpoint, the
//! action farthest from the discontinuities at its ends. With friction the
//! cocked parts of a result grow or shrink with `α` inside a class; the
//! extremes are approached at the class's ends, which are discontinuities and
//! must be avoided, so we evaluate each class at its midpoint and at
//! [`END_MARGIN`] inside each end (a documented sampling of ordered or
//! unordered continua, section 6). The planner then keeps only results that
//! are minimal under ⊆ up to rotation (jaw-aligned when sensing). Without
//! friction or sensing, actions are monotone in the node, so the planner
//! may also drop a result that contains a node already reached
//! ([`gwn_planner::SubsetPruning`]).
//!
//! # Sensing
//! After a squeeze the separation is read, true width ± tolerance, plus the
//! encoder's rounding of half a count each way. With `bins = m` the width
//! range is cut into `m` equal bins; nature picks a bin, and the result is
//! every orientation whose width lies in that bin widened by the tolerance.
//! With `resolution = "variable"` the planner may also read 2, 4, … bins
//! (the first bits of the reading) and, among equally short plans, uses the
//! coarsest reading that wins.

pub mod arcs;
pub mod bits;
pub mod check;
pub mod cocked;
pub mod diameter;
pub mod domain;
pub mod fields;
pub mod grasps;
pub mod gripper;
pub mod interval;
pub mod mechanics;
pub mod methods;
pub mod odds;
pub mod plot;
pub mod points;
pub mod prior;
pub mod sensing;
pub mod sensorless;
pub mod settle;
pub mod several;
pub mod sim;
mod task;
pub mod validate;

pub use domain::{Belief, Level, Squeeze, SqueezeDomain, COCKED_GRID, END_MARGIN, FRICTION_BEAM};
pub use task::{parse, parse_any};

use crate::part::Part;
use crate::report::{Reach, Settings, Validation, Verdict};
use crate::simulate::{Nature, SimError, World};
use crate::task::{PlotError, Registration, ValidateError};
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::{DomainKind, Plan};

/// A validated squeeze task.
#[derive(Clone, Debug)]
pub struct SqueezeTask {
    pub name: String,
    pub part: Part,
    pub friction: f64,
    pub sensor: Option<SensorSpec>,
    /// Period of the orientation circle (radians).
    pub period: f64,
    /// The prior over the part's orientation (`[part] prior`, uniform
    /// when not given).
    pub prior: prior::Prior,
    /// End the plan by opening the jaws (`[goal] release = true`): the
    /// part is left oriented where it lies instead of grasped.
    pub release: bool,
    /// Shallow walls and the wrist's error (`[gripper]`, [`mechanics::Contact`]).
    pub contact: mechanics::Contact,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SensorSpec {
    pub tolerance_mm: f64,
    /// The finest number of bins.
    pub bins: u8,
    pub variable: bool,
    pub counts_per_mm: f64,
}

/// With sensing, the exact search runs to this many nodes before the
/// bounded construction ([`sensing`]) takes over.
pub const EXACT_NODES: usize = 2_000;

/// Encoder counts per millimetre when the task does not say.
pub const DEFAULT_COUNTS_PER_MM: f64 = 1000.0;

pub const REGISTRATION: Registration = Registration {
    name: "squeeze",
    kind: DomainKind::Squeeze,
    parse: parse_any,
};

impl crate::task::Task for SqueezeTask {
    fn name(&self) -> &str {
        &self.name
    }

    fn registration(&self) -> &'static Registration {
        &REGISTRATION
    }

    fn compile(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError> {
        methods::compile(self, options, progress)
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        check::verify(self, plan)
    }

    fn info(&self) -> Option<gwn_planner::info::Info> {
        bits::info(self)
    }

    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        Ok(Box::new(sim::SqueezeWorld::new(
            self, plan, nature, trials, seed,
        )?))
    }

    fn plot(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
        plot::write_all(self, dir).map_err(PlotError::Write)
    }

    fn validate(
        &self,
        settings: &Settings,
        progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        Ok((
            validate::validate_squeeze(self, settings, progress),
            "squeezes",
        ))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
