//! The tray model's probabilities (the paper's section 7), from the
//! physics: a tilt's servo error uniform within `TILT_SLACK` of its
//! azimuth, so an outcome weighs the measure of the azimuths in that
//! window leading to it; a beam's distance uniform over its interval.
//!
//! Measures are exact: the window is cut at the tilt classes' boundaries
//! (the critical azimuths), within each of which every pose has one
//! outcome. Two things the model does not know are taken as uniform and
//! said so in `Odds::defaults`: where a part resting mid-wall lies along
//! it (a crossing that may land on either wall ahead; a beam across such
//! a part), and which start pose the part is in.

use super::mechanics::{Confusion, Pose, Tray};
use super::Beam;
use crate::explicit::Odds;

/// A tilt's outcome from one pose: the poses it may end in (indexes), or
/// why the model cannot tell.
pub type Outcome = Result<Vec<usize>, Confusion>;

/// The classes a window of `slack` each side of class `k`'s midpoint
/// meets, each with the stretch of azimuths (radians, not wrapped) it
/// has in the window, `k` first, then walking up and down the circle. The model's
/// widening takes its outcomes from exactly these classes, so a measure
/// is never given to an outcome the widened effect lacks.
pub fn window(classes: &[(f64, f64)], k: usize, slack: f64) -> Vec<(usize, (f64, f64))> {
    let m = classes.len();
    let (mid, half) = (classes[k].0, classes[k].1 / 2.0);
    let mut near = vec![(k, (mid - half.min(slack), mid + half.min(slack)))];
    for dir in [1isize, -1] {
        let mut reach = half;
        let mut j = k;
        while reach < slack && near.len() < m {
            j = (j as isize + dir).rem_euclid(m as isize) as usize;
            let far = (reach + classes[j].1).min(slack);
            let d = dir as f64;
            let (a, b) = (mid + d * reach, mid + d * far);
            near.push((j, (a.min(b), a.max(b))));
            reach += classes[j].1;
        }
    }
    near
}

/// What the tilts' odds needed, for the defaults.
#[derive(Default)]
struct Tally {
    /// (action, state) pairs where one azimuth leaves several outcomes,
    /// weighed by the share of places along a wall, or not.
    crossed: usize,
    split: usize,
    /// Listed outcomes (or readings) no azimuth (or distance) gives.
    zero: usize,
    /// (beam, pose) pairs where the beam's reading depends on where
    /// along a wall the part lies.
    unplaced: usize,
}

/// The probabilities of the tilt of class `class` from state `x` over its
/// widened outcomes `effect` (sorted): each class in the window gives its
/// measure to its exact outcomes; where there are several (a crossing
/// from an unknown place along a wall), by the share of the places that
/// lead to each, or, where that cannot be had, evenly.
fn tilt_row(
    i: &Inputs<'_>,
    class: usize,
    x: usize,
    effect: &[usize],
    tally: &mut Tally,
) -> Vec<f64> {
    let mut p = vec![0.0; effect.len()];
    if effect.is_empty() {
        return p;
    }
    let near = window(i.classes, class, i.slack);
    let (mut split, mut crossed) = (false, false);
    let mut shares = Vec::new();
    for (j, stretch) in near {
        // The widened row is confusing, so empty, if any of these is.
        let Ok(to) = &i.exact[j][x] else { continue };
        let m = stretch.1 - stretch.0;
        shares.clear();
        if to.len() > 1 && cross::measure(i.tray, i.poses, x, stretch, &mut shares) {
            for (y, v) in &shares {
                if let Ok(k) = effect.binary_search(y) {
                    p[k] += v;
                }
            }
            crossed = true;
            continue;
        }
        split |= to.len() > 1 && m > 0.0;
        for y in to {
            if let Ok(k) = effect.binary_search(y) {
                p[k] += m / to.len() as f64;
            }
        }
    }
    // Over the window's whole measure (2 slack, bar rounding), so that a
    // single outcome is exactly certain.
    let total: f64 = p.iter().sum();
    if total > 0.0 {
        p.iter_mut().for_each(|v| *v /= total);
    }
    tally.split += usize::from(split);
    tally.crossed += usize::from(crossed);
    tally.zero += p.iter().filter(|v| **v == 0.0).count();
    p
}

/// Beam `b`'s probabilities in pose `p` over `readings` (as
/// the model lists them): broken is the fraction of the beam's distance
/// interval the part's extent covers.
fn beam_row(tray: &Tray, b: &Beam, p: &Pose, readings: &[usize], tally: &mut Tally) -> Vec<f64> {
    if readings.len() == 1 {
        return vec![1.0];
    }
    let broken = match tray.extent(*p, b.wall) {
        None => {
            tally.unplaced += 1;
            tray.loose_extent(*p, b.wall)
                .map_or(0.5, |(depth, room)| loose_broken(b, depth, room))
        }
        Some((near, far)) => {
            let cover = (far.min(b.far) - near.max(b.near)).max(0.0);
            if b.far > b.near {
                (cover / (b.far - b.near)).min(1.0)
            } else {
                // A beam at one distance: broken or not.
                f64::from(u8::from(near <= b.near && b.near <= far))
            }
        }
    };
    let p: Vec<f64> = readings
        .iter()
        .map(|r| if *r == 0 { broken } else { 1.0 - broken })
        .collect();
    tally.zero += p.iter().filter(|v| **v == 0.0).count();
    p
}

