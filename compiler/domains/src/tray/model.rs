//! A tray task made finite: the resting poses reachable from the start
//! under the tilt classes, each class's outcomes widened by [`TILT_SLACK`],
//! and the beams' readings in each pose.

use super::mechanics::{gravity, Confusion, Place, Pose, Tray, WALLS};
use super::odds::{self, window, Outcome};
use super::{Beam, GoalKind, TrayTask};
use crate::explicit::{FiniteAction, FiniteSensor, FiniteTask};
use gwn_runtime::tray::TrayConfig;

/// Tilt classes narrower than this (radians, 0.001°) are not used: a servo
/// could not hit them, and an `f32` azimuth might leave them.
pub const MIN_CLASS: f64 = 1e-3 * std::f64::consts::PI / 180.0;

/// How far (radians, 1°) a tilt's azimuth may be off: servos, gimbal and
/// the model's own edges. A tilt's outcome includes those of every class
/// within this of its azimuth, so narrow classes buy nothing.
pub const TILT_SLACK: f64 = std::f64::consts::PI / 180.0;

/// Readings of a beam: branch 0 is broken, 1 unbroken (the pin is high).
pub const READINGS: [&str; 2] = ["0", "1"];

/// A tray task made finite: its reachable poses, tilt classes and beams.
pub struct TrayModel {
    pub tray: Tray,
    pub poses: Vec<Pose>,
    /// States named after the poses; one action per kept tilt class, one
    /// sensor per beam (none when planning without sensing).
    pub finite: FiniteTask,
    /// Each action's azimuth (radians, a class's midpoint).
    pub azimuths: Vec<f64>,
    /// Per action, the states from which it has a confusing outcome.
    pub confusions: Vec<Vec<(usize, Confusion)>>,
    /// Tilt classes found, before merging equal and dominated ones.
    pub classes: usize,
    pub rig: TrayConfig,
}

fn pose_name(p: &Pose) -> String {
    let at = match p.place {
        Place::Mid(w) => w.name(),
        Place::Corner(c) => c.name(),
    };
    format!("{at}@{:.2}", p.theta.to_degrees())
}

impl TrayModel {
    pub fn new(task: &TrayTask, sensing: bool) -> TrayModel {
        let tray = task.mechanics();
        let mut poses: Vec<Pose> = Vec::new();
        for w in &task.start {
            for theta in tray.stable(*w) {
                poses.push(Pose {
                    place: Place::Mid(*w),
                    theta,
                });
            }
        }
        let initial: Vec<usize> = (0..poses.len()).collect();
        let (classes, outcomes) = close(&tray, &mut poses);
        let azimuths: Vec<f64> = classes.iter().map(|c| c.0).collect();
        let exact = sorted(&outcomes);
        let rows = widen(&exact, &classes, TILT_SLACK);
        let kept = keep(&classes, &rows, poses.len());
        let actions: Vec<FiniteAction> = kept
            .iter()
            .map(|a| FiniteAction {
                name: format!("TILT {:.2}°", azimuths[*a].to_degrees()),
                effect: rows[*a]
                    .iter()
                    .map(|r| r.clone().unwrap_or_default())
                    .collect(),
            })
            .collect();
        let beams: &[Beam] = if sensing { &task.beams } else { &[] };
        let confusions = kept
            .iter()
            .map(|a| {
                rows[*a]
                    .iter()
                    .enumerate()
                    .filter_map(|(x, r)| r.as_ref().err().map(|c| (x, *c)))
                    .collect()
            })
            .collect();
        let sensors = beam_sensors(&tray, beams, &poses);
        let effects: Vec<Vec<Vec<usize>>> = actions.iter().map(|a| a.effect.clone()).collect();
        let odds = odds::odds(&odds::Inputs {
            tray: &tray,
            poses: &poses,
            starts: initial.len(),
            classes: &classes,
            exact: &exact,
            slack: TILT_SLACK,
            kept: &kept,
            effects: &effects,
            beams,
            readings: &sensors
                .iter()
                .map(|s| s.consistent.clone())
                .collect::<Vec<_>>(),
        });
        let finite = FiniteTask {
            name: task.name.clone(),
            states: state_names(&poses),
            initial,
            goals: goals(&tray, &poses, task.goal),
            actions,
            sensors,
            odds,
        };
        TrayModel {
            azimuths: kept.iter().map(|a| azimuths[*a]).collect(),
            tray,
            poses,
            finite,
            confusions,
            classes: classes.len(),
            rig: task.rig,
        }
    }
}

