//! Log text for actions and sensors, without floating-point formatting
//! (which would cost a controller several KiB of flash): angles as
//! thousandths of a degree.

use core::fmt::{self, Write};
use gwn_runtime::{Action, Sensor};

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

pub fn action(out: &mut impl Write, a: Action) -> fmt::Result {
    match a {
        Action::Finite { index } => write!(out, "act #{index}"),
        Action::Squeeze { angle } => write!(out, "squeeze {}°", Degrees(angle)),
        Action::Tilt { azimuth } => write!(out, "tilt {}°", Degrees(azimuth)),
        Action::Open => write!(out, "open"),
        _ => write!(out, "action"),
    }
}

pub fn sensor(out: &mut impl Write, s: Sensor) -> fmt::Result {
    match s {
        Sensor::Finite { index, .. } => write!(out, "sense #{index}"),
        Sensor::Separation { bins, .. } => write!(out, "separation/{bins}"),
        Sensor::Beam { index } => write!(out, "beam {index}"),
        _ => write!(out, "sensor"),
    }
}
