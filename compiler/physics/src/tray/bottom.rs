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
//! after each step, over the part's area at once: the area is sampled
//! (each fan triangle from the centre of mass cut into 16), each sample's
//! velocity `v + ω × r` resisted along itself with an equal share of
//! `μb g cos θ`, giving one force and one torque. A turn about a vertex is
//! thus resisted as it is, by the mean distance of the area from the
//! vertex, not as a slide plus a spin. Where one step's friction can
//! dissipate the part's kinetic energy, it sticks and is put back where
//! the step began (else one step's drift would creep on). A part pressed
//! on a wall by a force the wall's friction does not hold thus slides only
//! if the excess beats the bottom too.
//!
//! Simplified: static and dynamic friction are equal; the pressure is
//! uniform (the tilt's moment of the part's weight is ignored).

use rapier2d::prelude::*;

/// The bottom's friction on one part, in engine units.
#[derive(Clone, Debug)]
pub(crate) struct Bottom {
    /// `μb` times gravity's normal component per unit of the engine's
    /// in-plane gravity scale (radii/s² per (mm/s²)).
    mu: f64,
    /// Area samples relative to the centre of mass (radii, body frame)
    /// with their shares of the area.
    samples: Vec<[f64; 3]>,
    /// Polar inertia per unit mass.
    inertia: f64,
}

impl Bottom {
    /// The bottom of friction `mu` under a part of hull `scaled` (radii,
    /// about its centre of mass) and polar inertia `inertia` per unit mass.
    pub(crate) fn new(mu: f64, scaled: &[Vector], inertia: f64) -> Bottom {
        Bottom {
            mu,
            samples: if mu > 0.0 {
                samples(scaled, 4)
            } else {
                Vec::new()
            },
            inertia: inertia.max(1e-12),
        }
    }

    /// Applies one step's friction to `body`, which was at `before` when
    /// the step began, `normal` being gravity's normal component in engine
    /// units (radii/s²).
    pub(crate) fn apply(&self, body: &mut RigidBody, before: Pose, normal: f64, dt: f64) {
        if self.mu <= 0.0 || self.samples.is_empty() {
            return;
        }
        let decel = self.mu * normal * dt;
        let v = body.linvel();
        let (vx, vy, w) = (f64::from(v.x), f64::from(v.y), f64::from(body.angvel()));
        let (s, c) = f64::from(body.rotation().angle()).sin_cos();
        // Per unit mass: force (fx, fy), torque t, and the power lost.
        let (mut fx, mut fy, mut t, mut power) = (0.0, 0.0, 0.0, 0.0);
        for [bx, by, share] in &self.samples {
            let (rx, ry) = (c * bx - s * by, s * bx + c * by);
            let (ux, uy) = (vx - w * ry, vy + w * rx);
            let speed = ux.hypot(uy);
            if speed > 1e-12 {
                let (dx, dy) = (-ux / speed * share, -uy / speed * share);
                fx += dx;
                fy += dy;
                t += rx * dy - ry * dx;
                power += speed * *share;
            }
        }
        // Twice the kinetic energy per unit mass, against what one step's
        // friction dissipates at this velocity.
        let energy = vx * vx + vy * vy + self.inertia * w * w;
        if power * decel >= energy {
            // It sticks: friction would have kept it where it was (the
            // step's substeps moved it by a share of its velocity).
            body.set_linvel(Vector::ZERO, true);
            body.set_angvel(0.0, true);
            body.set_position(before, true);
        } else {
            let (nx, ny) = (vx + fx * decel, vy + fy * decel);
            body.set_linvel(Vector::new(nx as Real, ny as Real), true);
            body.set_angvel((w + t * decel / self.inertia) as Real, true);
        }
    }
}

/// Area samples of the convex polygon `v` (containing the origin), each
/// `[x, y, weight]` with the weights summing to 1: each fan triangle
/// `(0, a, b)` cut into `n²` sub-triangles, each taken at its centroid.
fn samples(v: &[Vector], n: usize) -> Vec<[f64; 3]> {
    let p = |x: Vector| [f64::from(x.x), f64::from(x.y)];
    // Each fan triangle as [ax, ay, bx, by, twice its area].
    let fan: Vec<[f64; 5]> = v
        .iter()
        .zip(v.iter().cycle().skip(1))
        .map(|(a, b)| {
            let ([ax, ay], [bx, by]) = (p(*a), p(*b));
            [ax, ay, bx, by, (ax * by - ay * bx).abs()]
        })
        .collect();
    let total: f64 = fan.iter().map(|f| f[4]).sum::<f64>().max(1e-300);
    let mut out = Vec::new();
    for [ax, ay, bx, by, twice] in fan {
        let w = twice / total / (n * n) as f64;
        let nf = n as f64;
        for i in 0..n {
            for j in 0..n - i {
                let (fi, fj) = (i as f64, j as f64);
                let mut add = |s: f64, t: f64| out.push([s * ax + t * bx, s * ay + t * by, w]);
                add((fi + 1.0 / 3.0) / nf, (fj + 1.0 / 3.0) / nf);
                if i + j + 1 < n {
                    add((fi + 2.0 / 3.0) / nf, (fj + 2.0 / 3.0) / nf);
                }
            }
        }
    }
    out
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

    /// The samples' mean distance over a square of half-side 1 from its
    /// centre, and from a corner, against the closed forms
    /// (√2 + ln(1 + √2)) / 3 and twice that.
    #[test]
    fn samples_give_the_mean_distance_of_a_square() {
        let square =
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vector::new(x, y));
        let exact = (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 3.0;
        let s = samples(&square, 4);
        let mean = |o: [f64; 2]| -> f64 {
            s.iter()
                .map(|[x, y, w]| w * (x - o[0]).hypot(y - o[1]))
                .sum()
        };
        assert!((s.iter().map(|p| p[2]).sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            (mean([0.0, 0.0]) - exact).abs() < 2e-2 * exact,
            "{}",
            mean([0.0, 0.0])
        );
        assert!(
            (mean([1.0, 1.0]) - 2.0 * exact).abs() < 1e-2 * exact,
            "{}",
            mean([1.0, 1.0])
        );
    }
}
