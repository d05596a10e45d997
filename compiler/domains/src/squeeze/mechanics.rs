//! Squeeze mechanics of a polygon between parallel jaws.
//!
//! # Model and assumptions (Brost 1988; Goldberg 1993; the paper, section 5)
//! - The part is a rigid planar polygon in quasi-static motion on a
//!   frictionless support; only its convex hull touches the jaws.
//! - The jaws are infinitely broad, rigid and parallel, and close
//!   symmetrically until further motion would squash the part.
//! - Coulomb friction at the jaws, static equal to dynamic, coefficient `μ`
//!   known exactly; the gripper's angle is exact.
//!
//! # Angles
//! The part's orientation is `θ`, the jaws close along `u(α) = (cos α,
//! sin α)`, and `φ = α − θ` is the jaws' angle in the part's frame. The
//! separation when squeezing is the diameter function `D(φ)`, the hull's
//! width along `u(φ)`. `D` has period π, and also `2π/k` for a part with
//! `k`-fold rotational symmetry, so everything lives on the circle of period
//! `P = π/k` (odd `k`) or `2π/k` (even `k`): a squeeze and a width reading
//! cannot tell `θ` from `θ + P` (Goldberg 1993).
//!
//! # Diameter function
//! Between consecutive edge-normal directions (the breakpoints) the two
//! vertices touching the jaws are fixed, so `D(φ) = l·cos(φ − φ₀)` with `l`
//! the length and `φ₀` the direction of the chord between them. At every
//! breakpoint `D'` jumps upwards, so local minima are breakpoints (an edge
//! flush with a jaw) and local maxima lie inside pieces, at `φ = φ₀`.
//!
//! # Squeeze function
//! At first contact the chord makes the angle `φ − φ₀` with the squeeze
//! direction. If it lies within the friction cone (`|φ − φ₀| ≤ atan μ`) the
//! contact holds and the part stays where it is, "cocked". Otherwise the
//! part turns so that `D` decreases, moving `φ` away from `φ₀`; within a
//! piece it only leaves the cone further, so it can only be caught where it
//! enters a new piece (at a breakpoint inside that piece's cone) or at a
//! local minimum of `D`. The *stops* are the cocked arcs and the minima; a
//! squeeze moves `φ` to the first stop in its descent direction. At μ = 0
//! the cocked arcs shrink to the maxima, which are unstable: there both
//! neighbouring minima are possible outcomes.
//!
//! # Departures from the rigid, exact model ([`Contact`], `[gripper]` keys)
//! - *Shallow walls* (`shallow_mm`): a minimum whose basin wall on one side
//!   rises by less than `shallow_mm` above it does not hold a real, slightly
//!   compliant part against that wall. A part whose rigid outcome is that
//!   minimum may also end at the next stop beyond each such wall, whichever
//!   side it came from. Default: [`SHALLOW`] of the part's largest width.
//!   Without it rapier2d (whose contacts sink about 0.2% of the width) disagreed
//!   on about 1% of random squeezes, all at such minima. The rule depends on
//!   the rigid outcome alone, so the squeeze relation stays monotone and the
//!   interval method stays exact ([`super::interval`]).
//! - *The wrist's error* (`angle_error_deg = E`): a squeeze lands anywhere
//!   within ±E of its command, independently each time. Sets are kept in
//!   the frame of the jaws as they actually were at the last squeeze,
//!   where a part that slid to a stop lies exactly at it. Seen from there
//!   the next squeeze is off by up to ±2E (the last error and its own), so
//!   the squeeze function is tested [`SqueezeFn::window`] = 2E either side
//!   of an orientation, and every outcome of the window is an outcome
//!   ([`SqueezeFn::apply`]): a slid part at its stop, a cocked one where
//!   the window put it.

use super::arcs::{self, Arcs, CircleArc, TICKS};
pub use super::diameter::{period, width, wrap, Diameter, Piece};

