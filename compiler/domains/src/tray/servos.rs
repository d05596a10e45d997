//! The tray's servos as `gwn validate --physics` runs them: what gravity
//! does in the tray's plane while a tilt is made, for the physics engine.
//!
//! The rig (`gwn_runtime::tray::TrayRig`) moves both servos in step: it
//! sends the set-points of `gwn_runtime::tray::InStep` (one per degree of
//! tilt, each the gimbal's inverse of the same azimuth) one PWM period
//! apart, then waits `settle_ms`; between two tilts it first levels the
//! tray along the same kind of path and waits `settle_ms` again. Here the
//! set-points are the rig's own, sent at the rig's times, and each servo
//! moves toward the last one it was sent at a constant speed, on its own:
//! between set-points gravity may wander by the servos' mismatch over one
//! step (at 300°/s, under 7.5°/n on the way from a tilt of n° to n + 1°:
//! 4.5° from 1° to 2°, 0.8° on a 10° tilt's last step; the first step, from
//! level, has no direction to keep). A tilt may be off in azimuth and in magnitude by the errors a run
//! draws for it.
//!
//! Simplified: servos have no acceleration, overshoot or backlash.

use gwn_physics::tray::Transit;
use gwn_runtime::tray::{gravity_in_tray, InStep};

/// Standard gravity, mm/s².
const G: f64 = 9806.65;

/// The servos of one plan run.
#[derive(Clone, Copy, Debug)]
pub struct Servos {
    /// Each servo's speed (rad/s); infinite: they jump.
    pub speed: f64,
    /// The rig's wait after each command (s).
    pub settle: f64,
    /// The tilt the plan's table is made for (rad).
    pub tilt: f64,
    /// The PWM period (µs) the rig's set-points are spaced by.
    pub period_us: f32,
    /// Gimbal angles (rad) the servos are at.
    pub at: [f64; 2],
    /// The last tilt's azimuth and size (rad), unless the tray is level.
    last: Option<(f64, f64)>,
}

/// One tilt's motion: the set-points the rig sends (gimbal angles, rad)
/// and when (s), from the servos' angles `from`.
#[derive(Clone, Debug)]
pub struct Motion {
    from: [f64; 2],
    points: Vec<(f64, [f64; 2])>,
    to: [f64; 2],
    speed: f64,
    tilt: f64,
}

impl Servos {
    pub fn new(speed_deg_per_s: f64, settle_ms: u32, tilt: f64, period_us: f32) -> Servos {
        Servos {
            speed: if speed_deg_per_s > 0.0 {
                speed_deg_per_s.to_radians()
            } else {
                f64::INFINITY
            },
            settle: f64::from(settle_ms) / 1000.0,
            tilt,
            period_us,
            at: [0.0; 2],
            last: None,
        }
    }

    /// Sends the servos to the tilt toward `azimuth` by `tilt` (radians),
    /// as the rig does (levelling first after a tilt), and returns the
    /// motion.
    pub fn tilt_to(&mut self, azimuth: f64, tilt: f64) -> Motion {
        let mut points = Vec::new();
        let mut t = 0.0;
        let mut send = |path: InStep, t: &mut f64| {
            for p in path {
                let angles = [p.a_deg, p.b_deg].map(|x| f64::from(x).to_radians());
                points.push((*t, angles));
                *t += f64::from(p.wait_us) * 1e-6;
            }
        };
        let deg = |x: f64| x.to_degrees() as f32;
        if let Some((az, size)) = self.last {
            send(
                InStep::new(az as f32, deg(size), 0.0, self.period_us),
                &mut t,
            );
            t += self.settle;
        }
        send(
            InStep::new(azimuth as f32, 0.0, deg(tilt), self.period_us),
            &mut t,
        );
        let to = points.last().map_or([0.0; 2], |p| p.1);
        let motion = Motion {
            from: self.at,
            points,
            to,
            speed: self.speed,
            tilt: self.tilt,
        };
        self.at = to;
        self.last = Some((azimuth, tilt));
        motion
    }
}

/// Where a servo at `from`, sent to `to`, is after `t` seconds.
fn approach(from: f64, to: f64, speed: f64, t: f64) -> f64 {
    let reach = speed * t;
    if (to - from).abs() <= reach || !speed.is_finite() {
        to
    } else {
        from + reach.copysign(to - from)
    }
}

impl Motion {
    /// The gimbal angles `t` seconds into the tilt, or `None` once the
    /// servos have reached the last set-point.
    pub fn angles(&self, t: f64) -> Option<[f64; 2]> {
        let mut at = self.from;
        for (k, (start, target)) in self.points.iter().enumerate() {
            if t < *start {
                return Some(at);
            }
            let end = self.points.get(k + 1).map_or(t, |p| p.0.min(t));
            at = [0, 1].map(|j| approach(at[j], target[j], self.speed, end - start));
        }
        (at != self.to).then_some(at)
    }

