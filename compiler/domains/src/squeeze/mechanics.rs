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

use super::arcs::{self, Arc, Arcs, TICKS};
use crate::part::geometry::Vec2;
use std::f64::consts::PI;

/// A basin wall lower than this fraction of the largest width counts as
/// shallow (see [`SqueezeFn`]); 0.1% is 0.05 mm on a 50 mm part.
pub const SHALLOW: f64 = 1e-3;

/// One smooth piece of the diameter function, `D = length·cos(φ − chord)`.
#[derive(Clone, Copy, Debug)]
pub struct Piece {
    /// Start and end in radians; `start` in `[0, P)`, `end > start`.
    pub start: f64,
    pub end: f64,
    pub length: f64,
    /// Chord direction, within π/2 of every φ in the piece.
    pub chord: f64,
}

impl Piece {
    pub fn width(&self, phi: f64) -> f64 {
        self.length * (phi - self.chord).cos()
    }
    /// `dD/dφ`.
    pub fn slope(&self, phi: f64) -> f64 {
        -self.length * (phi - self.chord).sin()
    }
}

/// `x` reduced to `[0, p)`.
pub fn wrap(x: f64, p: f64) -> f64 {
    let r = x.rem_euclid(p);
    if r >= p {
        0.0
    } else {
        r
    }
}

/// The diameter function of a convex hull on the circle of period `period`.
#[derive(Clone, Debug)]
pub struct Diameter {
    pub period: f64,
    pub pieces: Vec<Piece>,
    hull: Vec<Vec2>,
}

/// The hull's width along `u(φ)`, straight from the vertices.
pub fn width(hull: &[Vec2], phi: f64) -> f64 {
    let u = Vec2::new(phi.cos(), phi.sin());
    let (lo, hi) = hull.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
        let d = v.dot(&u);
        (lo.min(d), hi.max(d))
    });
    hi - lo
}

impl Diameter {
    /// `hull`: convex, counter-clockwise, no collinear vertices (as
    /// [`crate::part::geometry::convex_hull`] gives it).
    pub fn new(hull: &[Vec2], period: f64) -> Diameter {
        let n = hull.len();
        let mut breaks: Vec<f64> = (0..n)
            .map(|i| {
                let e = hull[(i + 1) % n] - hull[i];
                wrap(f64::atan2(-e.x, e.y), period)
            })
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        if breaks.len() > 1 && (breaks[0] + period - breaks[breaks.len() - 1]) < 1e-12 {
            breaks.pop();
        }
        let m = breaks.len();
        // Rotating calipers: as the direction turns counter-clockwise, the
        // vertices farthest along it and against it move forward round the
        // (counter-clockwise) hull, so each piece costs amortised O(1).
        let farthest = |u: Vec2, from: usize| {
            let mut k = from;
            for _ in 0..n {
                let next = (k + 1) % n;
                if hull[next].dot(&u) > hull[k].dot(&u) {
                    k = next;
                } else {
                    break;
                }
            }
            k
        };
        let scan = |u: Vec2| {
            (0..n)
                .max_by(|a, b| hull[*a].dot(&u).total_cmp(&hull[*b].dot(&u)))
                .unwrap_or(0)
        };
        let (mut hi, mut lo) = (None, None);
        let pieces = (0..m)
            .map(|i| {
                let start = breaks[i];
                let end = if i + 1 < m {
                    breaks[i + 1]
                } else {
                    breaks[0] + period
                };
                let mid = (start + end) / 2.0;
                let u = Vec2::new(mid.cos(), mid.sin());
                let h = farthest(u, hi.unwrap_or_else(|| scan(u)));
                let l = farthest(-u, lo.unwrap_or_else(|| scan(-u)));
                (hi, lo) = (Some(h), Some(l));
                let c = hull.get(h).copied().unwrap_or_default()
                    - hull.get(l).copied().unwrap_or_default();
                let raw = c.y.atan2(c.x);
                let chord = mid + (raw - mid + PI).rem_euclid(2.0 * PI) - PI;
                Piece {
                    start,
                    end,
                    length: c.norm(),
                    chord,
                }
            })
            .collect();
        Diameter {
            period,
            pieces,
            hull: hull.to_vec(),
        }
    }

