//! The tray's servos as `gwn validate --physics` runs them: what gravity
//! does in the tray's plane while a tilt is made, for the physics engine.
//!
//! The rig (`gwn_runtime::tray::TrayRig`) moves both servos in step: it
//! sends the set-points of `gwn_runtime::tray::InStep` (one per degree of
//! tilt, each the gimbal's inverse of the same azimuth) one PWM period
//! apart, then waits `settle_ms`; between two tilts it first levels the
//! tray along the same kind of path and waits `settle_ms` again. Here the
//! set-points are the rig's own, sent at the rig's times, and each servo
//! moves toward the last one it was sent at its speed, on its own:
//! between set-points gravity may wander by the servos' mismatch over one
//! step (at 300°/s, under 9°/n on the way from a tilt of n° to n + 1°:
//! 4.5° from 1° to 2°, 0.8° on a 10° tilt's last step; the first step, from
//! level, has no direction to keep). A tilt may be off in azimuth and in magnitude by the errors a run
//! draws for it.
//!
//! Each servo accelerates and brakes at a limit toward its set-point (a
//! trapezoidal profile, re-planned at each set-point, without overshoot)
//! and the tray follows it through a dead band, the backlash: the tray's
//! angle stays within half of it of the servo's, where it last was pushed.
//! So the tray is level after levelling only to within half the backlash
//! on each axis. Simplified: no overshoot, no load-dependent speed, and the
//! tray's angle within the dead band is where the horn left it (gravity
//! does not move it there).

use gwn_physics::tray::Transit;
use gwn_runtime::tray::{gravity_in_tray, InStep};

/// Standard gravity, mm/s².
const G: f64 = 9806.65;

/// How each servo moves: its top speed, acceleration and backlash.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Top speed (rad/s); infinite: the servo jumps to its set-point.
    pub speed: f64,
    /// Acceleration and braking (rad/s²); infinite: none.
    pub accel: f64,
    /// Backlash (rad): the tray's angle lags the servo's by up to half of
    /// it either way (a dead band between the horn and the gimbal).
    pub backlash: f64,
}

impl Drive {
    /// From `gwn validate`'s flags: degrees per second (0: jumps),
    /// degrees per second squared (0: no limit) and degrees.
    pub fn new(deg_per_s: f64, accel_deg_per_s2: f64, backlash_deg: f64) -> Drive {
        let or_inf = |x: f64| {
            if x > 0.0 {
                x.to_radians()
            } else {
                f64::INFINITY
            }
        };
        Drive {
            speed: or_inf(deg_per_s),
            accel: or_inf(accel_deg_per_s2),
            backlash: backlash_deg.max(0.0).to_radians(),
        }
    }
}

