//! The tilting-tray rig: two hobby servos on a two-axis gimbal tilt the
//! tray, optical-interrupt beams on GPIO pins read the part.
//!
//! A `Tilt { azimuth }` must leave gravity's component in the tray's plane
//! pointing toward `azimuth` (tray frame: 0 east, π/2 north) at magnitude
//! `sin(tilt)`. The gimbal's outer axis is the tray's x axis (angle `a`),
//! its inner axis the tray's y axis (angle `b`): the tray's attitude is
//! `Rx(a)·Ry(b)`, so gravity in the tray frame is
//! `(sin b cos a, -sin a, -cos a cos b)` ([`gravity_in_tray`]). Inverting,
//! `a = asin(-sin(tilt) sin(azimuth))` and
//! `b = asin(sin(tilt) cos(azimuth) / cos a)` ([`gimbal`]).
//!
//! Each servo maps an angle to a pulse width piecewise linearly through its
//! calibration (pulse at `-max_deg`, 0 and `+max_deg`) and never goes beyond
//! `limit_deg`, whatever the plan says: a tilt that would is refused with an
//! error, and the executor then sends the rig to its safe state (tray
//! level). A tilt moves both servos in step ([`InStep`]): a set-point per
//! [`STEP_DEG`] of tilt, each the inverse of the same azimuth, so gravity's
//! direction in the tray stays the commanded one and only its size grows.
//! After the last set-point the rig waits `settle_ms` for the part to come
//! to rest. Between two tilts it levels the tray along the same kind of
//! path (back along the last azimuth) and waits `settle_ms` again, so that
//! a tilt always starts from level. A beam pin reads high where the beam is unbroken (reading 1).

#[cfg(feature = "tray")]
mod path;
#[cfg(feature = "tray")]
mod rig;

#[cfg(feature = "tray")]
pub use path::{gimbal, gravity_in_tray, InStep, SetPoint, SERVO_DEG_PER_S, STEP_DEG};
#[cfg(feature = "tray")]
pub use rig::{BeamStage, FixedBeams, TrayError, TrayRig};

/// One servo's calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Servo {
    /// Pulse widths (µs) at `-max_deg`, 0 and `+max_deg`.
    pub min_us: f32,
    pub center_us: f32,
    pub max_us: f32,
    pub max_deg: f32,
    /// The servo is never commanded beyond this angle.
    pub limit_deg: f32,
}

/// The rig configuration a tray plan carries in its `rig` section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrayConfig {
    pub tilt_deg: f32,
    pub settle_ms: u32,
    /// The PWM period (µs): 20,000 for 50 Hz servos.
    pub period_us: f32,
    /// Outer (tray x axis) and inner (tray y axis) servo.
    pub servos: [Servo; 2],
}

/// Encoded size of a [`TrayConfig`].
pub const CONFIG_BYTES: usize = 12 + 2 * 20;

/// Servos of the usual kind: 1–2 ms pulses for ±45°, limited to ±30°.
pub const DEFAULT_SERVO: Servo = Servo {
    min_us: 1000.0,
    center_us: 1500.0,
    max_us: 2000.0,
    max_deg: 45.0,
    limit_deg: 30.0,
};

impl TrayConfig {
    pub fn new(tilt_deg: f32, settle_ms: u32, servo: Servo) -> TrayConfig {
        TrayConfig {
            tilt_deg,
            settle_ms,
            period_us: 20_000.0,
            servos: [servo, servo],
        }
    }

    pub fn encode(&self) -> [u8; CONFIG_BYTES] {
        let [a, b] = self.servos;
        let words = [
            self.tilt_deg.to_bits(),
            self.settle_ms,
            self.period_us.to_bits(),
            a.min_us.to_bits(),
            a.center_us.to_bits(),
            a.max_us.to_bits(),
            a.max_deg.to_bits(),
            a.limit_deg.to_bits(),
            b.min_us.to_bits(),
            b.center_us.to_bits(),
            b.max_us.to_bits(),
            b.max_deg.to_bits(),
            b.limit_deg.to_bits(),
        ];
        let mut out = [0u8; CONFIG_BYTES];
        for (chunk, w) in out.chunks_exact_mut(4).zip(words.iter()) {
            chunk.copy_from_slice(&w.to_le_bytes());
        }
        out
    }