    /// The piece containing `phi` (reduced to the period).
    pub fn piece(&self, phi: f64) -> &Piece {
        let x = wrap(phi, self.period);
        let i = self.pieces.partition_point(|p| p.start <= x);
        if i == 0 {
            self.pieces.last().unwrap_or(&self.pieces[0])
        } else {
            &self.pieces[i - 1]
        }
    }

    /// `D(φ)`, from the piece (agrees with [`width`]).
    pub fn at(&self, phi: f64) -> f64 {
        let p = self.piece(phi);
        let x = wrap(phi, self.period);
        let x = if x < p.start { x + self.period } else { x };
        p.width(x)
    }

    pub fn hull(&self) -> &[Vec2] {
        &self.hull
    }

    /// The breakpoints where `D` has a local minimum, in radians.
    pub fn minima(&self) -> Vec<f64> {
        let m = self.pieces.len();
        (0..m)
            .filter(|&i| {
                let (prev, here) = (&self.pieces[(i + m - 1) % m], &self.pieces[i]);
                prev.slope(prev.end) < 0.0 && here.slope(here.start) > 0.0
            })
            .map(|i| self.pieces[i].start)
            .collect()
    }

    /// Smallest and largest width.
    pub fn range(&self) -> (f64, f64) {
        let mut lo = f64::MAX;
        let mut hi = f64::MIN;
        for p in &self.pieces {
            for x in [p.start, p.end] {
                lo = lo.min(p.width(x));
                hi = hi.max(p.width(x));
            }
            if p.chord > p.start && p.chord < p.end {
                hi = hi.max(p.length);
            }
        }
        (lo, hi)
    }

    /// The jaw angles `φ` (as arcs of ticks, rounded outwards) at which the
    /// width lies in `[lo, hi]`.
    pub fn preimage(&self, lo: f64, hi: f64) -> Arcs {
        let mut out = Vec::new();
        for p in &self.pieces {
            // u = φ − chord; width in [lo, hi] iff acos(hi/l) <= |u| <= acos(lo/l).
            let outer = if lo <= 0.0 {
                PI / 2.0
            } else if lo > p.length {
                continue;
            } else {
                (lo / p.length).acos()
            };
            let inner = if hi >= p.length {
                0.0
            } else if hi <= 0.0 {
                continue;
            } else {
                (hi / p.length).acos()
            };
            for (a, b) in [
                (p.chord - outer, p.chord - inner),
                (p.chord + inner, p.chord + outer),
            ] {
                let (a, b) = (a.max(p.start), b.min(p.end));
                if a <= b {
                    out.push(self.arc(a, b));
                }
            }
        }
        Arcs::new(out)
    }

    /// Radians to ticks (nearest).
    pub fn tick(&self, phi: f64) -> u32 {
        ((wrap(phi, self.period) / self.period * TICKS as f64).round() as u64 % TICKS as u64) as u32
    }

    /// Ticks to degrees in `[0, P)`.
    pub fn degrees_of(&self, t: u32) -> f64 {
        self.radians(t).to_degrees()
    }

    /// Ticks to radians in `[0, P)`.
    pub fn radians(&self, t: u32) -> f64 {
        (t & arcs::MASK) as f64 / TICKS as f64 * self.period
    }

    /// The closed arc `[a, b]` (radians, `a <= b`) in ticks, rounded outwards.
    pub fn arc(&self, a: f64, b: f64) -> Arc {
        let scale = TICKS as f64 / self.period;
        let s = (a * scale).floor();
        let e = (b * scale).ceil();
        if e - s >= TICKS as f64 - 1.0 {
            return Arc::FULL;
        }
        Arc {
            start: (s.rem_euclid(TICKS as f64)) as u32 & arcs::MASK,
            len: (e - s) as u32,
        }
    }
}

