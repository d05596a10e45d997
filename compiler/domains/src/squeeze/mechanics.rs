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
//! One addition to the rigid model: a minimum whose basin wall rises by less
//! than [`SHALLOW`] of the part's largest width may be passed by a real,
//! slightly compliant part, so both the minimum and the stop beyond the wall
//! are outcomes. Without this, rapier2d (whose contacts penetrate by about
//! 0.1 mm) disagreed on about 1% of random squeezes, all at such minima.

use super::arcs::{self, Arcs, CircleArc, TICKS};
pub use super::diameter::{period, width, wrap, Diameter, Piece};

/// A basin wall lower than this fraction of the largest width counts as
/// shallow (see [`SqueezeFn`]); 0.1% is 0.05 mm on a 50 mm part.
pub const SHALLOW: f64 = 1e-3;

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
    /// Where a part flowing left (right) may also end: past a shallow
    /// minimum at the gap's end.
    pub left_more: Option<u32>,
    pub right_more: Option<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Left,
    Right,
    /// Left below the tick, right above it, both at it (an unstable maximum).
    Split(u32),
}

impl SqueezeFn {
    pub fn new(d: &Diameter, friction: f64) -> SqueezeFn {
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
                })
            })
            .collect();
        let stop_starts = stops.iter().map(|s| s.start).collect();
        let mut gap_order: Vec<usize> = (0..gaps.len()).collect();
        gap_order.sort_by_key(|k| gaps[*k].arc.start);
        let gap_starts = gap_order.iter().map(|k| gaps[*k].arc.start).collect();
        let mut f = SqueezeFn {
            stops,
            gaps,
            stop_starts,
            gap_starts,
            gap_order,
        };
        f.mark_shallow(d);
        f
    }

    /// A minimum whose basin wall on one side rises by less than
    /// [`SHALLOW`] of the largest width may be passed over by a real part
    /// (compliance, overshoot); parts arriving from the other side may then
    /// end at the next stop beyond the wall, so both outcomes are kept.
    fn mark_shallow(&mut self, d: &Diameter) {
        let m = self.gaps.len();
        if m < 2 {
            return;
        }
        let shallow = SHALLOW * d.range().1;
        let at = |t: u32| d.at(d.radians(t));
        for i in 0..m {
            let (g, h) = (self.gaps[i], self.gaps[(i + 1) % m]);
            if g.right != h.left {
                continue;
            }
            let bottom = at(g.right);
            let right_wall = match h.flow {
                Flow::Split(x) => Some(x),
                Flow::Left => Some(h.right),
                Flow::Right => None,
            };
            if right_wall.is_some_and(|w| at(w) - bottom < shallow) {
                self.gaps[i].right_more = Some(h.right);
            }
            let left_wall = match g.flow {
                Flow::Split(x) => Some(x),
                Flow::Right => Some(g.left),
                Flow::Left => None,
            };
            if left_wall.is_some_and(|w| at(w) - bottom < shallow) {
                self.gaps[(i + 1) % m].left_more = Some(g.left);
            }
        }
    }

    /// Where a squeeze at jaw angle `alpha` (ticks) takes the orientations
    /// `x`: `θ → α − s(α − θ)`. Each arc visits only the stops and gaps it
    /// may meet, found by binary search.
    pub fn apply(&self, x: &Arcs, alpha: u32) -> Arcs {
        self.apply_visiting(x, alpha, false)
    }

    /// As [`SqueezeFn::apply`]; with `all`, every arc visits every stop
    /// and gap (the reference the search is tested against).
    fn apply_visiting(&self, x: &Arcs, alpha: u32, all: bool) -> Arcs {
        let mut out = Vec::new();
        let (mut near_stops, mut near_gaps) = (Vec::new(), Vec::new());
        for a in x.arcs() {
            let phi = if a.is_full() {
                CircleArc::FULL
            } else {
                CircleArc {
                    start: arcs::sub(alpha, a.end()),
                    len: a.len,
                }
            };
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
                arcs::meeting(&self.stop_starts, phi, &mut near_stops);
                arcs::meeting(&self.gap_starts, phi, &mut near_gaps);
                for k in near_gaps.iter_mut() {
                    *k = self.gap_order[*k];
                }
            }
            for s in near_stops.iter().map(|k| &self.stops[*k]) {
                out.extend(phi.intersect(*s).into_iter().flatten().map(back));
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
                if left.is_some_and(|l| phi.intersect(l)[0].is_some()) {
                    for t in std::iter::once(g.left).chain(g.left_more) {
                        out.push(CircleArc::point(arcs::sub(alpha, t)));
                    }
                }
                if right.is_some_and(|r| phi.intersect(r)[0].is_some()) {
                    for t in std::iter::once(g.right).chain(g.right_more) {
                        out.push(CircleArc::point(arcs::sub(alpha, t)));
                    }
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
            let f = SqueezeFn::new(&d, [0.0, 0.03, 0.1, 0.3][case % 4]);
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