/// The default shallow depth as a share of the part's largest width
/// (`[gripper] shallow_mm`, see the module doc); 0.1% is 0.05 mm on a 50 mm
/// part.
pub const SHALLOW: f64 = 1e-3;

/// The default wrist error (degrees, `[gripper] angle_error_deg`): an
/// exact wrist, as before the key existed. A typical servo wrist is
/// [`TYPICAL_ANGLE_ERROR_DEG`]; the default stays 0 while the stochastic
/// objectives, which assume an exact wrist, would refuse every task.
pub const DEFAULT_ANGLE_ERROR_DEG: f64 = 0.0;

/// One count of a 4,096-count servo encoder (0.088°, the Dynamixel X
/// series' resolution), rounded up.
pub const TYPICAL_ANGLE_ERROR_DEG: f64 = 0.1;

/// How the gripper departs from the rigid, exact model (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Walls lower than this (mm) do not hold the part; `None`: [`SHALLOW`]
    /// of the largest width.
    pub shallow_mm: Option<f64>,
    /// The wrist's error, radians: each squeeze lands within ± this.
    pub angle_error: f64,
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            shallow_mm: None,
            angle_error: DEFAULT_ANGLE_ERROR_DEG.to_radians(),
        }
    }
}

impl Contact {
    /// The rigid model with an exact wrist (Goldberg's ideal mechanics).
    pub const RIGID: Contact = Contact {
        shallow_mm: Some(0.0),
        angle_error: 0.0,
    };

    /// The default shallow rule with an exact wrist (several-part tasks).
    pub const EXACT_WRIST: Contact = Contact {
        shallow_mm: None,
        angle_error: 0.0,
    };

    /// The shallow depth for a part whose largest width is `widest` (mm).
    pub fn shallow(&self, widest: f64) -> f64 {
        self.shallow_mm.unwrap_or(SHALLOW * widest)
    }

    /// As `self` with an exact wrist.
    pub fn exact_wrist(self) -> Contact {
        Contact {
            angle_error: 0.0,
            ..self
        }
    }
}

/// The squeeze function on the circle of ticks.
#[derive(Clone, Debug)]
pub struct SqueezeFn {
    /// Cocked arcs and minima, sorted and disjoint.
    pub stops: Vec<CircleArc>,
    /// The open gaps between consecutive stops, in the stops' order.
    pub gaps: Vec<Gap>,
    /// The stops' starts, and the gaps' starts sorted with their indexes:
    /// for finding what an arc meets by binary search.
    stop_starts: Vec<u32>,
    gap_starts: Vec<u32>,
    gap_order: Vec<usize>,
    /// Ticks either side of an orientation at which the squeeze is tested
    /// (module doc).
    pub window: u32,
    /// For each stop, where a part it holds may also end beyond its
    /// shallow walls: (the stop below, the stop above).
    pub beyond: Vec<(Option<u32>, Option<u32>)>,
}

/// An open gap between two stops, as closed ticks.
#[derive(Clone, Copy, Debug)]
pub struct Gap {
    pub arc: CircleArc,
    /// Where the gap's part turns left and where right.
    pub flow: Flow,
    /// End of the stop before the gap and start of the one after it.
    pub left: u32,
    pub right: u32,
    /// Where a part flowing left (right) may also end: past the far wall
    /// of the stop it reaches, when that wall is shallow.
    pub left_more: Option<u32>,
    pub right_more: Option<u32>,
    /// Whether a part flowing left (right) may also end back at the stop
    /// on the gap's other side: the near wall of the stop it reaches (this
    /// gap's own) is shallow seen from that stop.
    pub left_back: bool,
    pub right_back: bool,
}