/// The squeeze function on the circle of ticks.
#[derive(Clone, Debug)]
pub struct SqueezeFn {
    /// Cocked arcs and minima, sorted and disjoint.
    pub stops: Vec<Arc>,
    /// `gaps[k]` lies between `stops[k]` and the next stop.
    pub gaps: Vec<Gap>,
}

/// An open gap between two stops, as closed ticks.
#[derive(Clone, Copy, Debug)]
pub struct Gap {
    pub arc: Arc,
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
        let mut stops: Vec<Arc> = d.minima().iter().map(|m| Arc::point(d.tick(*m))).collect();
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
        let gaps = (0..n)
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
                let arc = Arc {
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
        let mut f = SqueezeFn { stops, gaps };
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
    /// `x`: `θ → α − s(α − θ)`.
    pub fn apply(&self, x: &Arcs, alpha: u32) -> Arcs {
        let mut out = Vec::new();
        for a in x.arcs() {
            let phi = if a.is_full() {
                Arc::FULL
            } else {
                Arc {
                    start: arcs::sub(alpha, a.end()),
                    len: a.len,
                }
            };
            let back = |i: Arc| Arc {
                start: arcs::sub(alpha, i.end()),
                len: i.len,
            };
            for s in &self.stops {
                out.extend(phi.intersect(*s).into_iter().flatten().map(back));
            }
            for g in &self.gaps {
                let (left, right): (Option<Arc>, Option<Arc>) = match g.flow {
                    Flow::Left => (Some(g.arc), None),
                    Flow::Right => (None, Some(g.arc)),
                    Flow::Split(m) => {
                        let l = arcs::sub(m, g.arc.start);
                        (
                            Some(Arc {
                                start: g.arc.start,
                                len: l,
                            }),
                            Some(Arc {
                                start: m,
                                len: g.arc.len - l,
                            }),
                        )
                    }
                };
                if left.is_some_and(|l| phi.intersect(l)[0].is_some()) {
                    for t in std::iter::once(g.left).chain(g.left_more) {
                        out.push(Arc::point(arcs::sub(alpha, t)));
                    }
                }
                if right.is_some_and(|r| phi.intersect(r)[0].is_some()) {
                    for t in std::iter::once(g.right).chain(g.right_more) {
                        out.push(Arc::point(arcs::sub(alpha, t)));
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
fn flow(d: &Diameter, gap: Arc, cone: f64, maxima: &[u32]) -> Flow {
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

/// Period of the state circle for a part with `k`-fold symmetry.
pub fn period(symmetry: usize) -> f64 {
    let k = symmetry.max(1) as f64;
    if symmetry.is_multiple_of(2) {
        2.0 * PI / k
    } else {
        PI / k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::geometry::{convex_hull, random_polygon};
    use rand::{Rng, SeedableRng};

    /// The calipers' pieces against the hull's width straight from its
    /// vertices, on random hulls of 3 to 300 vertices and on regular
    /// polygons (whose period is shorter).
    #[test]
    fn the_diameter_function_agrees_with_the_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for case in 0..320 {
            let (hull, period) = if case < 300 {
                (convex_hull(&random_polygon(3 + case, 40.0, &mut rng)), PI)
            } else {
                let k = case - 297;
                let turn = rng.random_range(0.0..1.0);
                let regular: Vec<Vec2> = (0..k)
                    .map(|i| {
                        let a = turn + std::f64::consts::TAU * i as f64 / k as f64;
                        Vec2::new(30.0 * a.cos(), 30.0 * a.sin())
                    })
                    .collect();
                (convex_hull(&regular), period(k))
            };
            let d = Diameter::new(&hull, period);
            for _ in 0..200 {
                let phi = rng.random_range(0.0..period);
                let (fast, slow) = (d.at(phi), width(&hull, phi));
                assert!(
                    (fast - slow).abs() < 1e-9,
                    "case {case} φ {phi}: {fast} vs {slow}"
                );
            }
        }
    }
}
