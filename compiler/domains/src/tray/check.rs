//! Checking tray tables (`gwn verify`, `simulate`, `explain`): a plan's
//! records read back as a finite task over the model's poses, each tilt
//! recomputed by the mechanics, then checked as a finite plan.
//!
//! The planner assumes a tilt may be off by up to [`TILT_SLACK`]; so does
//! the check: a tilt's outcomes are those of every azimuth within the slack
//! of the table's (an `f32`), found by recomputing the tilt once in each
//! piece the critical azimuths cut that window into (the outcome is the
//! same across a piece: that is what makes azimuths critical).

use super::mechanics::{gravity, union_critical, Pose, Tray};
use super::{TrayModel, TrayTask, TILT_SLACK};
use crate::explicit::check::Resolution;
use crate::explicit::{FiniteAction, FiniteTask};
use gwn_runtime::{Action, Plan, Sensor};

/// A plan's tray records read back as a finite task over the model's
/// states plus one sink, [`CONFUSED`], for outcomes the model cannot name.
/// Each `Tilt` is recomputed from its azimuth by the mechanics, not looked
/// up among the planner's classes.
pub fn resolve(t: &TrayTask, plan: &Plan<'_>) -> (FiniteTask, Resolution) {
    resolve_with(&TrayModel::new(t, true), &TrayModel::new(t, false), plan)
}