/// The servos of one plan run.
#[derive(Clone, Copy, Debug)]
pub struct Servos {
    pub drive: Drive,
    /// The rig's wait after each command (s).
    pub settle: f64,
    /// The tilt the plan's table is made for (rad).
    pub tilt: f64,
    /// The PWM period (µs) the rig's set-points are spaced by.
    pub period_us: f32,
    /// Each servo's angle and speed (rad, rad/s), and the tray's angle on
    /// its axis (rad; within half the backlash of the servo's).
    state: [Axis; 2],
    /// The last tilt's azimuth and size (rad), unless the tray is level.
    last: Option<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Axis {
    servo: f64,
    speed: f64,
    tray: f64,
}

/// The time step (s) at which a motion is followed: 0.25 ms, or the time a
/// slower servo takes for 0.075°.
fn time_step(d: &Drive) -> f64 {
    (0.075f64.to_radians() / d.speed).clamp(2.5e-4, 0.25)
}

/// One tilt's motion: the tray's gimbal angles (rad) every `step` seconds
/// while the servos move, and where they end.
#[derive(Clone, Debug)]
pub struct Motion {
    /// The set-points the rig sends: when (s) and the gimbal angles (rad).
    points: Vec<(f64, [f64; 2])>,
    samples: Vec<[f64; 2]>,
    step: f64,
    to: [f64; 2],
    tilt: f64,
}

impl Servos {
    pub fn new(drive: Drive, settle_ms: u32, tilt: f64, period_us: f32) -> Servos {
        Servos {
            drive,
            settle: f64::from(settle_ms) / 1000.0,
            tilt,
            period_us,
            state: [Axis::default(); 2],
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
        let step = time_step(&self.drive);
        let samples = self.follow(&points, step);
        let to = self.state.map(|a| a.tray);
        self.last = Some((azimuth, tilt));
        Motion {
            points,
            samples,
            step,
            to,
            tilt: self.tilt,
        }
    }

    /// Moves the servos through the set-points until they rest on the
    /// last, and returns the tray's angles every `h` seconds.
    fn follow(&mut self, points: &[(f64, [f64; 2])], h: f64) -> Vec<[f64; 2]> {
        let mut samples = vec![self.state.map(|a| a.tray)];
        let Some(&(last, end)) = points.last() else {
            return samples;
        };
        let mut k = 0;
        // A tilt's set-points and the servos' travel at their speed take
        // far fewer steps (0.075° each) than this.
        for step in 1..1_000_000 {
            // The step from t - h to t heads for the set-point sent by then.
            let t = f64::from(step) * h;
            while points.get(k + 1).is_some_and(|p| p.0 <= t - h) {
                k += 1;
            }
            let target = points.get(k).map_or(end, |p| p.1);
            for (axis, goal) in self.state.iter_mut().zip(target) {
                axis.advance(goal, &self.drive, h);
            }
            samples.push(self.state.map(|a| a.tray));
            let arrived = self
                .state
                .iter()
                .zip(end)
                .all(|(a, e)| a.servo == e && a.speed == 0.0);
            if t >= last && arrived {
                break;
            }
        }
        samples
    }
}

impl Axis {
    /// One time step `h` toward `goal`: speed toward the goal, limited by
    /// the top speed and by braking in time, changed by at most the
    /// acceleration; then the tray follows within the backlash.
    fn advance(&mut self, goal: f64, d: &Drive, h: f64) {
        let e = goal - self.servo;
        if !d.speed.is_finite() || (e.abs() <= d.speed * h && !d.accel.is_finite()) {
            self.servo = goal;
            self.speed = 0.0;
        } else {
            let brake = (2.0 * d.accel * e.abs()).sqrt();
            let want = e.signum() * d.speed.min(brake);
            let dv = (want - self.speed).clamp(-d.accel * h, d.accel * h);
            self.speed += dv;
            let step = self.speed * h;
            // Arrive rather than overshoot: the servo's controller stops on
            // its set-point once it is within one step.
            if e == 0.0 || (step * e > 0.0 && e.abs() <= step.abs()) {
                self.servo = goal;
                self.speed = 0.0;
            } else {
                self.servo += step;
            }
        }
        let half = d.backlash / 2.0;
        self.tray = self.tray.clamp(self.servo - half, self.servo + half);
    }
}

impl Motion {
    /// The tray's gimbal angles `t` seconds into the tilt, or `None` once
    /// the servos have come to rest on the last set-point.
    pub fn angles(&self, t: f64) -> Option<[f64; 2]> {
        let x = t.max(0.0) / self.step;
        let k = x.floor();
        if k as usize + 1 >= self.samples.len() {
            return None;
        }
        let (a, b) = (self.samples[k as usize], self.samples[k as usize + 1]);
        let f = x - k;
        Some([0, 1].map(|j| a[j] + (b[j] - a[j]) * f))
    }

    /// The set-points' times (s) and gimbal angles (rad).
    pub fn set_points(&self) -> &[(f64, [f64; 2])] {
        &self.points
    }

