//! `gwn validate --physics` for a tray that may hold one of several parts
//! ([`TraySet`]): each case tilts a part drawn uniformly, each plan run
//! draws the true part (and its start pose) first. A run succeeds only if
//! the goal it ends in names the true part and the part lies as promised;
//! a wrong part is a failure of its own kind in the report, and the
//! report's identification accuracy counts the runs naming the true part.

use super::{one_case, plans_of, Planned, Runs};
use crate::report::{Settings, Tally, Validation};
use crate::task::Task;
use crate::tray::{TrayModel, TraySet, TrayTask};
use gwn_planner::search::Options;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

impl Planned {
    fn of_set(t: &TraySet) -> Option<Planned> {
        let c = t.compile(&Options::default(), &mut |_| {}).ok()?;
        let bytes = c.table?;
        // At the tilt size the planner chose.
        let t = t.for_plan(&gwn_runtime::Plan::parse(&bytes).ok()?);
        Some(Planned {
            tasks: tasks(&t),
            model: t.model(true),
            bytes,
            success_probability: c.summary.success_probability?,
            expected_steps: c.summary.expected_steps?,
        })
    }
}

/// The task of each part `t` plans with, in its members' order.
fn tasks(t: &TraySet) -> Vec<TrayTask> {
    t.parts
        .iter()
        .map(|p| TrayTask {
            part: p.part.clone(),
            ..t.base.clone()
        })
        .collect()
}

/// The physics validation of a task with several parts.
pub fn validate_set(
    t: &TraySet,
    s: &Settings,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Validation {
    let start = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let tasks = tasks(t);
    let models: Vec<TrayModel> = tasks.iter().map(|k| TrayModel::new(k, false)).collect();
    let mut tally = Tally::default();
    let mut draws = 0;
    while tally.done < s.cases && draws < 100 * s.cases.max(1) {
        draws += 1;
        let v = rng.random_range(0..tasks.len());
        let (task, model) = (&tasks[v], &models[v]);
        if model.poses.is_empty() || model.azimuths.is_empty() {
            continue;
        }
        if one_case(task, model, s, &mut rng, &mut tally) {
            tally.progress(s, progress);
        }
    }
    let runs: Runs = plans_of(&t.base, Planned::of_set(t), s, &mut rng, progress);
    let mut v = tally.validation(
        s,
        (super::TOLERANCE_DEG, t.base.wall_friction),
        (runs.success, runs.failures),
        start,
    );
    v.ran(runs.ran);
    (
        v.plan_success_probability,
        v.plan_expected_steps,
        v.plan_mean_steps,
    ) = (runs.model_success, runs.model_steps, runs.mean_steps);
    v.identification = runs.identification;
    v
}
