//! Log text for actions and sensors, without floating-point formatting
//! (which would cost a controller several KiB of flash): angles as
//! thousandths of a degree, probabilities as ten-thousandths.

use core::fmt::{self, Write};
use gwn_runtime::{Action, End, Sensor};

/// `rad` as degrees with three decimals.
pub struct Degrees(pub f32);

impl fmt::Display for Degrees {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Saturating cast: a non-finite angle prints as 0.
        let md = (self.0 * (180_000.0 / core::f32::consts::PI)) as i32;
        let sign = if md < 0 { "-" } else { "" };
        let md = md.unsigned_abs();
        write!(f, "{sign}{}.{:03}", md / 1000, md % 1000)
    }
}

/// A length in mm with three decimals.
pub struct Millimetres(pub f32);

impl fmt::Display for Millimetres {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Saturating cast: a non-finite length prints as 0.
        let um = (self.0 * 1000.0) as i32;
        let sign = if um < 0 { "-" } else { "" };
        let um = um.unsigned_abs();
        write!(f, "{sign}{}.{:03}", um / 1000, um % 1000)
    }
}

/// A probability in `[0, 1]` with four decimals (`0.9500`).
pub struct Probability(pub f64);

impl fmt::Display for Probability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Integer arithmetic: no soft-float on a single-precision FPU.
        let t = gwn_runtime::table::scaled(self.0, 10_000);
        write!(f, "{}.{:04}", t / 10_000, t % 10_000)
    }
}

pub fn action(out: &mut impl Write, a: Action) -> fmt::Result {
    match a {
        Action::Finite { index } => write!(out, "act #{index}"),
        Action::Squeeze { angle } => write!(out, "squeeze {}°", Degrees(angle)),
        Action::Tilt { azimuth } => write!(out, "tilt {}°", Degrees(azimuth)),
        Action::Open => write!(out, "open"),
        Action::MoveBeam { beam, distance_mm } => {
            write!(out, "move beam {beam} to {} mm", Millimetres(distance_mm))
        }
    }
}

pub fn sensor(out: &mut impl Write, s: Sensor) -> fmt::Result {
    match s {
        Sensor::Finite { index, .. } => write!(out, "sense #{index}"),
        Sensor::Separation { bins, .. } => write!(out, "separation/{bins}"),
        Sensor::Beam { index } => write!(out, "beam {index}"),
    }
}

/// The log line of one step of run `run` that ended at `steps` steps:
/// `run R step S nN: act …`, `… sense … read V`, and at the end `run R:
/// goal G in S steps`, `run R: hopes goal G (p 0.9500) in S steps` or `run
/// R: gave up in S steps`.
pub fn step(
    out: &mut impl Write,
    run: u16,
    steps: u32,
    node: u16,
    step: &gwn_runtime::Step,
) -> fmt::Result {
    match *step {
        gwn_runtime::Step::Acted { action, .. } => {
            write!(out, "run {run} step {steps} n{node}: ")?;
            self::action(out, action)
        }
        gwn_runtime::Step::Sensed {
            sensor, reading, ..
        } => {
            write!(out, "run {run} step {steps} n{node}: ")?;
            self::sensor(out, sensor)?;
            write!(out, " read {reading}")
        }
        gwn_runtime::Step::Finished(o) => match o.end {
            End::Certain => write!(out, "run {run}: goal {} in {} steps", o.goal, o.steps),
            End::Hopeful { probability } => write!(
                out,
                "run {run}: hopes goal {} (p {}) in {} steps",
                o.goal,
                Probability(probability),
                o.steps
            ),
            End::GiveUp => write!(out, "run {run}: gave up in {} steps", o.steps),
        },
    }
}

/// How a squeeze plan's goal `goal` holds the part (the jaws' angle in
/// its frame), from the plan's gripper section.
pub fn grasp(plan: &gwn_runtime::Plan<'_>, goal: u16) -> Option<f32> {
    gwn_runtime::gripper::GripperConfig::decode(plan.rig_config())?.grasp(goal)
}

/// The end of a finished run's log line: how the part is held, which
/// part it is and what the run calibrated, where the plan says.
pub fn held(out: &mut impl Write, plan: &gwn_runtime::Plan<'_>, goal: u16) -> fmt::Result {
    if let Some(a) = grasp(plan, goal) {
        write!(
            out,
            ", held with the jaws at {}° in the part's frame",
            Degrees(a)
        )?;
    }
    identity(out, plan, goal)
}

/// `, part NAME` and `, beam B at LO to HI mm` or `, encoder offset LO to
/// HI mm`: what the plan's identity section says goal `goal` holds.
pub fn identity(out: &mut impl Write, plan: &gwn_runtime::Plan<'_>, goal: u16) -> fmt::Result {
    use gwn_runtime::table::Calibration;
    let Some(info) = plan.goal_info(goal) else {
        return Ok(());
    };
    if let Some(name) = info.part.and_then(|p| plan.part_name(p)) {
        write!(out, ", part {name}")?;
    }
    match info.calibration {
        Some(Calibration::Beam { beam, lo_mm, hi_mm }) => write!(
            out,
            ", beam {beam} at {} to {} mm",
            Millimetres(lo_mm),
            Millimetres(hi_mm)
        ),
        Some(Calibration::Offset { lo_mm, hi_mm }) => write!(
            out,
            ", encoder offset {} to {} mm",
            Millimetres(lo_mm),
            Millimetres(hi_mm)
        ),
        None => Ok(()),
    }
}

/// The log line of a run's fault.
pub fn fault<E: gwn_runtime::RigError>(
    out: &mut impl Write,
    run: u16,
    node: u16,
    f: &gwn_runtime::Fault<E>,
) -> fmt::Result {
    write!(out, "run {run}: fault {} at n{node}", f.code())?;
    if let gwn_runtime::Fault::Unsafe { .. } = f {
        write!(out, ", and the safe state failed")?;
    }
    Ok(())
}
