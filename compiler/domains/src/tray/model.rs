//! A tray task made finite: the resting poses reachable from the start
//! under the tilt classes, each class's outcomes widened by [`TILT_SLACK`],
//! and the beams' readings in each pose.

use super::mechanics::{classes_between, gravity, union_critical, Confusion, Place, Pose, Tray};
use super::odds::{self, window, Outcome};
use super::placement::Placement;
use super::{Beam, Goals, Member, TrayTask};
use crate::explicit::{FiniteAction, FiniteSensor, FiniteTask, Odds};
use gwn_runtime::table::Calibration;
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
/// With several parts the states are (part, pose) pairs: each part's
/// poses in turn, in the order of [`TrayModel::members`].
#[derive(Clone)]
pub struct TrayModel {
    /// The first part's mechanics (the only part's, for one part).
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
    /// The parts the tray may hold, and per state the one it is of.
    pub members: Vec<Member>,
    pub member_of: Vec<usize>,
    /// Per goal set, the identity (index into `part_names`) all its states
    /// are of, where the goal names one.
    pub goal_parts: Vec<Option<usize>>,
    /// The identities' names; empty for a single part.
    pub part_names: Vec<String>,
    /// A beam that can be moved: its places are copies of the states,
    /// and the actions after the tilts move it ([`super::placement`]).
    pub placement: Option<Placement>,
    /// Per goal set, the range its calibrated beam is known to lie in.
    pub goal_calibrations: Vec<Option<Calibration>>,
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
        let one = Member {
            label: None,
            identity: 0,
            tray: task.mechanics(),
        };
        TrayModel::build(task, vec![one], Vec::new(), Goals::One(task.goal), sensing)
    }

    /// The model of `task`'s tray holding one of `members` (the task's own
    /// part is not used), identities named `part_names`.
    pub fn build(
        task: &TrayTask,
        members: Vec<Member>,
        part_names: Vec<String>,
        goal: Goals,
        sensing: bool,
    ) -> TrayModel {
        let trays: Vec<&Tray> = members.iter().map(|m| &m.tray).collect();
        let mut poses: Vec<Vec<Pose>> = trays.iter().map(|t| start_poses(t, task)).collect();
        let starts: Vec<usize> = poses.iter().map(Vec::len).collect();
        let (classes, outcomes) = close(&trays, &mut poses);
        let offsets = offsets(&poses);
        let n: usize = poses.iter().map(Vec::len).sum();
        let azimuths: Vec<f64> = classes.iter().map(|c| c.0).collect();
        let exact: Vec<Vec<Vec<Outcome>>> = outcomes.iter().map(|o| sorted(o)).collect();
        let own_rows: Vec<Vec<Vec<Outcome>>> = exact
            .iter()
            .map(|e| widen(e, &classes, TILT_SLACK))
            .collect();
        let rows = joined(own_rows, &offsets, classes.len());
        let kept = keep(&classes, &rows, n);
        let beams: &[Beam] = if sensing { &task.beams } else { &[] };
        let (actions, confusions) = tilt_actions(&kept, &rows, &azimuths);
        let all: Vec<Pose> = poses.concat();
        let member_of: Vec<usize> = (0..members.len())
            .flat_map(|v| std::iter::repeat_n(v, poses[v].len()))
            .collect();
        let sensors = beam_sensors(&trays, &member_of, beams, &all);
        let parts = (0..members.len())
            .map(|v| {
                let range = offsets[v]..offsets[v] + poses[v].len();
                part_odds(
                    &odds::Inputs {
                        tray: trays[v],
                        poses: &poses[v],
                        starts: starts[v],
                        classes: &classes,
                        exact: &exact[v],
                        slack: TILT_SLACK,
                        kept: &kept,
                        effects: &[],
                        beams,
                        readings: &[],
                    },
                    range,
                    &actions,
                    &sensors,
                )
            })
            .collect();
        let odds = joined_odds(parts, &members);
        let initial: Vec<usize> = (0..members.len())
            .flat_map(|v| offsets[v]..offsets[v] + starts[v])
            .collect();
        let (goals, goal_parts) = super::goals::goal_sets(&members, &offsets, &poses, goal);
        let states = match &members[..] {
            [only] if only.label.is_none() => state_names(&all),
            _ => labelled_names(&members, &poses),
        };
        let finite = FiniteTask {
            name: task.name.clone(),
            states,
            initial,
            goals,
            actions,
            sensors,
            odds,
        };
        TrayModel {
            azimuths: kept.iter().map(|a| azimuths[*a]).collect(),
            tray: members[0].tray.clone(),
            poses: all,
            finite,
            confusions,
            classes: classes.len(),
            rig: task.rig,
            members,
            member_of,
            goal_parts,
            part_names,
            placement: None,
            goal_calibrations: Vec::new(),
        }
    }
}

