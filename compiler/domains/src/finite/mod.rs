//! The finite domain: states, actions and sensors listed by name in a task
//! file, exactly as in the paper's section 3 (`a: U × X → P(X)`,
//! `s: X → P(D)`), planned, checked and simulated by the explicit-state
//! engine ([`crate::explicit`]).

pub mod generate;
pub mod plot;
mod task;

pub use task::{parse, MAX_READINGS, MAX_STATES};

use crate::explicit::check::{self, Resolution};
use crate::explicit::{sim, FiniteDomain, FiniteTask};
use crate::graph::Graph;
use crate::render::Labels;
use crate::report::{Reach, Settings, Validation, Verdict};
use crate::simulate::{Nature, SimError, World};
use crate::task::{PlotError, Registration, ValidateError};
use gwn_planner::belief::Wide;
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::{DomainKind, Plan};
use std::borrow::Cow;

pub const REGISTRATION: Registration = Registration {
    name: "finite",
    kind: DomainKind::Finite,
    parse: |src| Ok(Box::new(parse(src)?)),
};

impl crate::task::Task for FiniteTask {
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
        if !options.sensing && !self.sensors.is_empty() {
            let blind = FiniteTask {
                sensors: Vec::new(),
                ..self.clone()
            };
            return blind.compile(options, progress);
        }
        let goals = self.goals.len();
        // The effect sets and preimages, one bit per state each, before
        // they are built.
        let n = self.states.len();
        let sets = self.actions.len() * n
            + self.sensors.iter().map(|s| s.readings.len()).sum::<usize>()
            + goals
            + 1;
        let bytes = sets.saturating_mul(n.div_ceil(64) * 8 + 16);
        gwn_planner::limits::reserve(options.memory_limit, bytes, "the task's effect sets")
            .map_err(gwn_planner::search::SearchError::from)?;
        if self.states.len() <= 64 {
            let d = FiniteDomain::<u64>::new(self);
            crate::task::plan_chance(&REGISTRATION, &d, &self.name, goals, options, progress)
        } else {
            let d = FiniteDomain::<Wide>::new(self);
            crate::task::plan_chance(&REGISTRATION, &d, &self.name, goals, options, progress)
        }
    }

    fn info(&self) -> Option<gwn_planner::info::Info> {
        Some(if self.states.len() <= 64 {
            gwn_planner::info::first_moves(&FiniteDomain::<u64>::new(self))
        } else {
            gwn_planner::info::first_moves(&FiniteDomain::<Wide>::new(self))
        })
    }

    fn node_info(&self, plan: &Plan<'_>) -> Option<Vec<crate::explicit::figures::NodeInfo>> {
        crate::explicit::figures::node_info(self, &Resolution::finite(self, plan), plan)
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        let r = Resolution::finite(self, plan);
        let (mut v, reach) = check::check(self, &r, plan, DomainKind::Finite);
        // Finite plans have no rig.
        v.add(crate::report::rig_problem(plan, &[]));
        v.add(crate::explicit::figures::promise_problems(self, &r, plan));
        if let Some(f) = crate::explicit::figures::figures(self, &r, plan) {
            v.success_probability = Some(f.success_probability);
            v.expected_steps = Some(f.expected_steps);
        }
        (v, reach)
    }

    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        _trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        let r = Resolution::finite(self, plan);
        let kind = DomainKind::Finite;
        Ok(Box::new(sim::FiniteWorld::new(
            Cow::Borrowed(self),
            r,
            kind,
            plan,
            nature,
            seed,
        )))
    }

    fn labels(&self, plan: &Plan<'_>) -> Labels {
        let mut labels = Labels::of_plan(plan);
        check::name_records(self, plan, &mut labels);
        labels.with_reach(self.verify(plan).1)
    }

    fn task_graph(&self, plan: &Plan<'_>) -> Option<Graph> {
        plot::task_graph(self, plan)
    }

    fn plot(&self, _dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
        Err(PlotError::Refused(
            "plot draws squeeze and tray tasks (use gwn dot for finite ones)",
        ))
    }

    fn validate(
        &self,
        _settings: &Settings,
        _progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        Err(ValidateError::Refused(
            "physics validation is for squeeze and tray tasks",
        ))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