/// [`resolve`] against a model (with beams) and the model a plan without
/// beams was made with (for its tilts' odds). With several parts each
/// state's tilt is recomputed by its own part's mechanics.
pub fn resolve_with(
    model: &TrayModel,
    blind: &TrayModel,
    plan: &Plan<'_>,
) -> (FiniteTask, Resolution) {
    let mut task = model.finite.clone();
    let sink = task.states.len();
    task.states.push(CONFUSED.into());
    // A tilt keeps the part (member) and the beam's place (copy).
    let per = model.poses.len() / model.placement.as_ref().map_or(1, |p| p.copies());
    let find = |x: usize, p: &Pose| {
        let v = model.member_of[x];
        let tray = &model.members[v].tray;
        (x - x % per..x - x % per + per).find(|y| {
            let q = &model.poses[*y];
            model.member_of[*y] == v && q.place == p.place && tray.same(q.theta, p.theta)
        })
    };
    task.actions.clear();
    task.odds.actions.clear();
    let trays: Vec<&Tray> = model.members.iter().map(|m| &m.tray).collect();
    let critical = critical_of(model, &trays);
    let mut actions = Vec::new();
    for i in 0..plan.action_count() {
        let azimuth = match plan.action(i) {
            Some(Action::Tilt { azimuth }) => azimuth,
            Some(Action::MoveBeam { beam, distance_mm }) => {
                actions.push(move_action(model, beam, distance_mm));
                continue;
            }
            _ => {
                actions.push(None);
                continue;
            }
        };
        let window = window(&critical, f64::from(azimuth));
        let mut effect: Vec<Vec<usize>> = model
            .poses
            .iter()
            .enumerate()
            .map(|(x, p)| {
                let tray = trays[model.member_of[x]];
                tilted(tray, p, &window, sink, |q| find(x, q).unwrap_or(sink))
            })
            .collect();
        effect.push(vec![sink]);
        task.odds
            .actions
            .push(tilt_odds(&[model, blind], azimuth, &effect));
        actions.push(Some(task.actions.len()));
        task.actions.push(FiniteAction {
            name: format!("TILT {:.2}°", f64::from(azimuth).to_degrees()),
            effect,
        });
    }
    // The model's moves after the recomputed tilts, each also leaving
    // the sink where it is; `move_action` numbered them from `MOVED`.
    let first_move = task.actions.len();
    for a in &model.finite.actions[model.azimuths.len()..] {
        let mut effect = a.effect.clone();
        effect.push(vec![sink]);
        task.odds.actions.push(Vec::new());
        task.actions.push(FiniteAction {
            name: a.name.clone(),
            effect,
        });
    }
    for a in actions.iter_mut().flatten() {
        if *a >= MOVED {
            *a = first_move + (*a - MOVED);
        }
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

/// Every part's critical azimuths, each over its own poses.
fn critical_of(model: &TrayModel, trays: &[&Tray]) -> Vec<f64> {
    let own: Vec<Vec<Pose>> = (0..model.members.len())
        .map(|v| {
            (0..model.poses.len())
                .filter(|x| model.member_of[*x] == v)
                .map(|x| model.poses[x])
                .collect()
        })
        .collect();
    union_critical(trays, &own)
}

/// The states a tilt at each azimuth of `window` takes pose `p` to (by
/// `index`), `sink` where the model has no outcome, sorted.
fn tilted(
    tray: &Tray,
    p: &Pose,
    window: &[f64],
    sink: usize,
    index: impl Fn(&Pose) -> usize,
) -> Vec<usize> {
    let mut to: Vec<usize> = Vec::new();
    for psi in window {
        match tray.tilt(*p, gravity(*psi)) {
            Ok(qs) if !qs.is_empty() => to.extend(qs.iter().map(&index)),
            _ => to.push(sink),
        }
    }
    to.sort_unstable();
    to.dedup();
    to
}

/// The probabilities of a table's tilt at `azimuth`, by the model's odds
/// of the tilt class it stands for (the first of `models` to have it),
/// over the outcomes the check found (`effect`, per state); an outcome
/// the model does not list gets 0. Empty (uniform) where no model has the
/// class: a table made by other means.
fn tilt_odds(models: &[&TrayModel], azimuth: f32, effect: &[Vec<usize>]) -> Vec<Vec<f64>> {
    for m in models {
        let Some(k) = m.azimuths.iter().position(|a| *a as f32 == azimuth) else {
            continue;
        };
        let own = &m.finite.actions[k].effect;
        return effect
            .iter()
            .enumerate()
            .map(|(x, to)| {
                to.iter()
                    .map(|y| {
                        own.get(x)
                            .and_then(|o| o.iter().position(|z| z == y))
                            .map_or(0.0, |j| m.finite.odds.outcome(k, x, j, own[x].len()))
                    })
                    .collect()
            })
            .collect();
    }
    Vec::new()
}

/// Azimuths that stand for every one within [`TILT_SLACK`] of `psi`:
/// `psi` itself and the middle of each piece that the `critical` azimuths
/// (sorted, in `[0, 2π)`) cut the window into.
fn window(critical: &[f64], psi: f64) -> Vec<f64> {
    use std::f64::consts::{PI, TAU};
    let mut cuts: Vec<f64> = critical
        .iter()
        .map(|c| (c - psi + PI).rem_euclid(TAU) - PI)
        .filter(|d| d.abs() < TILT_SLACK)
        .collect();
    cuts.sort_by(f64::total_cmp);
    let mut ends = vec![-TILT_SLACK];
    ends.extend(cuts);
    ends.push(TILT_SLACK);
    let mut out = vec![psi];
    out.extend(ends.windows(2).map(|w| psi + (w[0] + w[1]) / 2.0));
    out
}

/// Where [`move_action`] numbers the model's moves until they are placed
/// after the tilts.
const MOVED: usize = usize::MAX / 2;

/// The model's move a `MoveBeam` record stands for: the same beam, to the
/// midpoint of one of its places (as the planner writes it); `None` for a
/// place the task does not list.
fn move_action(model: &TrayModel, beam: u16, distance_mm: f32) -> Option<usize> {
    let p = model.placement.as_ref()?;
    if usize::from(beam) != p.beam || p.calibrates() {
        return None;
    }
    (0..p.places.len())
        .find(|k| p.distance(*k) as f32 == distance_mm)
        .map(|k| MOVED + k)
}

/// The state a confusing outcome leads to when a plan is checked.
pub const CONFUSED: &str = "CONFUSED";