/// Where each part's states start: its poses follow the earlier parts'.
fn offsets(poses: &[Vec<Pose>]) -> Vec<usize> {
    poses
        .iter()
        .scan(0, |at, p| {
            let o = *at;
            *at += p.len();
            Some(o)
        })
        .collect()
}

/// Per action, the states from which it is confusing, and how.
type Confusions = Vec<Vec<(usize, Confusion)>>;

/// The kept classes as tilt actions (effects from `rows`, confusing
/// outcomes empty) and, per action, the states it confuses.
fn tilt_actions(
    kept: &[usize],
    rows: &[Vec<Outcome>],
    azimuths: &[f64],
) -> (Vec<FiniteAction>, Confusions) {
    let actions = kept
        .iter()
        .map(|a| FiniteAction {
            name: format!("TILT {:.2}°", azimuths[*a].to_degrees()),
            effect: rows[*a]
                .iter()
                .map(|r| r.clone().unwrap_or_default())
                .collect(),
        })
        .collect();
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
    (actions, confusions)
}

/// The stable poses of the part of `tray` on each of `task`'s start walls.
fn start_poses(tray: &Tray, task: &TrayTask) -> Vec<Pose> {
    let mut own = Vec::new();
    for w in &task.start {
        for theta in tray.stable(*w) {
            own.push(Pose {
                place: Place::Mid(*w),
                theta,
            });
        }
    }
    own
}

/// One part's odds: `inputs` with its effects and readings taken from
/// the states `range` of `actions` and `sensors` (renumbered from 0).
fn part_odds(
    inputs: &odds::Inputs<'_>,
    range: std::ops::Range<usize>,
    actions: &[FiniteAction],
    sensors: &[FiniteSensor],
) -> Odds {
    let effects: Vec<Vec<Vec<usize>>> = actions
        .iter()
        .map(|a| {
            a.effect[range.clone()]
                .iter()
                .map(|e| e.iter().map(|y| y - range.start).collect())
                .collect()
        })
        .collect();
    let readings: Vec<Vec<Vec<usize>>> = sensors
        .iter()
        .map(|s| s.consistent[range.clone()].to_vec())
        .collect();
    odds::odds(&odds::Inputs {
        effects: &effects,
        readings: &readings,
        ..*inputs
    })
}

/// Each part's rows (over its own poses) as one row over every state.
fn joined(mut own: Vec<Vec<Vec<Outcome>>>, offsets: &[usize], classes: usize) -> Vec<Vec<Outcome>> {
    if own.len() == 1 {
        return own.pop().unwrap_or_default();
    }
    (0..classes)
        .map(|k| {
            own.iter()
                .zip(offsets)
                .flat_map(|(rows, o)| {
                    rows[k]
                        .iter()
                        .map(move |r| r.clone().map(|v| v.iter().map(|y| y + o).collect()))
                })
                .collect()
        })
        .collect()
}

