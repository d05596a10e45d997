//! The tray rig itself (feature `tray`): servos on `embedded-hal` PWM
//! moved in step along [`InStep`] paths, beam pins, the settle delay, and a
//! [`BeamStage`] for beams a plan moves.

use super::path::InStep;
use super::{Servo, TrayConfig};
use crate::code::{Code, RigError};
use crate::exec::Rig;
use crate::table::{Action, Reading, Sensor};
use embedded_hal::delay::DelayNs;
use embedded_hal::digital::{self, InputPin};
use embedded_hal::pwm::{self, SetDutyCycle};
use nalgebra::ComplexField;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrayError {
    /// The plan asked for something this rig does not do.
    NotATrayRecord,
    /// A beam the rig does not have.
    NoSuchBeam(u16),
    /// A tilt would take servo `servo` (0 outer, 1 inner) beyond its limit.
    BeyondLimit {
        servo: u8,
    },
    Pwm(pwm::ErrorKind),
    Pin(digital::ErrorKind),
    /// The beam stage failed to move beam `beam`.
    Stage {
        beam: u16,
    },
}

impl RigError for TrayError {
    fn code(&self) -> Code {
        match self {
            TrayError::NotATrayRecord | TrayError::NoSuchBeam(_) => Code::NotForRig,
            TrayError::BeyondLimit { .. } => Code::BeyondLimit,
            TrayError::Pwm(_) | TrayError::Pin(_) | TrayError::Stage { .. } => Code::IoError,
        }
    }
}

/// What moves configurable beams (`Action::MoveBeam`): a linear stage
/// per beam, or one carriage for several. It returns once the beam is in
/// place.
pub trait BeamStage {
    /// Moves beam `beam` to `distance_mm` from its wall.
    fn move_beam(&mut self, beam: u16, distance_mm: f32) -> Result<(), TrayError>;
}

/// A rig whose beams are all fixed: a plan that moves one is not for it.
#[derive(Clone, Copy, Debug, Default)]
pub struct FixedBeams;

impl BeamStage for FixedBeams {
    fn move_beam(&mut self, _beam: u16, _distance_mm: f32) -> Result<(), TrayError> {
        Err(TrayError::NotATrayRecord)
    }
}

/// The rig: servos `outer` and `inner`, `N` beam pins, a delay, and the
/// stage that moves beams (none by default).
pub struct TrayRig<A, B, P, D, const N: usize, M = FixedBeams> {
    pub outer: A,
    pub inner: B,
    pub beams: [P; N],
    pub delay: D,
    pub config: TrayConfig,
    pub stage: M,
    /// The azimuth of the tilt the servos were last sent to, unless they
    /// were last sent to level.
    tilted: Option<f32>,
}

fn drive<S: SetDutyCycle>(
    servo: &mut S,
    cal: &Servo,
    period_us: f32,
    deg: f32,
    k: u8,
) -> Result<(), TrayError> {
    let pulse = cal
        .pulse_us(deg)
        .ok_or(TrayError::BeyondLimit { servo: k })?;
    let max = f32::from(servo.max_duty_cycle());
    let duty = ComplexField::round(max * pulse / period_us).clamp(0.0, max) as u16;
    servo
        .set_duty_cycle(duty)
        .map_err(|e| TrayError::Pwm(pwm::Error::kind(&e)))
}

impl<A, B, P, D, const N: usize> TrayRig<A, B, P, D, N>
where
    A: SetDutyCycle,
    B: SetDutyCycle,
    P: InputPin,
    D: DelayNs,
{
    /// A rig whose tray is level (as after power-up or its safe state),
    /// with fixed beams.
    pub fn new(outer: A, inner: B, beams: [P; N], delay: D, config: TrayConfig) -> Self {
        TrayRig {
            outer,
            inner,
            beams,
            delay,
            config,
            stage: FixedBeams,
            tilted: None,
        }
    }

    /// The same rig with `stage` moving its configurable beams.
    pub fn with_stage<M: BeamStage>(self, stage: M) -> TrayRig<A, B, P, D, N, M> {
        TrayRig {
            outer: self.outer,
            inner: self.inner,
            beams: self.beams,
            delay: self.delay,
            config: self.config,
            stage,
            tilted: self.tilted,
        }
    }
}

