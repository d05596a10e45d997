//! The tray's bottom with Coulomb friction `μb` (`[tray] bottom_friction`).
//!
//! A tilt of size `θ` gives the part in-plane gravity `g sin θ` and presses
//! it on the bottom with `g cos θ`, so the bottom resists with a force of
//! at most `k = μb / tan θ` in units of the in-plane gravity. The model
//! takes that force as follows; where the bottom could decide an outcome
//! the rules cannot, the outcome is undecided, which plans never use.
//! - `k ≥ 1`: the bottom alone holds the part; nothing moves.
//! - Pressed on a wall, a part slides only where the push along the wall
//!   beyond the wall's friction, `|u·t| - μ u·d`, beats `k`.
//! - Pressed on a wall and not sliding, a part rests where the wall force
//!   with the least friction the bottom leaves it (the line nearest the
//!   wall's normal) meets the contact. Else it tips about a pivot `p`
//!   only where gravity's moment about it beats the bottom's most moment
//!   about `p`, `k r̄ₚ` (`r̄ₚ` the mean distance of the part's area from
//!   `p`), at both ends of the tip (the moment is least at an end); the
//!   wall's force at `p` has no moment about it. Else undecided.
//! - A tip while sliding races the slide (`race`): each tip's drive less
//!   `k r̄ₚ`, the slide slowed by the bottom at its least. A turn in a
//!   corner is undecided.
//! - A part that moves off a wall or across the tray: its in-plane gravity
//!   beats the bottom (`k < 1`), so it arrives as on a frictionless bottom
//!   (quasi-statically; it only arrives later).
//!
//! `k` is known within [`BOTTOM_SLACK`]: every rule above holds for the
//! whole range, or the outcome is undecided.

use super::*;

/// How far (relative) the bottom's friction against the in-plane gravity
/// may be from `μb / tan θ`: a tilt short by half the default backlash
/// (0.225°) raises it by 1.2% at 20° and 2.3% at 10°, and the engine's
/// contacts move within about 0.2° of the analytic threshold (1.8% at
/// 11.3°); 10% leaves room over both.
pub const BOTTOM_SLACK: f64 = 0.1;

impl Tray {
    /// This tray with a bottom of friction `mu` under tilts of size `tilt`
    /// (radians); `mu = 0` leaves it frictionless.
    pub fn with_bottom(mut self, mu: f64, tilt: f64) -> Tray {
        if mu > 0.0 {
            let k = mu / tilt.tan();
            self.bottom = [k * (1.0 - BOTTOM_SLACK), k * (1.0 + BOTTOM_SLACK)];
            self.spread = self
                .hull
                .iter()
                .map(|p| mean_distance(&self.hull.iter().map(|q| q - p).collect::<Vec<_>>()))
                .collect();
        }
        self
    }

    /// The most the bottom may resist, against the in-plane gravity.
    pub fn bottom(&self) -> f64 {
        self.bottom[1]
    }

    /// Where the bottom decides a tilt from any pose: it surely holds the
    /// part (the pose is the outcome), or it may (undecided).
    pub(super) fn held_by_bottom(&self, pose: Pose) -> Option<Outcome> {
        let [lo, hi] = self.bottom;
        if lo >= 1.0 {
            Some(Ok(vec![pose]))
        } else if hi >= 1.0 - EPS {
            Some(Err(Confusion::Undecided))
        } else {
            None
        }
    }

    /// Whether a part pressed on a wall, pushed along it by `excess` beyond
    /// the wall's friction (units of the in-plane gravity), slides.
    pub(super) fn slides(&self, excess: f64) -> Result<bool, Confusion> {
        let [lo, hi] = self.bottom;
        if excess > hi + EPS {
            Ok(true)
        } else if excess < lo - EPS {
            Ok(false)
        } else {
            Err(Confusion::Undecided)
        }
    }

    /// The least friction (per unit of press, signed along the wall's
    /// tangent) the wall must give a part pressed by `press` and pushed
    /// along by `tang` that does not slide: what the bottom, at its least,
    /// does not hold. Its line is the nearest to the wall's normal, so if
    /// it meets the contact the part can rest.
    pub(super) fn least_friction(&self, press: f64, tang: f64) -> f64 {
        (tang.abs() - self.bottom[0]).max(0.0) / press * tang.signum()
    }

    /// Whether every tip of a part that does not slide surely beats the
    /// bottom under `u` (always, on a frictionless bottom): gravity's
    /// moment about the pivot beats the most the bottom can resist with;
    /// the wall's force at the pivot has no moment about it, and a wall
    /// pushing elsewhere only helps the tip.
    pub(super) fn tips_beat_bottom(&self, tips: &[Tip], u: Vec2) -> bool {
        let k = self.bottom[1];
        k == 0.0
            || tips.iter().all(|tip| {
                let resist = k * self.spread[tip.vertex] + EPS * self.size;
                [tip.pivot, tip.pivot_end]
                    .iter()
                    .all(|p| crate::part::geometry::cross(*p, u).abs() > resist)
            })
    }

    /// The azimuths where a bottom rule may change, at both ends of the
    /// bottom's range: a slide's threshold on each wall, and for each of
    /// `pivots` (relative to the centre of mass, its vertex, the wall it
    /// touches) where a tip about it beats the bottom and where the least
    /// friction's line passes it.
    pub(super) fn bottom_critical(&self, pivots: &[(Vec2, usize, Wall)], out: &mut Vec<f64>) {
        if self.bottom[1] == 0.0 {
            return;
        }
        let mu = self.friction;
        for k in self.bottom {
            // |sin a| - μ cos a = k, `a` off the wall's normal.
            let r = k / mu.hypot(1.0);
            if r <= 1.0 {
                let a = mu.atan() + r.asin();
                for w in WALLS {
                    let d = w.out();
                    let base = d.y.atan2(d.x);
                    out.extend([base + a, base - a]);
                }
            }
            for (p, v, w) in pivots {
                let norm = p.norm();
                let r = k * self.spread[*v] / norm.max(EPS);
                if r <= 1.0 {
                    let (phi, s) = (p.y.atan2(p.x), r.asin());
                    out.extend([phi + s, phi - s, phi + PI + s, phi + PI - s]);
                }
                // |u·t| - |slope| u·d = k, on either side of the normal.
                let d = w.out();
                if p.dot(&d) > EPS * self.size {
                    let slope = (p.dot(&w.along()) / p.dot(&d)).abs();
                    let r = k / slope.hypot(1.0);
                    if r <= 1.0 {
                        let a = slope.atan() + r.asin();
                        let base = d.y.atan2(d.x);
                        out.extend([base + a, base - a]);
                    }
                }
            }
        }
    }
}

/// The mean distance from the origin of the area of the convex polygon
/// `v` (containing the origin): over each fan triangle `(0, a, b)`,
/// `|a × b| / 3 · ∫₀¹ |a + s (b − a)| ds`, the integral by Simpson's rule
/// on 64 intervals (the integrand is smooth).
pub fn mean_distance(v: &[Vec2]) -> f64 {
    const N: usize = 64;
    let (mut area, mut moment) = (0.0, 0.0);
    for (a, b) in v.iter().zip(v.iter().cycle().skip(1)) {
        let twice = crate::part::geometry::cross(*a, *b).abs();
        let f = |s: f64| (a + s * (b - a)).norm();
        let h = 1.0 / N as f64;
        let simpson: f64 = (0..=N)
            .map(|i| {
                let w = if i == 0 || i == N {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(i as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        area += twice / 2.0;
        moment += twice / 3.0 * simpson;
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}
