//! The range every number of a task file must lie in, written down once.
//! The task parsers check each value against its row here, with the file,
//! line and value; the README's table of ranges is this one (a test keeps
//! them in step). The part's own numbers are `crate::part`'s.

use crate::source::{Source, TaskError};

use toml::Spanned;

/// The largest part (mm across): beyond it, products of coordinates lose
/// the precision the checks and models rely on, or overflow.
pub const MAX_SIZE_MM: f64 = 1e6;

/// An interval of allowed values, each end closed or open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The key as a task file writes it, with its section.
    pub key: &'static str,
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_in: bool,
    pub max: f64,
    pub max_in: bool,
    pub unit: &'static str,
}

const fn closed(key: &'static str, min: f64, max: f64, unit: &'static str) -> Range {
    Range {
        key,
        min,
        min_in: true,
        max,
        max_in: true,
        unit,
    }
}

/// Above `min` (not equal), at most `max`.
const fn positive(key: &'static str, min: f64, max: f64, unit: &'static str) -> Range {
    Range {
        min_in: false,
        ..closed(key, min, max, unit)
    }
}

/// Both ends excluded.
const fn open(key: &'static str, min: f64, max: f64, unit: &'static str) -> Range {
    Range {
        min_in: false,
        max_in: false,
        ..closed(key, min, max, unit)
    }
}

/// The servo's PWM period: every pulse lies inside it.
pub const PERIOD_US: f64 = 20_000.0;

pub const FRICTION: Range = closed("gripper.friction", 0.0, 10.0, "");
// squeeze (issue 22)
pub const ANGLE_ERROR_DEG: Range = closed("gripper.angle_error_deg", 0.0, 1.0, "°");
pub const SHALLOW_MM: Range = closed("gripper.shallow_mm", 0.0, MAX_SIZE_MM, "mm");
pub const TOLERANCE_MM: Range = closed("sensor.tolerance_mm", 0.0, MAX_SIZE_MM, "mm");
pub const BINS: Range = closed("sensor.bins", 2.0, 255.0, "");
pub const COUNTS_PER_MM: Range = positive("sensor.counts_per_mm", 0.0, 1e6, "counts/mm");
pub const TRAY_WIDTH_MM: Range = positive("tray.width_mm", 0.0, MAX_SIZE_MM, "mm");
pub const TRAY_HEIGHT_MM: Range = positive("tray.height_mm", 0.0, MAX_SIZE_MM, "mm");
pub const WALL_FRICTION: Range = closed("tray.wall_friction", 0.0, 10.0, "");
pub const TILT_DEG: Range = open("tray.tilt_deg", 0.0, 90.0, "°");
pub const BOTTOM_FRICTION: Range = closed("tray.bottom_friction", 0.0, 1.0, "");
pub const BEAM_DISTANCE_MM: Range = closed("tray.beam.distance_mm", 0.0, MAX_SIZE_MM, "mm");
pub const SETTLE_MS: Range = closed("rig.settle_ms", 0.0, 60_000.0, "ms");
pub const SERVO_MIN_US: Range = open("rig.servo_min_us", 0.0, PERIOD_US, "µs");
pub const SERVO_CENTER_US: Range = open("rig.servo_center_us", 0.0, PERIOD_US, "µs");
pub const SERVO_MAX_US: Range = open("rig.servo_max_us", 0.0, PERIOD_US, "µs");
pub const SERVO_MAX_DEG: Range = positive("rig.servo_max_deg", 0.0, 180.0, "°");
pub const SERVO_LIMIT_DEG: Range = positive("rig.servo_limit_deg", 0.0, 180.0, "°");
pub const PRIOR: Range = closed("finite.prior", 0.0, 1.0, "");
pub const ACTION_PROBABILITY: Range = closed("finite.action.probabilities", 0.0, 1.0, "");
pub const SENSOR_PROBABILITY: Range = closed("finite.sensor.probabilities", 0.0, 1.0, "");
pub const PART_TOLERANCE_MM: Range = closed("part.tolerance_mm", 0.0, MAX_SIZE_MM, "mm");