impl<A, B, P, D, const N: usize, M> TrayRig<A, B, P, D, N, M>
where
    A: SetDutyCycle,
    B: SetDutyCycle,
    P: InputPin,
    D: DelayNs,
{
    /// Sets both servos to gimbal angles (degrees), refusing before either
    /// moves if one is beyond its limit.
    pub fn set_angles(&mut self, a_deg: f32, b_deg: f32) -> Result<(), TrayError> {
        let [ca, cb] = self.config.servos;
        for (k, (cal, deg)) in [(ca, a_deg), (cb, b_deg)].iter().enumerate() {
            if cal.pulse_us(*deg).is_none() {
                return Err(TrayError::BeyondLimit { servo: k as u8 });
            }
        }
        let period = self.config.period_us;
        drive(&mut self.outer, &ca, period, a_deg, 0)?;
        drive(&mut self.inner, &cb, period, b_deg, 1)
    }

    /// Sends the servos along `path`, waiting after each set-point.
    fn follow(&mut self, path: InStep) -> Result<(), TrayError> {
        for p in path {
            self.set_angles(p.a_deg, p.b_deg)?;
            self.delay.delay_us(p.wait_us);
        }
        Ok(())
    }
}

impl<A, B, P, D, const N: usize, M> Rig for TrayRig<A, B, P, D, N, M>
where
    A: SetDutyCycle,
    B: SetDutyCycle,
    P: InputPin,
    D: DelayNs,
    M: BeamStage,
{
    type Error = TrayError;

    fn act(&mut self, action: Action) -> Result<(), TrayError> {
        let azimuth = match action {
            Action::Tilt { azimuth } => azimuth,
            Action::MoveBeam { beam, distance_mm } => {
                if usize::from(beam) >= N {
                    return Err(TrayError::NoSuchBeam(beam));
                }
                return self.stage.move_beam(beam, distance_mm);
            }
            Action::Finite { .. } | Action::Squeeze { .. } | Action::Open => {
                return Err(TrayError::NotATrayRecord)
            }
        };
        let tilt = self.config.tilt_deg;
        // Refuse before anything moves: the path's last set-point is its
        // largest.
        let (a, b) = InStep::new(azimuth, 0.0, tilt, self.config.period_us).end();
        let [ca, cb] = self.config.servos;
        for (k, (cal, deg)) in [(ca, a), (cb, b)].iter().enumerate() {
            if cal.pulse_us(*deg).is_none() {
                return Err(TrayError::BeyondLimit { servo: k as u8 });
            }
        }
        // Level first: gravity then turns from the last tilt to this one
        // through zero, never through the azimuths between them, where the
        // part at rest could move in ways no model of a tilt predicts.
        if let Some(last) = self.tilted {
            self.follow(InStep::new(last, tilt, 0.0, self.config.period_us))?;
            self.tilted = None;
            self.delay.delay_ms(self.config.settle_ms);
        }
        self.follow(InStep::new(azimuth, 0.0, tilt, self.config.period_us))?;
        self.tilted = Some(azimuth);
        self.delay.delay_ms(self.config.settle_ms);
        Ok(())
    }

    fn sense(&mut self, sensor: Sensor) -> Result<Reading, TrayError> {
        let Sensor::Beam { index } = sensor else {
            return Err(TrayError::NotATrayRecord);
        };
        let pin = self
            .beams
            .get_mut(usize::from(index))
            .ok_or(TrayError::NoSuchBeam(index))?;
        let high = pin
            .is_high()
            .map_err(|e| TrayError::Pin(digital::Error::kind(&e)))?;
        Ok(Reading::from(high))
    }

    /// Levels the tray at once (not along a path: this is the way out of
    /// a fault).
    fn safe_state(&mut self) -> Result<(), TrayError> {
        self.set_angles(0.0, 0.0)?;
        self.tilted = None;
        Ok(())
    }
}
