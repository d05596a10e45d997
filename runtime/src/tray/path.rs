//! The gimbal's kinematics (checked against nalgebra rotations) and the
//! servos' path in step: a tilt (or its levelling) as a sequence of
//! set-points on which gravity's direction in the tray stays the commanded
//! azimuth and only the tilt's size changes.
//!
//! The rig sends set-points [`STEP_DEG`] of tilt apart, each after the last
//! has had time to be reached: one PWM period, or the larger servo's travel
//! at [`SERVO_DEG_PER_S`] if that is longer. Every set-point is the
//! gimbal's inverse ([`gimbal`]) of the same azimuth, so at each
//! one gravity points at the azimuth exactly (to `f32` rounding). Between
//! two set-points each servo moves on its own, so gravity may wander by
//! about the servos' mismatch over one step: at most `STEP_DEG` of tilt,
//! against the tilt reached so far.
//!
//! Simplified: the wait per step assumes the servo reaches a set-point at
//! [`SERVO_DEG_PER_S`] without acceleration; a slower servo lags behind
//! the set-points (and then its path is less coordinated).

use nalgebra::{ComplexField, Rotation3, Vector3};

/// Gimbal angles `(a, b)` (radians) that tilt the tray by `tilt` (radians)
/// so that gravity pulls toward `azimuth`.
pub fn gimbal(azimuth: f32, tilt: f32) -> (f32, f32) {
    let st = ComplexField::sin(tilt);
    let a = ComplexField::asin(-st * ComplexField::sin(azimuth));
    let ratio = st * ComplexField::cos(azimuth) / ComplexField::cos(a);
    let b = ComplexField::asin(ratio.clamp(-1.0, 1.0));
    (a, b)
}

/// Unit gravity in the tray frame for gimbal angles `(a, b)`: the world's
/// down direction seen through the tray's attitude `Rx(a)·Ry(b)`.
pub fn gravity_in_tray(a: f32, b: f32) -> Vector3<f32> {
    let attitude = Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b);
    attitude.inverse() * Vector3::new(0.0, 0.0, -1.0)
}

/// Tilt between two set-points (degrees).
pub const STEP_DEG: f32 = 1.0;

/// The servos' speed the rig's waits assume (degrees per second): a hobby
/// servo's 0.2 s per 60° (the slower end of the usual 0.1–0.2 s per 60°
/// datasheet figure, as `gwn validate --servo-deg-per-s` assumes).
pub const SERVO_DEG_PER_S: f32 = 300.0;

/// One set-point: gimbal angles (degrees) and how long (µs) to wait after
/// sending it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetPoint {
    pub a_deg: f32,
    pub b_deg: f32,
    pub wait_us: u32,
}

/// The set-points from a tilt of `from_deg` to one of `to_deg`, both toward
/// `azimuth` (radians), the last one at `to_deg` exactly.
#[derive(Clone, Copy, Debug)]
pub struct InStep {
    azimuth: f32,
    from_deg: f32,
    to_deg: f32,
    steps: u16,
    k: u16,
    period_us: f32,
    last: (f32, f32),
}

impl InStep {
    /// The path from `from_deg` to `to_deg` toward `azimuth`, for servos on
    /// a PWM of period `period_us`.
    pub fn new(azimuth: f32, from_deg: f32, to_deg: f32, period_us: f32) -> InStep {
        let span = ComplexField::abs(to_deg - from_deg);
        let steps = ComplexField::ceil(span / STEP_DEG).clamp(1.0, 1000.0) as u16;
        InStep {
            azimuth,
            from_deg,
            to_deg,
            steps,
            k: 0,
            period_us,
            last: angles(azimuth, from_deg),
        }
    }

    /// The gimbal angles (degrees) at the path's end.
    pub fn end(&self) -> (f32, f32) {
        angles(self.azimuth, self.to_deg)
    }
}