/// Every row, in the README's order.
pub const RANGES: [Range; 22] = [
    FRICTION,
    ANGLE_ERROR_DEG,
    SHALLOW_MM,
    TOLERANCE_MM,
    BINS,
    COUNTS_PER_MM,
    TRAY_WIDTH_MM,
    TRAY_HEIGHT_MM,
    WALL_FRICTION,
    TILT_DEG,
    BOTTOM_FRICTION,
    BEAM_DISTANCE_MM,
    SETTLE_MS,
    SERVO_MIN_US,
    SERVO_CENTER_US,
    SERVO_MAX_US,
    SERVO_MAX_DEG,
    SERVO_LIMIT_DEG,
    PRIOR,
    ACTION_PROBABILITY,
    SENSOR_PROBABILITY,
    PART_TOLERANCE_MM,
];

/// A number as a message shows it: plain, or in exponent form when huge
/// or tiny (`1e308`, not 309 digits).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x.is_finite() && a != 0.0 && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Range {
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.min_in {
            x >= self.min
        } else {
            x > self.min
        };
        let below = if self.max_in {
            x <= self.max
        } else {
            x < self.max
        };
        x.is_finite() && above && below
    }

    /// The range in words: `from 0 to 10`, `above 0 and at most 180°`.
    pub fn describe(&self) -> String {
        let lo = number(self.min);
        let hi = number(self.max);
        let unit = match self.unit {
            "" => String::new(),
            u if u.starts_with('°') => u.to_string(),
            u => format!(" {u}"),
        };
        match (self.min_in, self.max_in) {
            (true, true) => format!("from {lo} to {hi}{unit}"),
            (false, true) => format!("above {lo} and at most {hi}{unit}"),
            (true, false) => format!("at least {lo} and below {hi}{unit}"),
            (false, false) => format!("above {lo} and below {hi}{unit}"),
        }
    }

    /// The README's way of writing the range: `[0, 10]`, `(0, 90)`.
    pub fn interval(&self) -> String {
        format!(
            "{}{}, {}{}",
            if self.min_in { '[' } else { '(' },
            number(self.min),
            number(self.max),
            if self.max_in { ']' } else { ')' }
        )
    }

    /// The message for `x`, out of this range.
    pub fn message(&self, x: f64) -> String {
        self.message_as(x, &number(x))
    }

    /// As `message`, with the value shown as the file wrote it.
    fn message_as(&self, x: f64, shown: &str) -> String {
        let what = if x.is_finite() {
            "out of range"
        } else {
            "not a finite number"
        };
        // Sizes far too large are most often in another unit.
        let hint = if self.unit == "mm" && x.is_finite() && x > self.max {
            " (are the sizes in mm?)"
        } else {
            ""
        };
        format!(
            "{} = {shown} is {what}: it must be {}{hint}",
            self.key,
            self.describe()
        )
    }

    /// `v` if it is in range, else an error at its own line and column.
    pub fn check(&self, src: &Source, v: &Spanned<f64>) -> Result<f64, TaskError> {
        let x = *v.get_ref();
        if self.contains(x) {
            Ok(x)
        } else {
            Err(src.error(v.span(), self.message(x)))
        }
    }

    /// An optional key: its value checked, or `default`.
    pub fn check_or(
        &self,
        src: &Source,
        v: Option<&Spanned<f64>>,
        default: f64,
    ) -> Result<f64, TaskError> {
        v.map_or(Ok(default), |v| self.check(src, v))
    }

    /// An integer key (TOML integers are `i64`).
    pub fn check_int(&self, src: &Source, v: &Spanned<i64>) -> Result<i64, TaskError> {
        let x = *v.get_ref();
        if self.contains(x as f64) {
            Ok(x)
        } else {
            Err(src.error(v.span(), self.message_as(x as f64, &x.to_string())))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_non_finite_values() {
        assert!(TILT_DEG.contains(45.0) && !TILT_DEG.contains(90.0) && !TILT_DEG.contains(0.0));
        assert!(FRICTION.contains(0.0) && FRICTION.contains(10.0));
        for r in RANGES {
            assert!(
                !r.contains(f64::INFINITY) && !r.contains(f64::NAN),
                "{}",
                r.key
            );
            assert!(!r.contains(1e308), "{}", r.key);
        }
        assert_eq!(
            SERVO_MAX_DEG.message(1e308),
            "rig.servo_max_deg = 1e308 is out of range: it must be above 0 and at most 180°"
        );
        assert_eq!(
            SERVO_MAX_DEG.message(f64::INFINITY).split(':').next(),
            Some("rig.servo_max_deg = inf is not a finite number")
        );
    }
}