    /// Reads a configuration back; `None` unless it is well formed: pulses
    /// increasing and inside the period, `0 < limit <= max <= 180°`, a tilt
    /// within the limits.
    pub fn decode(bytes: &[u8]) -> Option<TrayConfig> {
        if bytes.len() != CONFIG_BYTES {
            return None;
        }
        let mut words = [0u32; CONFIG_BYTES / 4];
        for (w, chunk) in words.iter_mut().zip(bytes.chunks_exact(4)) {
            *w = u32::from_le_bytes(chunk.try_into().ok()?);
        }
        let f = |i: usize| words.get(i).map(|w| f32::from_bits(*w));
        let servo = |k: usize| -> Option<Servo> {
            let b = 3 + 5 * k;
            Some(Servo {
                min_us: f(b)?,
                center_us: f(b + 1)?,
                max_us: f(b + 2)?,
                max_deg: f(b + 3)?,
                limit_deg: f(b + 4)?,
            })
        };
        let c = TrayConfig {
            tilt_deg: f(0)?,
            settle_ms: *words.get(1)?,
            period_us: f(2)?,
            servos: [servo(0)?, servo(1)?],
        };
        let servo_ok = |s: &Servo| {
            0.0 < s.min_us
                && s.min_us < s.center_us
                && s.center_us < s.max_us
                && s.max_us < c.period_us
                && 0.0 < s.limit_deg
                && s.limit_deg <= s.max_deg
                // An infinite range would make every pulse the centre one.
                && s.max_deg <= 180.0
                && c.tilt_deg <= s.limit_deg
        };
        let ok = c.period_us.is_finite()
            && c.tilt_deg > 0.0
            && c.tilt_deg < 90.0
            && c.servos.iter().all(servo_ok);
        ok.then_some(c)
    }
}

impl Servo {
    /// The pulse width (µs) for `deg`, or `None` beyond the limit.
    pub fn pulse_us(&self, deg: f32) -> Option<f32> {
        if !deg.is_finite() || deg > self.limit_deg || deg < -self.limit_deg {
            return None;
        }
        let span = if deg >= 0.0 {
            self.max_us - self.center_us
        } else {
            self.center_us - self.min_us
        };
        Some(self.center_us + span * deg / self.max_deg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_round_trips_and_bad_ones_are_refused() {
        let c = TrayConfig::new(10.0, 500, DEFAULT_SERVO);
        assert_eq!(TrayConfig::decode(&c.encode()), Some(c));
        assert_eq!(TrayConfig::decode(&c.encode()[1..]), None);
        let mut steep = c;
        steep.tilt_deg = 40.0;
        assert_eq!(TrayConfig::decode(&steep.encode()), None);
        let mut backwards = c;
        backwards.servos[1].min_us = 1600.0;
        assert_eq!(TrayConfig::decode(&backwards.encode()), None);
        let mut endless = c;
        endless.servos[0].max_deg = f32::INFINITY;
        assert_eq!(TrayConfig::decode(&endless.encode()), None);
    }

    #[test]
    fn pulses_follow_the_calibration_and_stop_at_the_limit() {
        let s = DEFAULT_SERVO;
        assert_eq!(s.pulse_us(0.0), Some(1500.0));
        assert_eq!(s.pulse_us(-45.0), None);
        assert_eq!(s.pulse_us(22.5), Some(1750.0));
        assert_eq!(s.pulse_us(-22.5), Some(1250.0));
        assert_eq!(s.pulse_us(30.5), None);
        assert_eq!(s.pulse_us(f32::NAN), None);
    }
}
