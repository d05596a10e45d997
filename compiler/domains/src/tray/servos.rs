//! The tray's servos as `gwn validate --physics` runs them: what gravity
//! does in the tray's plane while a tilt is made, for the physics engine.
//!
//! The rig (`gwn_runtime::tray::TrayRig`) sends both servos their angles
//! at once and waits `settle_ms`; between two tilts it first levels the
//! tray and waits `settle_ms` again. Here each servo moves toward the angle
//! it was last sent at a constant speed, on its own (the two are not
//! coordinated, so gravity's direction wanders while they move), and the
//! angles are the rig's own (`gimbal`, `gravity_in_tray`). A tilt may be
//! off in azimuth and in magnitude by the errors a run draws for it.
//!
//! Simplified: servos have no acceleration, overshoot or backlash.

use gwn_physics::tray::Transit;
use gwn_runtime::tray::{gimbal, gravity_in_tray};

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
    /// Gimbal angles (rad) the servos are at.
    pub at: [f64; 2],
}

/// One tilt's motion: the servos' angles from `from` (both at once), or
/// via level, with `level` seconds there.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    from: [f64; 2],
    level: Option<f64>,
    to: [f64; 2],
    speed: f64,
    tilt: f64,
}

impl Servos {
    pub fn new(speed_deg_per_s: f64, settle_ms: u32, tilt: f64) -> Servos {
        Servos {
            speed: if speed_deg_per_s > 0.0 {
                speed_deg_per_s.to_radians()
            } else {
                f64::INFINITY
            },
            settle: f64::from(settle_ms) / 1000.0,
            tilt,
            at: [0.0; 2],
        }
    }

    /// Sends the servos to the tilt toward `azimuth` by `tilt` (radians),
    /// as the rig does, and returns the motion.
    pub fn tilt_to(&mut self, azimuth: f64, tilt: f64) -> Motion {
        let (a, b) = gimbal(azimuth as f32, tilt as f32);
        let to = [f64::from(a), f64::from(b)];
        let motion = Motion {
            from: self.at,
            level: (self.at != [0.0; 2]).then_some(self.settle),
            to,
            speed: self.speed,
            tilt: self.tilt,
        };
        self.at = to;
        motion
    }
}

/// Where a servo at `from`, sent to `to`, is after `t` seconds.
fn approach(from: f64, to: f64, speed: f64, t: f64) -> f64 {
    let reach = if speed.is_finite() {
        speed * t
    } else {
        f64::INFINITY
    };
    from + (to - from).clamp(-reach, reach)
}

impl Motion {
    /// The gimbal angles `t` seconds into the tilt, or `None` once the
    /// servos have arrived.
    pub fn angles(&self, t: f64) -> Option<[f64; 2]> {
        let (start, t) = match self.level {
            Some(wait) if t < wait => {
                let at = self.from.map(|x| approach(x, 0.0, self.speed, t));
                return Some(at);
            }
            Some(wait) => (
                self.from.map(|x| approach(x, 0.0, self.speed, wait)),
                t - wait,
            ),
            None => (self.from, t),
        };
        let at = [0, 1].map(|k| approach(start[k], self.to[k], self.speed, t));
        (at != self.to).then_some(at)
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
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first tilt starts from level; the next levels first, waits, and
    /// tilts; servos move at their speed, each on its own, and arrive.
    #[test]
    fn tilts_go_through_level_at_servo_speed() {
        let mut s = Servos::new(100.0, 500, 10f64.to_radians());
        let east = s.tilt_to(0.0, 10f64.to_radians());
        assert!(east.level.is_none());
        // b = 10° at 100°/s: 0.1 s.
        let mid = east.angles(0.05).unwrap();
        assert!(mid[0].abs() < 1e-6 && (mid[1].to_degrees() - 5.0).abs() < 1e-4);
        assert!(east.angles(0.1001).is_none());
        let held = Motion::in_plane(east.to);
        assert!((held[0] - G * 10f64.to_radians().sin()).abs() < 1e-2 * G);
        assert!(held[1].abs() < 1e-3 * G, "{held:?}");
        let north = s.tilt_to(std::f64::consts::FRAC_PI_2, 10f64.to_radians());
        assert!(north.level.is_some());
        // Levelling: b back to 0 by 0.1 s; level until 0.5 s; a to -10° by 0.6 s.
        assert!(north.angles(0.3).unwrap().iter().all(|x| x.abs() < 1e-9));
        let rising = north.angles(0.55).unwrap();
        assert!((rising[0].to_degrees() + 5.0).abs() < 1e-3, "{rising:?}");
        assert!(north.angles(0.61).is_none());
        let g = Motion::in_plane(rising);
        assert!(g[1] > 0.0 && g[0].abs() < 1e-6 * G, "{g:?}");
    }

    /// Uncoordinated servos: the one with less to travel arrives first, so
    /// on the way gravity points elsewhere than at the end.
    #[test]
    fn uncoordinated_servos_turn_gravity_on_the_way() {
        let mut s = Servos::new(100.0, 500, 10f64.to_radians());
        let m = s.tilt_to(30f64.to_radians(), 10f64.to_radians());
        let dir = |g: [f64; 2]| g[1].atan2(g[0]).to_degrees();
        let early = dir(Motion::in_plane(m.angles(0.01).unwrap()));
        let end = dir(Motion::in_plane(m.to));
        assert!((end - 30.0).abs() < 0.1, "{end}");
        assert!((early - 45.0).abs() < 0.5, "{early}");
    }

    /// Infinitely fast servos: no transit at all.
    #[test]
    fn instant_servos_have_no_transit() {
        let mut s = Servos::new(0.0, 500, 10f64.to_radians());
        assert!(s.tilt_to(1.0, 0.17).angles(0.0).is_none());
        let m = s.tilt_to(2.0, 0.17);
        assert!(m.angles(0.1).unwrap().iter().all(|x| *x == 0.0));
        assert!(m.angles(0.5).is_none());
    }
}