impl SqueezeFn {
    /// Where a part held at stop `k` (a minimum) may end: there, and past
    /// its shallow walls (`(tick, upwards)`).
    pub fn held_targets(&self, k: usize) -> impl Iterator<Item = (u32, bool)> + '_ {
        let (down, up) = self.beyond.get(k).copied().unwrap_or((None, None));
        let here = self.stops.get(k).map(|s| (s.start, true));
        here.into_iter()
            .chain(down.map(|t| (t, false)))
            .chain(up.map(|t| (t, true)))
    }
}

impl Gap {
    /// Where a part flowing left may end: down to `left` and beyond, and
    /// up to `right` (`(tick, upwards)`).
    pub fn left_targets(&self) -> impl Iterator<Item = (u32, bool)> + '_ {
        std::iter::once((self.left, false))
            .chain(self.left_more.map(|t| (t, false)))
            .chain(self.left_back.then_some((self.right, true)))
    }

    /// Where a part flowing right may end (as [`Gap::left_targets`]).
    pub fn right_targets(&self) -> impl Iterator<Item = (u32, bool)> + '_ {
        std::iter::once((self.right, true))
            .chain(self.right_more.map(|t| (t, true)))
            .chain(self.right_back.then_some((self.left, false)))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Left,
    Right,
    /// Left below the tick, right above it, both at it (an unstable maximum).
    Split(u32),
}

impl SqueezeFn {
    pub fn new(d: &Diameter, friction: f64, contact: &Contact) -> SqueezeFn {
        let cone = friction.max(0.0).atan();
        let mut stops: Vec<CircleArc> = d
            .minima()
            .iter()
            .map(|m| CircleArc::point(d.tick(*m)))
            .collect();
        if cone > 0.0 {
            for p in &d.pieces {
                let (a, b) = ((p.chord - cone).max(p.start), (p.chord + cone).min(p.end));
                if a <= b {
                    stops.push(d.arc(a, b));
                }
            }
        }
        let stops = Arcs::new(stops).arcs().to_vec();
        let n = stops.len();
        let mut maxima: Vec<u32> = d
            .pieces
            .iter()
            .filter(|p| p.chord > p.start && p.chord < p.end)
            .map(|p| d.tick(p.chord))
            .collect();
        maxima.sort_unstable();
        let gaps: Vec<Gap> = (0..n)
            .filter_map(|k| {
                let (here, next) = (stops[k], stops[(k + 1) % n]);
                let gap_len = if n == 1 {
                    TICKS - here.len
                } else {
                    arcs::sub(next.start, here.end())
                };
                if here.is_full() || gap_len < 2 {
                    return None;
                }
                let arc = CircleArc {
                    start: arcs::add(here.end(), 1),
                    len: gap_len - 2,
                };
                Some(Gap {
                    arc,
                    flow: flow(d, arc, cone, &maxima),
                    left: here.end(),
                    right: next.start,
                    left_more: None,
                    right_more: None,
                    left_back: false,
                    right_back: false,
                })
            })
            .collect();
        let stop_starts = stops.iter().map(|s| s.start).collect();
        let mut gap_order: Vec<usize> = (0..gaps.len()).collect();
        gap_order.sort_by_key(|k| gaps[*k].arc.start);
        let gap_starts = gap_order.iter().map(|k| gaps[*k].arc.start).collect();
        let e = contact.angle_error.max(0.0) / d.period * f64::from(TICKS);
        let e = e.ceil().min(f64::from(TICKS / 8)) as u32;
        let window = 2 * e;
        let mut f = SqueezeFn {
            stops,
            gaps,
            stop_starts,
            gap_starts,
            gap_order,
            window,
            beyond: vec![(None, None); n],
        };
        f.mark_shallow(d, contact.shallow(d.range().1));
        f
    }

