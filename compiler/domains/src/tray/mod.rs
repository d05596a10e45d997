//! The tray-tilting domain (the paper's section 4): tilts of a rectangular
//! tray, read by optical-interrupt beams where that helps, bring a polygon
//! to one known configuration.
//!
//! The continuum of tilt azimuths falls into finitely many classes whose
//! boundaries [`mechanics::Tray::critical`] finds exactly; within a class
//! every state has the same outcome, so each class is one action; its
//! outcome is widened to those of every class within [`TILT_SLACK`] of its
//! midpoint, since no tilt is executed exactly. The
//! states are the resting poses reachable from the start under those
//! classes, found by closure. That makes the task finite: [`TrayModel`]
//! holds it as a [`crate::explicit::FiniteTask`], and [`TrayDomain`] plans it with the
//! explicit-state engine's bitsets, pruning confusing nodes (section 6) and writing `Tilt`
//! and `Beam` records.
//!
//! # Beams
//! A beam runs parallel to a wall at a distance somewhere in
//! `[d_min, d_max]`. It reads 1 (unbroken) where the part's extent from that
//! wall is definitely below `d_min` or its near side definitely beyond
//! `d_max`, 0 (broken) where the part surely spans the beam, and either in
//! between. A part in the middle of a perpendicular wall may be anywhere
//! along it, so there a beam may read either.

pub mod batch;
pub mod check;
pub mod domain;
mod goals;
pub mod mechanics;
pub mod model;
mod odds;
pub mod placement;
pub mod plot;
pub mod servos;
pub mod several;
mod task;
pub mod tilt;
pub mod validate;

pub use domain::TrayDomain;
pub use model::{beam_readings, TrayModel, MIN_CLASS, READINGS, TILT_SLACK};
pub use several::TraySet;
pub use task::{parse, parse_any};

use crate::explicit::check::{name_records, Resolution};
use crate::explicit::{self, FiniteTask};
use crate::part::Part;
use crate::render::Labels;
use crate::report::{Reach, Settings, Validation, Verdict};
use crate::simulate::{Nature, SimError, World};
use crate::task::{PlotError, Registration, ValidateError};
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::tray::TrayConfig;
use gwn_runtime::{DomainKind, Plan};
use mechanics::{Tray, Wall};
use std::borrow::Cow;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalKind {
    /// One corner pose: orientation and position known.
    Pose,
    /// One orientation against one known wall.
    Orientation,
}

/// The goal of a task with several parts (or a part and its mirror).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetGoal {
    /// Which part it is, in whatever pose.
    Identify,
    /// Oriented against a known wall (a pose per part), whichever part.
    Orientation,
    /// In a known corner pose (one per part), whichever part.
    Pose,
    /// Which part, and oriented against a known wall.
    IdentifyOrientation,
    /// Which part, and in which corner pose.
    IdentifyPose,
}

/// One part the tray may hold: its mechanics, the identity it is of, and
/// the prefix its states are named with (none for a single part).
#[derive(Clone, Debug)]
pub struct Member {
    pub label: Option<String>,
    pub identity: usize,
    pub tray: Tray,
}

/// What a model's goal sets are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goals {
    /// One part: its corner poses or orientations.
    One(GoalKind),
    /// Several parts.
    Set(SetGoal),
}

#[derive(Clone, Debug)]
pub struct Beam {
    pub wall: Wall,
    pub near: f64,
    pub far: f64,
}

/// A validated tray task.
#[derive(Clone, Debug)]
pub struct TrayTask {
    pub name: String,
    pub part: Part,
    pub width: f64,
    pub height: f64,
    pub wall_friction: f64,
    /// The size of every tilt (degrees); with a bottom of friction and no
    /// `tilt_deg` in the file, the planner chooses it ([`tilt`]).
    pub tilt_deg: f64,
    /// Coulomb friction against the tray's bottom, `μb`.
    pub bottom_friction: f64,
    /// Whether the file gives `tilt_deg`.
    pub tilt_given: bool,
    pub beams: Vec<Beam>,
    /// Walls the part may start against (mid-wall, any stable orientation).
    pub start: Vec<Wall>,
    pub goal: GoalKind,
    /// Servo calibration and settle time, written to the table.
    pub rig: TrayConfig,
}

