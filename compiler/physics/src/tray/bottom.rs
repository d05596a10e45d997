//! Coulomb friction between the part and the tray's bottom, for the
//! tray's harness ([`super`]).
//!
//! The bottom presses on the part with gravity's normal component
//! `g cos θ` (per unit mass), so friction of up to `μb g cos θ` opposes the
//! part's sliding velocity, and for a spinning part a torque of up to
//! `μb g cos θ r̄` opposes its spin, `r̄` the mean distance of the part's
//! area from its centre of mass (uniform pressure over a uniform part).
//!
//! rapier2d has no such force, so it is applied at the velocity level
//! after each step: the velocity loses up to `μb g cos θ dt` against the
//! motion; where that is all of it, the part sticks and is put back where
//! the step began (else one step's drift would creep on), and likewise
//! for the spin. A part pressed on a wall by a force the wall's friction
//! does not hold thus slides only if the excess beats the bottom too.
//! A sliding part's position lags by at most `μb g cos θ dt²` per step.
//!
//! Simplified: sliding and spinning are resisted independently (a part
//! that both slides and spins feels less of each, which this ignores, so
//! it over-resists combined motion); static and dynamic friction are equal.

use rapier2d::prelude::*;

/// The bottom's friction on one part, in engine units.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bottom {
    /// `μb` times gravity's normal component per unit of the engine's
    /// in-plane gravity scale (radii/s² per (mm/s²)).
    mu: f64,
    /// `r̄ / I`: angular deceleration per unit of linear deceleration
    /// (1/radius), `I` the polar inertia per unit mass.
    spin: f64,
}

impl Bottom {
    /// The bottom of friction `mu` under a part of hull `scaled` (radii,
    /// about its centre of mass) and polar inertia `inertia` per unit mass.
    pub(crate) fn new(mu: f64, scaled: &[Vector], inertia: f64) -> Bottom {
        Bottom {
            mu,
            spin: mean_radius(scaled) / inertia.max(1e-12),
        }
    }

    /// Applies one step's friction to `body`, which was at `before` when
    /// the step began, `normal` being gravity's normal component in engine
    /// units (radii/s²).
    pub(crate) fn apply(&self, body: &mut RigidBody, before: Pose, normal: f64, dt: f64) {
        if self.mu <= 0.0 {
            return;
        }
        let decel = self.mu * normal * dt;
        let v = body.linvel();
        let speed = f64::from(v.length());
        if speed <= decel {
            // It sticks: friction would have kept it where it was (the
            // step's substeps moved it by a share of its velocity).
            body.set_linvel(Vector::ZERO, true);
            body.set_translation(before.translation, true);
        } else {
            body.set_linvel(v * (1.0 - decel / speed) as Real, true);
        }
        let w = f64::from(body.angvel());
        let spin = decel * self.spin;
        if w.abs() <= spin {
            body.set_angvel(0.0, true);
            body.set_rotation(before.rotation, true);
        } else {
            body.set_angvel((w - spin * w.signum()) as Real, true);
        }
    }
}

/// The mean distance from the origin of the area of the convex polygon
/// `v` (containing the origin), by a fan of triangles, each split into
/// 64 sub-triangles evaluated at their centroids.
pub(crate) fn mean_radius(v: &[Vector]) -> f64 {
    const N: usize = 8;
    let (mut area, mut moment) = (0.0, 0.0);
    let p = |x: Vector| (f64::from(x.x), f64::from(x.y));
    for (a, b) in v.iter().zip(v.iter().cycle().skip(1)) {
        let ((ax, ay), (bx, by)) = (p(*a), p(*b));
        let whole = (ax * by - ay * bx).abs() / 2.0;
        let cell = whole / (N * N) as f64;
        // Sub-triangles of the fan triangle (0, a, b) on an N-grid in
        // barycentric coordinates: upright ones and inverted ones.
        for i in 0..N {
            for j in 0..N - i {
                let (fi, fj) = (i as f64, j as f64);
                let mut add = |s: f64, t: f64| {
                    let (x, y) = (s * ax + t * bx, s * ay + t * by);
                    moment += cell * x.hypot(y);
                    area += cell;
                };
                let n = N as f64;
                add((fi + 1.0 / 3.0) / n, (fj + 1.0 / 3.0) / n);
                if i + j + 1 < N {
                    add((fi + 2.0 / 3.0) / n, (fj + 2.0 / 3.0) / n);
                }
            }
        }
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tray::{tilt_through, PartPose, TiltParams, Transit, TraySetup};

    const G: f64 = 9806.65;

    fn bar(bottom_friction: f64) -> TraySetup {
        TraySetup {
            hull: vec![[-20.0, -10.0], [20.0, -10.0], [20.0, 10.0], [-20.0, 10.0]],
            width: 200.0,
            height: 150.0,
            friction: 0.3,
            bottom_friction,
        }
    }

    /// The bar at `start` under a tray tilted `tilt_deg` toward `psi_deg`.
    fn tilted(setup: &TraySetup, start: [f64; 2], tilt_deg: f64, psi_deg: f64) -> [f64; 2] {
        let (tilt, psi) = (tilt_deg.to_radians(), psi_deg.to_radians());
        let g = G * tilt.sin();
        let held = Transit {
            transit: &|_| None,
            held: [g * psi.cos(), g * psi.sin()],
            reference: G * 10f64.to_radians().sin(),
            full: G,
        };
        let start = PartPose {
            center: start,
            theta: 0.0,
        };
        let r = tilt_through(setup, start, &held, &TiltParams::default());
        assert!(r.settled, "{r:?}");
        r.pose.center
    }

    /// Alone in the middle of the tray, the part moves only where
    /// tan θ > μb: with μb = 0.2 (11.31°), an 11.1° tilt leaves it, 11.5°
    /// slides it to the east wall.
    #[test]
    fn the_part_slides_only_beyond_the_bottoms_friction_angle() {
        let setup = bar(0.2);
        let at = tilted(&setup, [100.0, 75.0], 11.1, 0.0);
        assert!(
            (at[0] - 100.0).abs() < 0.01 && (at[1] - 75.0).abs() < 0.01,
            "{at:?}"
        );
        let at = tilted(&setup, [100.0, 75.0], 11.5, 0.0);
        assert!((at[0] - 180.0).abs() < 0.5, "{at:?}");
    }

    /// On the south wall (friction 0.3), tilted 10° at α below east: the
    /// bar slides where sin θ (cos α - 0.3 sin α) > μb cos θ, with μb = 0.1
    /// where cos α - 0.3 sin α > 0.567 (α < 40.7°); without the bottom it
    /// slides up to the wall's cone edge (α < 73.3°).
    #[test]
    fn on_a_wall_the_bottom_adds_to_the_walls_friction() {
        let start = [100.0, 10.0];
        let at = tilted(&bar(0.1), start, 10.0, -39.5);
        assert!((at[0] - 180.0).abs() < 0.5, "{at:?}");
        let at = tilted(&bar(0.1), start, 10.0, -42.0);
        assert!((at[0] - 100.0).abs() < 0.01, "{at:?}");
        let at = tilted(&bar(0.0), start, 10.0, -42.0);
        assert!((at[0] - 180.0).abs() < 0.5, "{at:?}");
    }

    /// The mean distance over a square of half-side 1 from its centre:
    /// (√2 + ln(1 + √2)) / 3.
    #[test]
    fn mean_radius_of_a_square() {
        let square =
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vector::new(x, y));
        let exact = (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 3.0;
        assert!(
            (mean_radius(&square) - exact).abs() < 2e-3,
            "{}",
            mean_radius(&square)
        );
    }
}
