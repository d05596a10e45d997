//! The diameter function `D(φ)`: the hull's width between jaws closing
//! along `u(φ)`, piece by piece (see [`super::mechanics`] for the model).
//! Between consecutive edge-normal directions the two vertices touching the
//! jaws are fixed, so `D(φ) = l·cos(φ − φ₀)` on each piece; the pieces are
//! found by rotating calipers, in time linear in the hull.

use super::arcs::{self, Arcs, CircleArc, TICKS};
use crate::part::geometry::Vec2;
use std::f64::consts::PI;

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
    pub fn arc(&self, a: f64, b: f64) -> CircleArc {
        let scale = TICKS as f64 / self.period;
        let s = (a * scale).floor();
        let e = (b * scale).ceil();
        if e - s >= TICKS as f64 - 1.0 {
            return CircleArc::FULL;
        }
        CircleArc {
            start: (s.rem_euclid(TICKS as f64)) as u32 & arcs::MASK,
            len: (e - s) as u32,
        }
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