/// Gimbal angles (degrees) for a tilt of `tilt_deg` toward `azimuth`.
fn angles(azimuth: f32, tilt_deg: f32) -> (f32, f32) {
    let (a, b) = gimbal(azimuth, tilt_deg.to_radians());
    (a.to_degrees(), b.to_degrees())
}

impl Iterator for InStep {
    type Item = SetPoint;

    fn next(&mut self) -> Option<SetPoint> {
        if self.k >= self.steps {
            return None;
        }
        self.k += 1;
        let tilt = if self.k == self.steps {
            self.to_deg
        } else {
            let f = f32::from(self.k) / f32::from(self.steps);
            self.from_deg + (self.to_deg - self.from_deg) * f
        };
        let (a, b) = angles(self.azimuth, tilt);
        let travel = ComplexField::abs(a - self.last.0).max(ComplexField::abs(b - self.last.1));
        self.last = (a, b);
        let wait = (travel / SERVO_DEG_PER_S * 1e6).max(self.period_us);
        Some(SetPoint {
            a_deg: a,
            b_deg: b,
            wait_us: ComplexField::ceil(wait).clamp(0.0, 1e9) as u32,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form inverse against the forward kinematics (nalgebra
    /// rotations): gravity's in-plane part points at the azimuth with
    /// magnitude sin(tilt).
    #[test]
    fn gimbal_inverts_the_attitude() {
        for tilt_deg in [2.0f32, 10.0, 25.0] {
            let tilt = tilt_deg.to_radians();
            for k in 0..72 {
                let azimuth = k as f32 * 5.0f32.to_radians();
                let (a, b) = gimbal(azimuth, tilt);
                let g = gravity_in_tray(a, b);
                let (gx, gy) = (g.x, g.y);
                let along = gx * ComplexField::cos(azimuth) + gy * ComplexField::sin(azimuth);
                let across = -gx * ComplexField::sin(azimuth) + gy * ComplexField::cos(azimuth);
                assert!(
                    (along - ComplexField::sin(tilt)).abs() < 1e-5,
                    "{tilt_deg} {k}"
                );
                assert!(across.abs() < 1e-5, "{tilt_deg} {k}");
            }
        }
    }

    /// A 10° tilt: ten set-points of one PWM period each, the last at the
    /// tilt, each pointing gravity at the azimuth with the tilt so far.
    #[test]
    fn a_tilt_is_ten_set_points_toward_its_azimuth() {
        let azimuth = 0.7f32;
        let path = InStep::new(azimuth, 0.0, 10.0, 20_000.0);
        assert_eq!(path.count(), 10);
        let last = path.last().map(|p| (p.a_deg, p.b_deg));
        assert_eq!(last, Some(angles(azimuth, 10.0)));
        for (k, p) in path.enumerate() {
            assert_eq!(p.wait_us, 20_000);
            let g = gravity_in_tray(p.a_deg.to_radians(), p.b_deg.to_radians());
            let off = nalgebra::RealField::atan2(g.y, g.x) - azimuth;
            assert!(ComplexField::abs(off) < 1e-4, "{k} {off}");
            let size = ComplexField::asin(ComplexField::sqrt(g.x * g.x + g.y * g.y));
            assert!(ComplexField::abs(size.to_degrees() - (k + 1) as f32) < 1e-3);
        }
    }

    /// The levelling path ends level; a slow step waits its travel.
    #[test]
    fn levelling_ends_level_and_long_steps_wait_their_travel() {
        let last = InStep::new(2.0, 10.0, 0.0, 20_000.0).last();
        let level = last.map(|p| (p.a_deg == 0.0, p.b_deg == 0.0));
        assert_eq!(level, Some((true, true)));
        // A short PWM period: the 1° step's travel (about 1°) at 300°/s.
        let first = InStep::new(0.0, 0.0, 10.0, 100.0).next();
        let wait = first.map_or(0, |p| p.wait_us);
        assert!((3_300..=3_400).contains(&wait), "{wait}");
    }
}
