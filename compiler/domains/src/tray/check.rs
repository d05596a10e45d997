//! Checking tray tables (`gwn verify`, `simulate`, `explain`): a plan's
//! records read back as a finite task over the model's poses, each tilt
//! recomputed by the mechanics, then checked as a finite plan.

use super::mechanics::{gravity, Pose};
use super::{TrayModel, TrayTask};
use crate::finite::check::Resolution;
use crate::finite::{FiniteAction, FiniteTask};
use gwn_runtime::{Action, Plan, Sensor};

/// A plan's tray records read back as a finite task over the model's
/// states plus one sink, [`CONFUSED`], for outcomes the model cannot name.
/// Each `Tilt` is recomputed from its azimuth by the mechanics, not looked
/// up among the planner's classes.
pub fn resolve(t: &TrayTask, plan: &Plan<'_>) -> (FiniteTask, Resolution) {
    let model = TrayModel::new(t, true);
    let mut task = model.finite.clone();
    let sink = task.states.len();
    task.states.push(CONFUSED.into());
    let find = |p: &Pose| {
        model
            .poses
            .iter()
            .position(|q| q.place == p.place && model.tray.same(q.theta, p.theta))
    };
    task.actions.clear();
    let mut actions = Vec::new();
    for i in 0..plan.action_count() {
        let Some(Action::Tilt { azimuth }) = plan.action(i) else {
            actions.push(None);
            continue;
        };
        let u = gravity(f64::from(azimuth));
        let mut effect: Vec<Vec<usize>> = model
            .poses
            .iter()
            .map(|p| match model.tray.tilt(*p, u) {
                Ok(to) if !to.is_empty() => to.iter().map(|q| find(q).unwrap_or(sink)).collect(),
                _ => vec![sink],
            })
            .collect();
        effect.push(vec![sink]);
        actions.push(Some(task.actions.len()));
        task.actions.push(FiniteAction {
            name: format!("TILT {:.2}°", f64::from(azimuth).to_degrees()),
            effect,
        });
    }
    for s in &mut task.sensors {
        s.consistent.push(vec![0, 1]);
    }
    let sensors = (0..plan.sensor_count())
        .map(|i| match plan.sensor(i) {
            Some(Sensor::Beam { index }) => {
                (usize::from(index) < task.sensors.len()).then_some(usize::from(index))
            }
            _ => None,
        })
        .collect();
    (task, Resolution { actions, sensors })
}

/// The state a confusing outcome leads to when a plan is checked.
pub const CONFUSED: &str = "CONFUSED";