/// Adds to `poses` every pose the tilts reach from them, and returns the
/// tilt classes with each one's outcome from each pose. Corner poses add
/// critical azimuths, so this repeats until neither the poses nor the
/// classes change.
fn close(tray: &Tray, poses: &mut Vec<Pose>) -> (Vec<(f64, f64)>, Vec<Vec<Outcome>>) {
    let find = |poses: &[Pose], p: &Pose| {
        poses
            .iter()
            .position(|q| q.place == p.place && tray.same(q.theta, p.theta))
    };
    // Most classes survive a round unchanged: keep their outcomes.
    let mut memo: std::collections::HashMap<(u64, usize), Outcome> =
        std::collections::HashMap::new();
    loop {
        // Every gap, however narrow, for widening; only classes of at
        // least MIN_CLASS become actions.
        let classes = tray.classes(poses, 0.0);
        let azimuths: Vec<f64> = classes.iter().map(|c| c.0).collect();
        let before = poses.len();
        let mut outcomes = Vec::with_capacity(azimuths.len());
        for psi in &azimuths {
            let u = gravity(*psi);
            let mut row = Vec::with_capacity(poses.len());
            let mut k = 0;
            while k < poses.len() {
                if let Some(r) = memo.get(&(psi.to_bits(), k)) {
                    row.push(r.clone());
                    k += 1;
                    continue;
                }
                let r = tray.tilt(poses[k], u).and_then(|to| {
                    if to.is_empty() {
                        return Err(Confusion::Undecided);
                    }
                    Ok(to
                        .iter()
                        .map(|p| match find(poses, p) {
                            Some(i) => i,
                            None => {
                                poses.push(*p);
                                poses.len() - 1
                            }
                        })
                        .collect::<Vec<usize>>())
                });
                memo.insert((psi.to_bits(), k), r.clone());
                row.push(r);
                k += 1;
            }
            outcomes.push(row);
        }
        if poses.len() == before {
            return (classes, outcomes);
        }
    }
}

/// The classes that become actions (ascending): equal classes merged, then
/// dominated ones dropped. `b` dominates `a` if it is confusing only where
/// `a` is and its outcomes (`rows`, over `n` states) are subsets. Widest
/// classes first, so that of equal ones the widest stays: its midpoint is
/// farthest from where outcomes change.
fn keep(classes: &[(f64, f64)], rows: &[Vec<Outcome>], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..classes.len())
        .filter(|k| classes[*k].1 >= MIN_CLASS)
        .collect();
    order.sort_by(|a, b| classes[*b].1.total_cmp(&classes[*a].1));
    let dominates = |b: usize, a: usize| {
        (0..n).all(|x| match (&rows[b][x], &rows[a][x]) {
            (_, Err(_)) => true,
            (Err(_), Ok(_)) => false,
            (Ok(rb), Ok(ra)) => rb.iter().all(|y| ra.binary_search(y).is_ok()),
        })
    };
    let mut kept: Vec<usize> = Vec::new();
    for a in order {
        if kept.iter().any(|b| dominates(*b, a)) {
            continue;
        }
        kept.retain(|b| !dominates(a, *b));
        kept.push(a);
    }
    kept.sort_unstable();
    kept
}

/// Each outcome's poses sorted, without repeats.
fn sorted(outcomes: &[Vec<Outcome>]) -> Vec<Vec<Outcome>> {
    let sort = |r: &Outcome| {
        r.as_ref()
            .map(|v| {
                let mut v = v.clone();
                v.sort_unstable();
                v.dedup();
                v
            })
            .map_err(|c| *c)
    };
    outcomes
        .iter()
        .map(|row| row.iter().map(sort).collect())
        .collect()
}