/// Beam `b`'s probabilities in each state (`poses`, each of the part
/// `member_of` says, whose mechanics `trays` holds) over its `readings`.
pub fn beam_rows(
    trays: &[&Tray],
    member_of: &[usize],
    b: &Beam,
    poses: &[Pose],
    readings: &[Vec<usize>],
) -> Vec<Vec<f64>> {
    let mut tally = Tally::default();
    poses
        .iter()
        .zip(member_of)
        .zip(readings)
        .map(|((p, v), r)| beam_row(trays[*v], b, p, r, &mut tally))
        .collect()
}

/// The chance that beam `b` is broken by a part of `depth` whose near
/// side lies uniformly in `[0, room]` (its place along its wall unknown),
/// the beam's distance uniform over its interval: the mean over distances
/// `d` of the share of places covering `d`, piecewise linear in `d`, so
/// the trapezoid rule between its breakpoints is exact.
fn loose_broken(b: &Beam, depth: f64, room: f64) -> f64 {
    let cover = |d: f64| {
        if room > 0.0 {
            ((d.min(room) - (d - depth).max(0.0)) / room).clamp(0.0, 1.0)
        } else {
            f64::from(u8::from((0.0..=depth).contains(&d)))
        }
    };
    if b.far <= b.near {
        return cover(b.near);
    }
    let mut at: Vec<f64> = [b.near, b.far, 0.0, room, depth, room + depth]
        .into_iter()
        .filter(|d| (b.near..=b.far).contains(d))
        .collect();
    at.sort_by(f64::total_cmp);
    let area: f64 = at
        .windows(2)
        .map(|s| (s[1] - s[0]) * (cover(s[0]) + cover(s[1])) / 2.0)
        .sum();
    (area / (b.far - b.near)).clamp(0.0, 1.0)
}

/// What [`odds`] reads from the model being built.
pub struct Inputs<'a> {
    pub tray: &'a Tray,
    pub poses: &'a [Pose],
    pub starts: usize,
    pub classes: &'a [(f64, f64)],
    pub exact: &'a [Vec<Outcome>],
    /// How far a tilt may be off (radians), each way.
    pub slack: f64,
    /// The classes kept as actions, and each one's widened effect rows.
    pub kept: &'a [usize],
    pub effects: &'a [Vec<Vec<usize>>],
    /// The beams planned with (none without sensing), and each one's
    /// readings in each pose.
    pub beams: &'a [Beam],
    pub readings: &'a [Vec<Vec<usize>>],
}

/// The model's odds, every list in the order of the effect and reading
/// lists it weighs, and the assumptions made, in words.
pub fn odds(i: &Inputs<'_>) -> Odds {
    let mut tally = Tally::default();
    let actions = i
        .kept
        .iter()
        .zip(i.effects)
        .map(|(class, rows)| {
            rows.iter()
                .enumerate()
                .map(|(x, effect)| tilt_row(i, *class, x, effect, &mut tally))
                .collect()
        })
        .collect();
    let sensors = i
        .beams
        .iter()
        .zip(i.readings)
        .map(|(b, rs)| {
            i.poses
                .iter()
                .zip(rs)
                .map(|(p, r)| beam_row(i.tray, b, p, r, &mut tally))
                .collect()
        })
        .collect();
    let mut defaults = vec![
        format!(
            "start poses: uniform over the {} stable poses on the listed walls",
            i.starts
        ),
        format!(
            "tilts: the servo's error uniform within {}° of the azimuth; an outcome's probability is the measure of the azimuths there that lead to it",
            i.slack.to_degrees()
        ),
    ];
    if i.beams.iter().any(|b| b.far > b.near) {
        defaults.push("beams: the beam's distance uniform over its interval".into());
    }
    if tally.crossed > 0 {
        defaults.push(format!(
            "a part crossing the tray from an unknown place along a wall: the place uniform over where the part fits, each wall ahead weighed by the share of places from which it is reached first ({} tilt and pose pairs)",
            tally.crossed
        ));
    }
    if tally.split > 0 {
        defaults.push(format!(
            "where one azimuth has several outcomes the shares of the places along a wall do not settle: uniform over them ({} tilt and pose pairs)",
            tally.split
        ));
    }
    if tally.unplaced > 0 {
        defaults.push(format!(
            "a beam across a part of unknown place along a perpendicular wall: the place uniform over where the part fits ({} beam and pose pairs)",
            tally.unplaced
        ));
    }
    if tally.zero > 0 {
        defaults.push(format!(
            "{} listed outcomes or readings have probability 0: the worst-case model keeps them, but no place along the wall reaches that wall first, or only a beam's end gives that reading",
            tally.zero
        ));
    }
    Odds {
        prior: Vec::new(),
        actions,
        sensors,
        defaults,
    }
}

mod cross;
#[cfg(test)]
mod tests;

#[cfg(test)]
mod objectives;
