//! `gwn validate --physics` for tray tasks: the tilt model against rapier2d.
//!
//! 1. **Agreement.** Random cases: a reachable pose of the model, placed in
//!    the tray (a mid-wall pose at a random place along its wall, clear of
//!    the corners), and one of the tilts the planner may use (a class's
//!    representative azimuth). Cases the model calls confusing are drawn
//!    again: plans never use them. The physical end must touch the same
//!    walls as a predicted pose and lie within [`TOLERANCE_DEG`] of its
//!    orientation (modulo the part's symmetry).
//! 2. **Plans.** The compiled table runs on the runtime's executor with the
//!    physics engine as nature; each beam's distance is drawn once per run
//!    from its interval, and a beam reads broken where the simulated part
//!    spans it. A run succeeds if the part ends in the promised goal. With
//!    random parts, every run plans a fresh orientable random polygon.
//!    Each tilt is made as the rig makes it ([`super::servos`]): from
//!    level, at the servos' speed, after levelling between tilts, and off
//!    in azimuth and magnitude by the errors asked for. Beside the runs'
//!    success and mean steps, the plans' own figures under the model's
//!    probabilities.
//! 3. **Calibration.** For some start poses and tilts the model gives
//!    several outcomes, the model's probability of each beside the
//!    engine's frequency ([`calibrate`]).

mod calibrate;
mod planned;
mod rig;
mod several;

use planned::Planned;

pub use several::validate_set;

use super::mechanics::{gravity, Place, Pose, Tray, Wall, CORNERS, WALLS};
use super::{TrayModel, TrayTask};
use crate::part::Part;
use crate::report::{Accuracy, Settings, Tally, Validation};
use gwn_physics::tray::{tilt_sized, tilt_with, PartPose, TiltParams, TiltResult, TraySetup};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How close (degrees) a physical end must be to a predicted orientation.
pub const TOLERANCE_DEG: f64 = 1.0;
/// How close (degrees) a plan's physical end must be to its goal.
pub const PLAN_TOLERANCE_DEG: f64 = 2.0;

fn setup(t: &TrayTask, tray: &Tray) -> TraySetup {
    TraySetup {
        hull: tray.hull.iter().map(|v| [v.x, v.y]).collect(),
        width: t.width,
        height: t.height,
        friction: t.wall_friction,
        bottom_friction: t.bottom_friction,
    }
}

/// One tilt of `t`'s part in the engine toward `psi`, at once, from
/// `start`: of the task's size where the bottom has friction (else the
/// size does not matter).
fn engine_tilt(t: &TrayTask, tray: &Tray, start: PartPose, psi: f64, p: &TiltParams) -> TiltResult {
    if t.bottom_friction > 0.0 {
        tilt_sized(&setup(t, tray), start, psi, t.tilt_deg.to_radians(), p)
    } else {
        tilt_with(&setup(t, tray), start, psi, p)
    }
}

/// The engine's settings: its own, or without the speed governor.
fn params(s: &Settings) -> TiltParams {
    let p = TiltParams::default();
    if s.governor {
        p
    } else {
        TiltParams {
            max_speed: f64::INFINITY,
            max_spin: f64::INFINITY,
            ..p
        }
    }
}

/// An azimuth of the class whose middle is `mid`, between the `critical`
/// azimuths (sorted) around it: one of its ends a tenth of the time each,
/// else uniform over it.
fn anywhere_in_class(critical: &[f64], mid: f64, rng: &mut ChaCha8Rng) -> f64 {
    use std::f64::consts::TAU;
    let lo = critical
        .iter()
        .map(|c| mid - (mid - c).rem_euclid(TAU))
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = critical
        .iter()
        .map(|c| mid + (c - mid).rem_euclid(TAU))
        .fold(f64::INFINITY, f64::min);
    if !(lo.is_finite() && hi.is_finite()) {
        return mid;
    }
    match rng.random_range(0..10) {
        0 => lo,
        1 => hi,
        _ => rng.random_range(lo..=hi),
    }
}

fn random_task(rng: &mut ChaCha8Rng, t: &TrayTask) -> Option<TrayTask> {
    let n = rng.random_range(3..=10);
    let radius = t.width.min(t.height) / 8.0;
    let part = Part::random(n, radius, rng)?;
    Some(TrayTask {
        name: "random".into(),
        part,
        ..t.clone()
    })
}

/// A model pose placed in the tray; mid-wall poses at a random place
/// along the wall, clear of the corners.
fn place(tray: &Tray, p: &Pose, rng: &mut ChaCha8Rng) -> PartPose {
    let center = match p.place {
        Place::Corner(c) => tray.corner_center(c, p.theta),
        Place::Mid(w) => {
            let ends = tray.ends(w);
            let (lo, hi) = (ends[0].min(ends[1]), ends[0].max(ends[1]));
            let clear = 2.0 * tray.size;
            let along = rng.random_range(lo + clear..=(hi - clear).max(lo + clear));
            // 0.01 mm off the wall, so the engine starts without overlap.
            tray.wall_center(w, p.theta, along) - 0.01 * w.out()
        }
    };
    PartPose {
        center: [center.x, center.y],
        theta: p.theta,
    }
}