/// One sensor per beam, its readings in each pose.
fn beam_sensors(tray: &Tray, beams: &[Beam], poses: &[Pose]) -> Vec<FiniteSensor> {
    beams
        .iter()
        .enumerate()
        .map(|(k, b)| FiniteSensor {
            name: format!("BEAM{k}-{}", b.wall.name()),
            readings: READINGS.iter().map(|r| r.to_string()).collect(),
            consistent: poses.iter().map(|p| beam_readings(tray, b, p)).collect(),
        })
        .collect()
}

/// The poses' names, unique (a repeated name gets `#2`, `#3`, ...).
fn state_names(poses: &[Pose]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for p in poses {
        let base = pose_name(p);
        let mut name = base.clone();
        let mut k = 2;
        while names.contains(&name) {
            name = format!("{base}#{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}

impl TrayModel {
    /// The poses a part may start in.
    pub fn starts(&self) -> Vec<Pose> {
        self.finite.initial.iter().map(|i| self.poses[*i]).collect()
    }
}

/// Each class's outcomes widened to every class within `slack` of its
/// midpoint (classes are in azimuth order around the circle): a tilt
/// executed that far off may land in those. A confusing outcome anywhere
/// makes the state confusing.
fn widen(
    exact: &[Vec<Result<Vec<usize>, Confusion>>],
    classes: &[(f64, f64)],
    slack: f64,
) -> Vec<Vec<Result<Vec<usize>, Confusion>>> {
    (0..classes.len())
        .map(|k| {
            let near: Vec<usize> = window(classes, k, slack).iter().map(|c| c.0).collect();
            let row: Vec<Result<Vec<usize>, Confusion>> = (0..exact[k].len())
                .map(|x| {
                    let mut out: Vec<usize> = Vec::new();
                    for j in &near {
                        match &exact[*j][x] {
                            Err(c) => return Err(*c),
                            Ok(v) => out.extend(v),
                        }
                    }
                    out.sort_unstable();
                    out.dedup();
                    Ok(out)
                })
                .collect();
            row
        })
        .collect()
}

/// The readings beam `b` may give with the part in pose `p`.
pub fn beam_readings(tray: &Tray, b: &Beam, p: &Pose) -> Vec<usize> {
    match tray.extent(*p, b.wall) {
        None => vec![0, 1],
        Some((near, far)) => {
            let surely_broken = near <= b.near && b.far <= far;
            let surely_clear = far < b.near || near > b.far;
            match (surely_broken, surely_clear) {
                (true, _) => vec![0],
                (_, true) => vec![1],
                _ => vec![0, 1],
            }
        }
    }
}

fn goals(tray: &Tray, poses: &[Pose], kind: GoalKind) -> Vec<Vec<usize>> {
    match kind {
        GoalKind::Pose => (0..poses.len())
            .filter(|i| matches!(poses[*i].place, Place::Corner(_)))
            .map(|i| vec![i])
            .collect(),
        GoalKind::Orientation => {
            let mut out: Vec<Vec<usize>> = Vec::new();
            for w in WALLS {
                for (i, p) in poses.iter().enumerate() {
                    if !p.place.touches(w) {
                        continue;
                    }
                    let set: Vec<usize> = (0..poses.len())
                        .filter(|j| {
                            poses[*j].place.touches(w) && tray.same(poses[*j].theta, p.theta)
                        })
                        .collect();
                    if set.first() == Some(&i) {
                        out.push(set);
                    }
                }
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widening_gives_a_narrow_class_its_neighbours_outcomes() {
        let classes = [(0.0, 0.01), (0.5, 1.0), (3.5, 5.27)];
        let exact = vec![
            vec![Ok(vec![0]), Ok(vec![2])],
            vec![Ok(vec![1]), Ok(vec![2])],
            vec![Err(Confusion::NoContact), Ok(vec![1])],
        ];
        let wide = widen(&exact, &classes, 0.02);
        // The narrow class reaches both neighbours, one of them confusing.
        assert_eq!(wide[0], vec![Err(Confusion::NoContact), Ok(vec![1, 2])]);
        // Wide classes keep their own outcomes.
        assert_eq!(wide[1], exact[1]);
        assert_eq!(wide[2], exact[2]);
    }
}