/// Each part's odds (over its own poses) as one, rows in state order; the
/// defaults of several parts each named after its part where they differ.
fn joined_odds(mut parts: Vec<Odds>, members: &[Member]) -> Odds {
    if parts.len() == 1 {
        return parts.remove(0);
    }
    let mut out = Odds {
        prior: Vec::new(),
        actions: vec![Vec::new(); parts[0].actions.len()],
        sensors: vec![Vec::new(); parts[0].sensors.len()],
        defaults: vec![format!(
            "start: uniform over the {} parts, and over each part's stable poses on the listed walls",
            members.len()
        )],
    };
    let common: Vec<String> = parts[0]
        .defaults
        .iter()
        .skip(1)
        .filter(|d| parts.iter().all(|p| p.defaults.contains(d)))
        .cloned()
        .collect();
    out.defaults.extend(common.iter().cloned());
    for (p, m) in parts.into_iter().zip(members) {
        for (a, rows) in p.actions.into_iter().enumerate() {
            out.actions[a].extend(rows);
        }
        for (s, rows) in p.sensors.into_iter().enumerate() {
            out.sensors[s].extend(rows);
        }
        let name = m.label.clone().unwrap_or_default();
        for d in p.defaults.iter().skip(1).filter(|d| !common.contains(d)) {
            out.defaults.push(format!("part {name}: {d}"));
        }
    }
    out
}

/// The tilt classes, and per part, class and pose the outcome.
type Closed = (Vec<(f64, f64)>, Vec<Vec<Vec<Outcome>>>);

/// Adds to each part's `poses` every pose the tilts reach from them, and
/// returns the tilt classes (of all parts' critical azimuths together)
/// with each part's outcome from each of its poses. Corner poses add
/// critical azimuths, so this repeats until neither the poses nor the
/// classes change.
fn close(trays: &[&Tray], poses: &mut [Vec<Pose>]) -> Closed {
    // Most classes survive a round unchanged: keep their outcomes.
    let mut memo: Vec<std::collections::HashMap<(u64, usize), Outcome>> =
        vec![Default::default(); trays.len()];
    loop {
        // Every gap, however narrow, for widening; only classes of at
        // least MIN_CLASS become actions.
        let classes = classes_between(&union_critical(trays, poses), 0.0);
        let azimuths: Vec<f64> = classes.iter().map(|c| c.0).collect();
        let mut grew = false;
        let mut all = Vec::with_capacity(trays.len());
        for (v, tray) in trays.iter().enumerate() {
            let before = poses[v].len();
            all.push(close_one(tray, &azimuths, &mut poses[v], &mut memo[v]));
            grew |= poses[v].len() != before;
        }
        if !grew {
            return (classes, all);
        }
    }
}

/// One round of [`close`] for one part: its outcome of each azimuth from
/// each of its poses, adding the poses reached.
fn close_one(
    tray: &Tray,
    azimuths: &[f64],
    poses: &mut Vec<Pose>,
    memo: &mut std::collections::HashMap<(u64, usize), Outcome>,
) -> Vec<Vec<Outcome>> {
    let find = |poses: &[Pose], p: &Pose| {
        poses
            .iter()
            .position(|q| q.place == p.place && tray.same(q.theta, p.theta))
    };
    let mut outcomes = Vec::with_capacity(azimuths.len());
    for psi in azimuths {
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
    outcomes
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

/// One sensor per beam, its readings in each state (`poses`, each of the
/// part `member_of` says, whose mechanics `trays` holds).
fn beam_sensors(
    trays: &[&Tray],
    member_of: &[usize],
    beams: &[Beam],
    poses: &[Pose],
) -> Vec<FiniteSensor> {
    beams
        .iter()
        .enumerate()
        .map(|(k, b)| FiniteSensor {
            name: format!("BEAM{k}-{}", b.wall.name()),
            readings: READINGS.iter().map(|r| r.to_string()).collect(),
            consistent: poses
                .iter()
                .zip(member_of)
                .map(|(p, v)| beam_readings(trays[*v], b, p))
                .collect(),
        })
        .collect()
}

/// The poses' names, unique (a repeated name gets `#2`, `#3`, ...).
fn state_names(poses: &[Pose]) -> Vec<String> {
    unique(poses.iter().map(pose_name))
}

/// Several parts' states named `PART:POSE` (`J:south@90.00`), unique.
fn labelled_names(members: &[Member], poses: &[Vec<Pose>]) -> Vec<String> {
    unique(members.iter().zip(poses).flat_map(|(m, ps)| {
        let label = m.label.clone().unwrap_or_default();
        ps.iter().map(move |p| format!("{label}:{}", pose_name(p)))
    }))
}

fn unique(bases: impl Iterator<Item = String>) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for base in bases {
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