    /// The set-points' times (s) and gimbal angles (rad).
    pub fn set_points(&self) -> &[(f64, [f64; 2])] {
        &self.points
    }

    /// Gravity's component in the tray's plane (mm/s²) at gimbal angles.
    pub fn in_plane(angles: [f64; 2]) -> [f64; 2] {
        let g = gravity_in_tray(angles[0] as f32, angles[1] as f32);
        [G * f64::from(g.x), G * f64::from(g.y)]
    }

    /// The engine's view: gravity through the transit, then held; the
    /// engine's gravity stands for the table's tilt.
    pub fn run<R>(&self, tilt: impl FnOnce(&Transit) -> R) -> R {
        let transit = |t: f64| self.angles(t).map(Motion::in_plane);
        tilt(&Transit {
            transit: &transit,
            held: Motion::in_plane(self.to),
            reference: G * self.tilt.sin(),
            full: G,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direction(g: [f64; 2]) -> f64 {
        g[1].atan2(g[0]).to_degrees()
    }

    /// The first tilt starts from level: ten set-points one PWM period
    /// apart, servos following at their speed; the next levels along its
    /// path first, waits, and tilts.
    #[test]
    fn tilts_go_through_level_along_set_points() {
        let mut s = Servos::new(100.0, 500, 10f64.to_radians(), 20_000.0);
        let east = s.tilt_to(0.0, 10f64.to_radians());
        assert_eq!(east.set_points().len(), 10);
        // The first set-point (b = 1°) is reached after 10 ms at 100°/s.
        let mid = east.angles(0.005).unwrap();
        assert!(mid[0].abs() < 1e-6 && (mid[1].to_degrees() - 0.5).abs() < 1e-3);
        let first = east.angles(0.015).unwrap();
        assert!((first[1].to_degrees() - 1.0).abs() < 1e-3, "{first:?}");
        // The last set-point goes out at 180 ms and is reached 10 ms on.
        assert!(east.angles(0.185).is_some());
        assert!(east.angles(0.1901).is_none());
        let held = Motion::in_plane(east.to);
        assert!((held[0] - G * 10f64.to_radians().sin()).abs() < 1e-2 * G);
        assert!(held[1].abs() < 1e-3 * G, "{held:?}");
        let north = s.tilt_to(std::f64::consts::FRAC_PI_2, 10f64.to_radians());
        assert_eq!(north.set_points().len(), 20);
        // Level by 200 ms, level until 700 ms, then up toward the north.
        assert!(north.angles(0.3).unwrap().iter().all(|x| x.abs() < 1e-6));
        let rising = north.angles(0.75).unwrap();
        assert!(rising[0] < 0.0 && rising[1].abs() < 1e-6, "{rising:?}");
        assert!(north.angles(0.9).is_none());
        let g = Motion::in_plane(rising);
        assert!(g[1] > 0.0 && g[0].abs() < 1e-6 * G, "{g:?}");
    }

    /// Servos in step: toward 30°, gravity points within the mismatch of one
    /// set-point's step, and at every set-point reached exactly (to f32).
    #[test]
    fn in_step_servos_keep_gravity_on_the_azimuth() {
        let mut s = Servos::new(300.0, 500, 10f64.to_radians(), 20_000.0);
        let m = s.tilt_to(30f64.to_radians(), 10f64.to_radians());
        for (k, (t, _)) in m.set_points().iter().enumerate() {
            // Each set-point is reached within one period.
            let reached = m.angles(t + 0.0199).unwrap_or(m.to);
            let off = direction(Motion::in_plane(reached)) - 30.0;
            assert!(off.abs() < 1e-3, "{k} {off}");
        }
        // Past the first set-point, on the way from a tilt of n° to n + 1°,
        // the mismatch turns gravity by less than 7.5°/n (4.5° from 1° to
        // 2°, 0.8° on the last step).
        for ms in 20..200 {
            let g = Motion::in_plane(m.angles(f64::from(ms) * 1e-3).unwrap_or(m.to));
            let off = direction(g) - 30.0;
            let n = f64::from(ms / 20);
            assert!(off.abs() < 7.5 / n, "{ms} {off}");
        }
    }

    /// Infinitely fast servos: they jump from set-point to set-point.
    #[test]
    fn instant_servos_jump_along_the_set_points() {
        let mut s = Servos::new(0.0, 500, 10f64.to_radians(), 20_000.0);
        let m = s.tilt_to(1.0, 0.17);
        let at = m.angles(0.0).unwrap();
        let off = direction(Motion::in_plane(at)) - 1f64.to_degrees();
        assert!(off.abs() < 1e-3, "{off}");
        assert!(m.angles(0.5).is_none());
    }
}
