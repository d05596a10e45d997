//! The one trait through which the CLI's commands reach a task of any
//! domain. Each domain implements it for its task type (in its folder's
//! `mod.rs`) and registers its parser once in [`crate::registry`].

use crate::graph::Graph;
use crate::render::Labels;
use crate::report::{Reach, Settings, SimReport, Validation, Verdict, CONFUSING_KINDS};
use crate::simulate::{Nature, SimError, World};
use crate::source::{Source, TaskError};
use gwn_planner::compile::{self, CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_planner::Domain;
use gwn_runtime::{DomainKind, Plan};
use std::path::{Path, PathBuf};

/// One domain as [`crate::registry::DOMAINS`] lists it: the name task files
/// give it, its table kind, and its task-file parser.
pub struct Registration {
    pub name: &'static str,
    pub kind: DomainKind,
    pub parse: fn(&Source) -> Result<Box<dyn Task>, TaskError>,
}

/// Why `gwn plot` wrote no pictures.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("the {0} domain has no pictures")]
    NoPictures(&'static str),
    /// The domain's own refusal, saying what draws its tasks instead.
    #[error("{0}")]
    Refused(&'static str),
    /// A picture could not be written; the message names the file.
    #[error("{0}")]
    Write(String),
}

/// Why `gwn validate --physics` ran nothing.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error("the {0} domain has no physics validation")]
    NoPhysics(&'static str),
    /// The domain's own refusal, saying which domains have one.
    #[error("{0}")]
    Refused(&'static str),
}

pub trait Task: std::fmt::Debug {
    /// The task's `name`.
    fn name(&self) -> &str;

    /// The domain's entry in [`crate::registry::DOMAINS`].
    fn registration(&self) -> &'static Registration;

    /// The domain, as task files name it.
    fn domain(&self) -> &'static str {
        self.registration().name
    }

    /// `gwn plan`: the optimal strategy as a table; `progress` is called now
    /// and then during the search.
    fn compile(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError>;

    /// `gwn verify`: an independent check of `plan` against the task, and
    /// what can be present at each of its nodes.
    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach);

    /// Nature for up to `trials` runs of `plan`, as the task's model
    /// allows: what `gwn simulate` runs the executor against, and what
    /// `gwn emulate` answers a firmware's requests from.
    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError>;

    /// `gwn simulate`: up to `trials` runs of the runtime's executor
    /// against the task's [`World`].
    fn simulate(
        &self,
        plan: &Plan<'_>,
        nature: &Nature,
        trials: usize,
        seed: u64,
    ) -> Result<SimReport, SimError> {
        let mut world = self.world(plan, nature, trials, seed)?;
        crate::simulate::simulate(&mut *world, plan, nature, trials)
    }

    /// Names for a plan's records and nodes, for `gwn explain` and `gwn dot`.
    fn labels(&self, plan: &Plan<'_>) -> Labels {
        Labels::of_plan(plan).with_reach(self.verify(plan).1)
    }

    /// The whole task graph with the plan in it, for `gwn dot`, where the
    /// domain can draw one.
    fn task_graph(&self, _plan: &Plan<'_>) -> Option<Graph> {
        None
    }

    /// `gwn plot`: writes the domain's pictures into `dir`.
    fn plot(&self, _dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
        Err(PlotError::NoPictures(self.domain()))
    }

    /// `gwn validate --physics`: the model against the physics engine; also
    /// names what a case is ("squeezes", "tilts").
    fn validate(
        &self,
        _settings: &Settings,
        _progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        Err(ValidateError::NoPhysics(self.domain()))
    }

    /// `gwn info`: the bits each sensor and action gives at the initial
    /// belief and after each first action, where the domain has
    /// probabilities.
    fn info(&self) -> Option<gwn_planner::info::Info> {
        None
    }

    /// `gwn explain --info`: each node's probability of being reached,
    /// the entropy of the state there and the bits its move gains, from
    /// the table and the task's probabilities, where the domain has them.
    fn node_info(&self, _plan: &Plan<'_>) -> Option<Vec<crate::explicit::figures::NodeInfo>> {
        None
    }

    /// For commands that need one domain's task (`gwn batch`: a tray).
    fn as_any(&self) -> &dyn std::any::Any;
}

/// Plans `domain` and encodes the strategy: what every domain's
/// [`Task::compile`] does once it has built its game. `goals` is the number
/// of goal sets.
pub fn plan<D: Domain>(
    reg: &Registration,
    domain: &D,
    name: &str,
    goals: usize,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    ordered(compile::run(
        domain, reg.kind, reg.name, name, goals, options, progress,
    )?)
}

/// As [`plan`], for a domain with probabilities: any objective, and the
/// plan's figures.
pub fn plan_chance<D: Domain + gwn_planner::Chance>(
    reg: &Registration,
    domain: &D,
    name: &str,
    goals: usize,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    ordered(compile::run_chance(
        domain, reg.kind, reg.name, name, goals, options, progress,
    )?)
}

/// The confusing-node counts in the order reports give them.
fn ordered(mut c: Compiled) -> Result<Compiled, CompileError> {
    c.summary.stats.confusing = c.summary.stats.confusing.in_order(&CONFUSING_KINDS);
    Ok(c)
}