/// Whether a physical end matches model pose `p`.
fn matches(tray: &Tray, touching: [bool; 4], end: &PartPose, p: &Pose, tol_deg: f64) -> bool {
    let walls: Vec<Wall> = WALLS.into_iter().filter(|w| touching[w.index()]).collect();
    let place = match walls.as_slice() {
        [w] => Place::Mid(*w),
        [a, b] => match CORNERS
            .into_iter()
            .find(|c| c.walls().contains(a) && c.walls().contains(b))
        {
            Some(c) => Place::Corner(c),
            None => return false,
        },
        _ => return false,
    };
    let d = (end.theta - p.theta).rem_euclid(tray.period);
    place == p.place && d.min(tray.period - d).to_degrees() <= tol_deg
}

fn describe(p: &Pose) -> String {
    let at = match p.place {
        Place::Mid(w) => w.name(),
        Place::Corner(c) => c.name(),
    };
    format!("{at}@{:.2}°", p.theta.to_degrees())
}

pub fn validate_tray(
    t: &TrayTask,
    s: &Settings,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Validation {
    let start = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let own = TrayModel::new(t, false);
    // Where the planner chooses the tilt's size, each case tilts by one of
    // the sizes it may choose.
    let sized: Vec<(TrayTask, TrayModel)> = t
        .tilt_choices()
        .into_iter()
        .filter(|_| t.chooses_tilt())
        .map(|deg| {
            let at = t.at_tilt(deg);
            let m = TrayModel::new(&at, false);
            (at, m)
        })
        .collect();
    let mut tally = Tally::default();
    let mut draws = 0;
    while tally.done < s.cases && draws < 100 * s.cases.max(1) {
        draws += 1;
        let fresh;
        let size = (!sized.is_empty()).then(|| rng.random_range(0..sized.len()));
        let (task, model) = if s.random_parts {
            let Some(mut r) = random_task(&mut rng, t) else {
                continue;
            };
            if let Some(k) = size {
                r = r.at_tilt(sized[k].0.tilt_deg);
            }
            fresh = (TrayModel::new(&r, false), r);
            (&fresh.1, &fresh.0)
        } else if let Some(k) = size {
            (&sized[k].0, &sized[k].1)
        } else {
            (t, &own)
        };
        if model.poses.is_empty() || model.azimuths.is_empty() {
            continue;
        }
        if one_case(task, model, s, &mut rng, &mut tally) {
            tally.progress(s, progress);
        }
    }
    let runs = plans(t, s, &mut rng, progress);
    let calibration = if s.random_parts || own.poses.is_empty() {
        Vec::new()
    } else {
        progress("calibration tilts", 0, calibrate::PAIRS);
        calibrate::calibrate(t, &own, s, &mut rng)
    };
    let mut v = tally.validation(
        s,
        (TOLERANCE_DEG, t.wall_friction),
        (runs.success, runs.failures),
        start,
    );
    v.ran(runs.ran);
    v.calibration = calibration;
    (
        v.plan_success_probability,
        v.plan_expected_steps,
        v.plan_mean_steps,
    ) = (runs.model_success, runs.model_steps, runs.mean_steps);
    v
}

/// What the plan runs did, and what their plans' figures say they should.
struct Runs {
    success: Option<f64>,
    /// How many runs there were: fewer than asked where random parts the
    /// planner can orient were too rare to draw.
    ran: usize,
    failures: Vec<String>,
    mean_steps: Option<f64>,
    model_success: Option<f64>,
    model_steps: Option<f64>,
    /// Of the runs whose goal names a part, how many named the true one.
    identification: Option<Accuracy>,
}

/// Tilts `task`'s part once from a random model pose toward one of the
/// planner's azimuths, in the physics and in `model`; false if the model
/// calls the case confusing (it abstains, and the case is drawn again).
fn one_case(
    task: &TrayTask,
    model: &TrayModel,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    tally: &mut Tally,
) -> bool {
    let pose = model.poses[rng.random_range(0..model.poses.len())];
    let mut psi = model.azimuths[rng.random_range(0..model.azimuths.len())];
    if s.whole_class {
        psi = anywhere_in_class(&model.tray.critical(&model.poses), psi, rng);
    }
    let Ok(predicted) = model.tray.tilt(pose, gravity(psi)) else {
        tally.abstained += 1;
        return false;
    };
    tally.predictions += predicted.len();
    let from = place(&model.tray, &pose, rng);
    let r = engine_tilt(task, &model.tray, from, psi, &params(s));
    let ok = r.settled
        && predicted
            .iter()
            .any(|p| matches(&model.tray, r.touching, &r.pose, p, TOLERANCE_DEG));
    tally.case(ok, r.settled, || {
        let names: Vec<String> = predicted.iter().map(describe).collect();
        let walls: Vec<&str> = WALLS
            .into_iter()
            .filter(|w| r.touching[w.index()])
            .map(|w| w.name())
            .collect();
        format!(
            "{}-gon from {} at ({:.1}, {:.1}), tilt {:.2}°: physics ended at {:.2}° touching [{}]{}, model predicts {{{}}}",
            task.part.hull.len(),
            describe(&pose),
            from.center[0],
            from.center[1],
            psi.to_degrees(),
            r.pose.theta.rem_euclid(model.tray.period).to_degrees(),
            walls.join(" "),
            if r.settled { "" } else { " without settling" },
            names.join(", ")
        )
    });
    true
}

fn plans(
    t: &TrayTask,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Runs {
    plans_of(t, Planned::new(t), s, rng, progress)
}

/// [`plans`] of the plan `own` (`t` is the task random parts are drawn
/// for).
fn plans_of(
    t: &TrayTask,
    own: Option<Planned>,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Runs {
    let none = Runs {
        success: None,
        ran: 0,
        failures: Vec::new(),
        mean_steps: None,
        model_success: None,
        model_steps: None,
        identification: None,
    };
    if !s.random_parts && own.is_none() {
        return none;
    }
    let (mut ok, mut runs, mut draws, mut failures) = (0, 0, 0, Vec::new());
    // Sums over the runs: steps taken, and each plan's own figures.
    let (mut steps, mut p_sum, mut e_sum) = (0usize, 0.0, 0.0);
    let mut identification: Option<Accuracy> = None;
    // With random parts, each run plans a fresh orientable polygon.
    while runs < s.plan_trials && draws < 100 * s.plan_trials.max(1) {
        draws += 1;
        let fresh;
        let p = if s.random_parts {
            let Some(r) = random_task(rng, t) else {
                continue;
            };
            let Some(p) = Planned::new(&r) else {
                continue;
            };
            fresh = p;
            &fresh
        } else {
            match &own {
                Some(p) => p,
                None => break,
            }
        };
        let trial = runs;
        runs += 1;
        p_sum += p.success_probability;
        e_sum += p.expected_steps;
        let (taken, result, named) = p.run(rng, params(s), s);
        steps += taken;
        if let Some(right) = named {
            let a = identification.get_or_insert_with(Accuracy::default);
            a.runs += 1;
            a.right += usize::from(right);
        }
        match result {
            Ok(()) => ok += 1,
            Err(w) if failures.len() < 10 => failures.push(format!(
                "trial {trial} ({}-gon{}): {w}",
                p.tasks[0].part.hull.len(),
                if s.random_parts {
                    format!(", vertices = {}", vertices(&p.tasks[0].part))
                } else {
                    String::new()
                }
            )),
            Err(_) => {}
        }
        if runs % (s.plan_trials / 5).max(1) == 0 {
            progress("plan runs", runs, s.plan_trials);
        }
    }
    // Random parts the planner could not orient in any draw: no runs.
    if runs == 0 {
        return none;
    }
    let n = runs as f64;
    Runs {
        success: Some(ok as f64 / n),
        ran: runs,
        failures,
        mean_steps: Some(steps as f64 / n),
        model_success: Some(p_sum / n),
        model_steps: Some(e_sum / n),
        identification,
    }
}

/// A part's vertices as a task file writes them, so a failure can be rerun.
fn vertices(part: &Part) -> String {
    let v: Vec<String> = part
        .vertices
        .iter()
        .map(|v| format!("[{:.3}, {:.3}]", v.x, v.y))
        .collect();
    format!("[{}]", v.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws stay within the class around the middle, ends included, and
    /// reach both ends; across 0 as well.
    #[test]
    fn draws_cover_the_whole_class() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for (critical, mid, lo, hi) in [
            (vec![0.5, 1.0, 4.0], 0.75, 0.5, 1.0),
            (vec![0.5, 1.0, 6.0], 6.2, 6.0, 0.5 + std::f64::consts::TAU),
        ] {
            let draws: Vec<f64> = (0..400)
                .map(|_| anywhere_in_class(&critical, mid, &mut rng))
                .collect();
            assert!(draws.iter().all(|d| (lo..=hi).contains(d)), "{draws:?}");
            assert!(draws.contains(&lo) && draws.contains(&hi));
            assert!(draws.iter().any(|d| *d > lo && *d < hi));
        }
    }
}