    /// How long (s) the servos move.
    pub fn duration(&self) -> f64 {
        (self.samples.len().max(1) - 1) as f64 * self.step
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
        let mut s = Servos::new(
            Drive::new(100.0, 0.0, 0.0),
            500,
            10f64.to_radians(),
            20_000.0,
        );
        let east = s.tilt_to(0.0, 10f64.to_radians());
        assert_eq!(east.set_points().len(), 10);
        // The first set-point (b = 1°) is reached after 10 ms at 100°/s.
        let mid = east.angles(0.005).unwrap();
        assert!(mid[0].abs() < 1e-6 && (mid[1].to_degrees() - 0.5).abs() < 1e-3);
        let first = east.angles(0.015).unwrap();
        assert!((first[1].to_degrees() - 1.0).abs() < 1e-3, "{first:?}");
        // The last set-point goes out at 180 ms and is reached 10 ms on.
        assert!(east.angles(0.185).is_some());
        assert!(east.angles(0.192).is_none());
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
        let mut s = Servos::new(
            Drive::new(300.0, 0.0, 0.0),
            500,
            10f64.to_radians(),
            20_000.0,
        );
        let m = s.tilt_to(30f64.to_radians(), 10f64.to_radians());
        for (k, (t, _)) in m.set_points().iter().enumerate() {
            // Each set-point is reached within one period.
            let reached = m.angles(t + 0.0199).unwrap_or(m.to);
            let off = direction(Motion::in_plane(reached)) - 30.0;
            assert!(off.abs() < 1e-3, "{k} {off}");
        }
        // Past the first set-point, on the way from a tilt of n° to n + 1°,
        // the mismatch turns gravity by less than 9°/n (4.5° from 1° to
        // 2°, 0.8° on the last step).
        for ms in 20..200 {
            let g = Motion::in_plane(m.angles(f64::from(ms) * 1e-3).unwrap_or(m.to));
            let off = direction(g) - 30.0;
            let n = f64::from(ms / 20);
            assert!(off.abs() < 9.0 / n, "{ms} {off}");
        }
    }

    /// Infinitely fast servos: they jump from set-point to set-point.
    #[test]
    fn instant_servos_jump_along_the_set_points() {
        let mut s = Servos::new(Drive::new(0.0, 0.0, 0.0), 500, 10f64.to_radians(), 20_000.0);
        let m = s.tilt_to(1.0, 0.17);
        let at = m.angles(0.001).unwrap();
        let off = direction(Motion::in_plane(at)) - 1f64.to_degrees();
        assert!(off.abs() < 1e-3, "{off}");
        assert!(m.angles(0.5).is_none());
    }

    /// With an acceleration limit a servo takes longer to each set-point
    /// (1° at 15,000°/s²: 16.3 ms, not 3.3 ms), and still arrives.
    #[test]
    fn accelerating_servos_reach_their_set_points_later() {
        let drive = Drive::new(300.0, 15_000.0, 0.0);
        let mut s = Servos::new(drive, 500, 10f64.to_radians(), 20_000.0);
        let m = s.tilt_to(0.0, 10f64.to_radians());
        let b = |t: f64| m.angles(t).unwrap_or(m.to)[1].to_degrees();
        assert!(b(0.0034) < 0.1, "{}", b(0.0034));
        assert!((b(0.0082) - 0.5).abs() < 0.05, "{}", b(0.0082));
        assert!((b(0.0175) - 1.0).abs() < 1e-9, "{}", b(0.0175));
        // The last set-point goes out at 180 ms; braking in steps arrives
        // a little before the continuous profile's 16.3 ms.
        assert!((0.19..0.1965).contains(&m.duration()), "{}", m.duration());
        assert!((m.to[1].to_degrees() - 10.0).abs() < 1e-9);
    }

    /// Backlash: the tray lags its servo by half the dead band, so a tilt
    /// falls short by that, and levelling leaves it tilted by that the way
    /// it came from.
    #[test]
    fn backlash_leaves_the_tray_short_and_not_quite_level() {
        let drive = Drive::new(300.0, 0.0, 1.0);
        let mut s = Servos::new(drive, 500, 10f64.to_radians(), 20_000.0);
        let east = s.tilt_to(0.0, 10f64.to_radians());
        assert!(
            (east.to[1].to_degrees() - 9.5).abs() < 1e-9,
            "{:?}",
            east.to
        );
        let north = s.tilt_to(std::f64::consts::FRAC_PI_2, 10f64.to_radians());
        let level = north.angles(0.4).unwrap();
        assert!((level[1].to_degrees() - 0.5).abs() < 1e-4, "{level:?}");
        assert!(
            (north.to[0].to_degrees() + 9.5).abs() < 1e-4,
            "{:?}",
            north.to
        );
        assert!(
            (north.to[1].to_degrees() - 0.5).abs() < 1e-4,
            "{:?}",
            north.to
        );
    }
}
