//! A tray model's goal sets: one part's corner poses or orientations, or,
//! with several parts, which part it is (and in what pose or orientation).

use super::mechanics::{Place, Pose, Tray, WALLS};
use super::{GoalKind, Goals, Member, SetGoal};

/// The goal sets over the states (each part's `poses` in turn, starting
/// at `offsets`), and the identity each names.
pub fn goal_sets(
    members: &[Member],
    offsets: &[usize],
    poses: &[Vec<Pose>],
    goal: Goals,
) -> (Vec<Vec<usize>>, Vec<Option<usize>>) {
    let own = |v: usize, kind: GoalKind| -> Vec<Vec<usize>> {
        goals(&members[v].tray, &poses[v], kind)
            .into_iter()
            .map(|g| g.into_iter().map(|x| x + offsets[v]).collect())
            .collect()
    };
    let kind = match goal {
        Goals::One(kind) => {
            let sets = own(0, kind);
            let parts = vec![None; sets.len()];
            return (sets, parts);
        }
        Goals::Set(g) => g,
    };
    let identities = members.iter().map(|m| m.identity + 1).max().unwrap_or(0);
    let of = |i: usize| (0..members.len()).filter(move |v| members[*v].identity == i);
    let (mut sets, mut parts) = (Vec::new(), Vec::new());
    match kind {
        SetGoal::Identify => {
            for i in 0..identities {
                sets.push(
                    of(i)
                        .flat_map(|v| offsets[v]..offsets[v] + poses[v].len())
                        .collect(),
                );
                parts.push(Some(i));
            }
        }
        SetGoal::IdentifyPose | SetGoal::IdentifyOrientation => {
            let k = per_part(kind);
            for i in 0..identities {
                for v in of(i) {
                    for g in own(v, k) {
                        sets.push(g);
                        parts.push(Some(i));
                    }
                }
            }
        }
        SetGoal::Pose | SetGoal::Orientation => {
            // One goal set per choice of a pose (orientation) for each
            // part, whichever part it is.
            let k = per_part(kind);
            let mut product: Vec<Vec<usize>> = vec![Vec::new()];
            for i in 0..identities {
                let choices: Vec<Vec<usize>> = of(i).flat_map(|v| own(v, k)).collect();
                product = product
                    .iter()
                    .flat_map(|p| {
                        choices.iter().map(move |c| {
                            let mut q = p.clone();
                            q.extend(c);
                            q
                        })
                    })
                    .collect();
            }
            for mut g in product {
                g.sort_unstable();
                sets.push(g);
                parts.push(None);
            }
        }
    }
    (sets, parts)
}

/// The pose or orientation part of a goal kind.
fn per_part(kind: SetGoal) -> GoalKind {
    match kind {
        SetGoal::Pose | SetGoal::IdentifyPose => GoalKind::Pose,
        _ => GoalKind::Orientation,
    }
}

/// One part's goal sets over its own poses.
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