    /// A minimum (a point stop between two gaps) whose wall on one side
    /// rises by less than `shallow` (mm) above it does not hold the part
    /// against that wall: every gap flowing into it may also end beyond
    /// that wall (module doc).
    fn mark_shallow(&mut self, d: &Diameter, shallow: f64) {
        let m = self.gaps.len();
        if m < 2 || shallow <= 0.0 {
            return;
        }
        let at = |t: u32| d.at(d.radians(t));
        for i in 0..m {
            let j = (i + 1) % m;
            let (g, h) = (self.gaps[i], self.gaps[j]);
            if g.right != h.left {
                continue;
            }
            let bottom = at(g.right);
            let right_wall = match h.flow {
                Flow::Split(x) => Some(x),
                Flow::Left => Some(h.right),
                Flow::Right => None,
            };
            let left_wall = match g.flow {
                Flow::Split(x) => Some(x),
                Flow::Right => Some(g.left),
                Flow::Left => None,
            };
            let low = |w: Option<u32>| w.is_some_and(|w| at(w) - bottom < shallow);
            let k = self.stop_starts.partition_point(|s| *s < g.right);
            if let Some(b) = self.beyond.get_mut(k) {
                *b = (
                    low(left_wall).then_some(g.left),
                    low(right_wall).then_some(h.right),
                );
            }
            if low(right_wall) {
                // Beyond the right wall: h's right stop.
                self.gaps[i].right_more = Some(h.right);
                self.gaps[j].left_back = true;
            }
            if low(left_wall) {
                // Beyond the left wall: g's left stop.
                self.gaps[j].left_more = Some(g.left);
                self.gaps[i].right_back = true;
            }
        }
    }

    /// Where a squeeze at jaw angle `alpha` (ticks) takes the orientations
    /// `x`: `θ → α − s(α − θ)`, every angle within [`SqueezeFn::window`]
    /// of `α` included. Each arc visits only the stops and gaps it may
    /// meet, found by binary search.
    pub fn apply(&self, x: &Arcs, alpha: u32) -> Arcs {
        self.apply_visiting(x, alpha, false)
    }

    /// As [`SqueezeFn::apply`]; with `all`, every arc visits every stop
    /// and gap (the reference the search is tested against).
    fn apply_visiting(&self, x: &Arcs, alpha: u32, all: bool) -> Arcs {
        let mut out = Vec::new();
        let (mut near_stops, mut near_gaps) = (Vec::new(), Vec::new());
        let widen = |a: CircleArc, by: u32| {
            if a.is_full() || u64::from(a.len) + 2 * u64::from(by) >= u64::from(arcs::MASK) {
                CircleArc::FULL
            } else {
                CircleArc {
                    start: arcs::sub(a.start, by),
                    len: a.len + 2 * by,
                }
            }
        };
        let slid = |t: u32| CircleArc::point(arcs::sub(alpha, t));
        for a in x.arcs() {
            let phi = if a.is_full() {
                CircleArc::FULL
            } else {
                CircleArc {
                    start: arcs::sub(alpha, a.end()),
                    len: a.len,
                }
            };
            let reach = widen(phi, self.window);
            let back = |i: CircleArc| CircleArc {
                start: arcs::sub(alpha, i.end()),
                len: i.len,
            };
            near_stops.clear();
            near_gaps.clear();
            if all {
                near_stops.extend(0..self.stops.len());
                near_gaps.extend(0..self.gaps.len());
            } else {
                arcs::meeting(&self.stop_starts, reach, &mut near_stops);
                arcs::meeting(&self.gap_starts, reach, &mut near_gaps);
                for k in near_gaps.iter_mut() {
                    *k = self.gap_order[*k];
                }
            }
            for (k, s) in near_stops.iter().map(|k| (*k, &self.stops[*k])) {
                if s.len == 0 {
                    // A minimum holds the part there, or past its shallow
                    // walls.
                    if reach.intersect(*s)[0].is_some() {
                        out.extend(self.held_targets(k).map(|(t, _)| slid(t)));
                    }
                } else {
                    // Cocked: the part stays where the window put it.
                    out.extend(reach.intersect(*s).into_iter().flatten().map(back));
                }
            }
            for g in near_gaps.iter().map(|k| &self.gaps[*k]) {
                let (left, right): (Option<CircleArc>, Option<CircleArc>) = match g.flow {
                    Flow::Left => (Some(g.arc), None),
                    Flow::Right => (None, Some(g.arc)),
                    Flow::Split(m) => {
                        let l = arcs::sub(m, g.arc.start);
                        (
                            Some(CircleArc {
                                start: g.arc.start,
                                len: l,
                            }),
                            Some(CircleArc {
                                start: m,
                                len: g.arc.len - l,
                            }),
                        )
                    }
                };
                if left.is_some_and(|l| reach.intersect(l)[0].is_some()) {
                    out.extend(g.left_targets().map(|(t, _)| slid(t)));
                }
                if right.is_some_and(|r| reach.intersect(r)[0].is_some()) {
                    out.extend(g.right_targets().map(|(t, _)| slid(t)));
                }
            }
        }
        Arcs::new(out)
    }