impl TrayTask {
    pub fn mechanics(&self) -> Tray {
        let hull = self
            .part
            .hull
            .iter()
            .map(|p| p - self.part.center_of_mass)
            .collect();
        Tray::new(
            hull,
            self.width,
            self.height,
            self.wall_friction,
            self.part.symmetry,
        )
        .with_bottom(self.bottom_friction, self.tilt_deg.to_radians())
    }
}

pub const REGISTRATION: Registration = Registration {
    name: "tray",
    kind: DomainKind::Tray,
    parse: parse_any,
};

fn plan_model<B: StateSet>(
    model: &TrayModel,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let d = TrayDomain::<B>::new(model);
    let goals = model.finite.goals.len();
    crate::task::plan_chance(
        &REGISTRATION,
        &d,
        &model.finite.name,
        goals,
        options,
        progress,
    )
}

/// Plans a tray model, its beliefs in a word or wider bitsets.
fn compile_model(
    model: &TrayModel,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    if model.poses.len() <= 64 {
        plan_model::<u64>(model, options, progress)
    } else {
        plan_model::<Wide>(model, options, progress)
    }
}

/// `gwn verify` of a plan against a model (with beams) and the model
/// without them (for a blind plan's odds).
fn verify_model(
    model: &TrayModel,
    blind: &TrayModel,
    rig: &TrayConfig,
    plan: &Plan<'_>,
) -> (Verdict, Reach) {
    let (t, r) = check::resolve_with(model, blind, plan);
    let (mut v, reach) = explicit::check::check(&t, &r, plan, DomainKind::Tray);
    v.add(crate::report::rig_problem(plan, &rig.encode()));
    v.add(explicit::figures::promise_problems(&t, &r, plan));
    if let Some(f) = explicit::figures::figures(&t, &r, plan) {
        v.success_probability = Some(f.success_probability);
        v.expected_steps = Some(f.expected_steps);
    }
    (v, reach)
}

fn info_model(model: &TrayModel) -> gwn_planner::info::Info {
    if model.poses.len() <= 64 {
        gwn_planner::info::first_moves(&TrayDomain::<u64>::new(model))
    } else {
        gwn_planner::info::first_moves(&TrayDomain::<Wide>::new(model))
    }
}

/// A plan's records named after a resolved model's, for `explain`.
fn labels_of(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>) -> Labels {
    let mut labels = Labels::of_plan(plan);
    name_records(t, plan, &mut labels);
    labels.with_reach(explicit::check::check(t, r, plan, DomainKind::Tray).1)
}

impl crate::task::Task for TrayTask {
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
        tilt::choose(self, |deg| {
            let t = self.at_tilt(deg);
            compile_model(&TrayModel::new(&t, options.sensing), options, progress)
        })
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        let t = self.for_plan(plan);
        verify_model(
            &TrayModel::new(&t, true),
            &TrayModel::new(&t, false),
            &t.rig,
            plan,
        )
    }

    fn info(&self) -> Option<gwn_planner::info::Info> {
        Some(info_model(&TrayModel::new(self, true)))
    }

    fn node_info(&self, plan: &Plan<'_>) -> Option<Vec<explicit::figures::NodeInfo>> {
        let (t, r) = check::resolve(&self.for_plan(plan), plan);
        explicit::figures::node_info(&t, &r, plan)
    }

    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        _trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        let (t, r) = check::resolve(&self.for_plan(plan), plan);
        Ok(Box::new(explicit::sim::FiniteWorld::new(
            Cow::Owned(t),
            r,
            DomainKind::Tray,
            plan,
            nature,
            seed,
        )))
    }

    fn labels(&self, plan: &Plan<'_>) -> Labels {
        let (t, r) = check::resolve(&self.for_plan(plan), plan);
        labels_of(&t, &r, plan)
    }

    fn plot(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
        plot::write_all(self, dir).map_err(PlotError::Write)
    }

    fn validate(
        &self,
        settings: &Settings,
        progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        Ok((validate::validate_tray(self, settings, progress), "tilts"))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