    /// The boundaries of the function's pieces, in ticks: where the outcome
    /// of a squeeze changes as an orientation crosses them.
    pub fn boundaries(&self) -> Vec<u32> {
        let mut b = Vec::new();
        for s in &self.stops {
            b.push(s.start);
            b.push(arcs::add(s.end(), 1));
        }
        for g in &self.gaps {
            if let Flow::Split(m) = g.flow {
                b.extend([m, arcs::add(m, 1)]);
            }
        }
        if self.window > 0 {
            // The outcome changes where the window's either end crosses.
            b = b
                .iter()
                .flat_map(|t| [arcs::sub(*t, self.window), arcs::add(*t, self.window)])
                .collect();
        }
        b.sort_unstable();
        b.dedup();
        b
    }
}

/// Which way a part in `gap` turns; `maxima`: the ticks of the chord
/// directions inside their pieces, sorted.
fn flow(d: &Diameter, gap: CircleArc, cone: f64, maxima: &[u32]) -> Flow {
    if cone == 0.0 {
        // The maximum inside the gap: the first chord tick from its start.
        let i = maxima.partition_point(|t| *t < gap.start);
        if let Some(&t) = maxima.get(i).or(maxima.first()) {
            if arcs::sub(t, gap.start) <= gap.len {
                return Flow::Split(t);
            }
        }
    }
    let mid = d.radians(arcs::add(gap.start, gap.len / 2));
    let p = d.piece(mid);
    let x = if mid < p.start { mid + d.period } else { mid };
    if p.slope(x) > 0.0 {
        Flow::Left
    } else {
        Flow::Right
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::geometry::{convex_hull, random_polygon};
    use rand::{Rng, SeedableRng};

    /// Squeezes visiting only the stops and gaps an arc may meet against
    /// visiting all of them, with and without friction.
    #[test]
    fn apply_finds_what_each_arc_meets() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for case in 0..200 {
            let hull = convex_hull(&random_polygon(3 + case % 60, 40.0, &mut rng));
            let d = Diameter::new(&hull, std::f64::consts::PI);
            let contact = Contact {
                angle_error: [0.0, 1e-3][case % 2],
                ..Contact::default()
            };
            let f = SqueezeFn::new(&d, [0.0, 0.03, 0.1, 0.3][case % 4], &contact);
            for _ in 0..50 {
                let arcs: Vec<CircleArc> = (0..rng.random_range(1..8))
                    .map(|_| CircleArc {
                        start: rng.random_range(0..TICKS),
                        len: [0, 1 << 10, 1 << 18, 1 << 22][rng.random_range(0..4)],
                    })
                    .collect();
                let x = Arcs::new(arcs);
                let alpha = rng.random_range(0..TICKS);
                assert_eq!(
                    f.apply(&x, alpha),
                    f.apply_visiting(&x, alpha, true),
                    "case {case}"
                );
            }
        }
    }
}
