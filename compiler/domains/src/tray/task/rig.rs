//! The `[rig]` section of a tray task: servo calibration and settle time.

use super::RigSection;
use crate::ranges::{self, number, Range};
use crate::source::{Source, TaskError};
use gwn_runtime::tray::{Servo, TrayConfig, DEFAULT_SERVO};
use toml::Spanned;

/// A rig key's value and where an error about it points: the key's own
/// place, or where the calibration is given when the file leaves it out.
struct Key {
    range: Range,
    value: f64,
    at: Option<std::ops::Range<usize>>,
}

impl Key {
    fn name(&self) -> &str {
        self.range.key.trim_start_matches("rig.")
    }
}

pub(super) fn rig_config(
    src: &Source,
    r: Option<&Spanned<RigSection>>,
    tilt_deg: f64,
    tilt_at: Option<&Spanned<f64>>,
    tray_at: std::ops::Range<usize>,
) -> Result<TrayConfig, TaskError> {
    let d = DEFAULT_SERVO;
    let section = r.map_or(tray_at.clone(), |r| r.span());
    let r = r.map(|r| r.get_ref());
    let key = |range: Range, v: Option<&Spanned<f64>>, default: f32| -> Result<Key, TaskError> {
        Ok(Key {
            range,
            value: range.check_or(src, v, f64::from(default))?,
            at: v.map(|v| v.span()),
        })
    };
    let min = key(
        ranges::SERVO_MIN_US,
        r.and_then(|r| r.servo_min_us.as_ref()),
        d.min_us,
    )?;
    let center = key(
        ranges::SERVO_CENTER_US,
        r.and_then(|r| r.servo_center_us.as_ref()),
        d.center_us,
    )?;
    let max = key(
        ranges::SERVO_MAX_US,
        r.and_then(|r| r.servo_max_us.as_ref()),
        d.max_us,
    )?;
    let max_deg = key(
        ranges::SERVO_MAX_DEG,
        r.and_then(|r| r.servo_max_deg.as_ref()),
        d.max_deg,
    )?;
    let limit = key(
        ranges::SERVO_LIMIT_DEG,
        r.and_then(|r| r.servo_limit_deg.as_ref()),
        d.limit_deg,
    )?;
    let settle_ms = match r.and_then(|r| r.settle_ms.as_ref()) {
        Some(s) => ranges::SETTLE_MS.check_int(src, s)? as u32,
        None => 500,
    };
    let tilt = Key {
        range: ranges::TILT_DEG,
        value: tilt_deg,
        at: tilt_at.map(|t| t.span()),
    };
    let pairs = [
        (&min, &center, "below"),
        (&center, &max, "below"),
        (&limit, &max_deg, "at most"),
        (&tilt, &limit, "at most"),
    ];
    in_order(src, pairs, section.clone())?;
    let servo = Servo {
        min_us: min.value as f32,
        center_us: center.value as f32,
        max_us: max.value as f32,
        max_deg: max_deg.value as f32,
        limit_deg: limit.value as f32,
    };
    let config = TrayConfig::new(tilt_deg as f32, settle_ms, servo);
    if TrayConfig::decode(&config.encode()).is_some() {
        return Ok(config);
    }
    // Only values too close to tell apart in f32 get here.
    Err(src.error(
        section,
        format!(
            "the rig calibration does not hold in the controller's 32-bit numbers: pulses {} < {} < {} µs, 0 < servo_limit_deg ({}) <= servo_max_deg ({}), tray.tilt_deg ({}) within the limit",
            servo.min_us, servo.center_us, servo.max_us, servo.limit_deg, servo.max_deg, tilt_deg
        ),
    ))
}

/// Each pair of keys in order (`how`: "below" or "at most"); an error
/// points at the key of the pair that the file gives (the later one if
/// both), else at the `section`.
fn in_order(
    src: &Source,
    pairs: [(&Key, &Key, &str); 4],
    section: std::ops::Range<usize>,
) -> Result<(), TaskError> {
    for (a, b, how) in pairs {
        let ok = if how == "below" {
            a.value < b.value
        } else {
            a.value <= b.value
        };
        if !ok {
            let at = b.at.clone().or(a.at.clone()).unwrap_or(section.clone());
            let given = |k: &Key| if k.at.is_some() { "" } else { " (the default)" };
            return Err(src.error(
                at,
                format!(
                    "the rig calibration does not hold: {} = {}{} must be {how} {} = {}{}",
                    a.name(),
                    number(a.value),
                    given(a),
                    b.name(),
                    number(b.value),
                    given(b)
                ),
            ));
        }
    }
    Ok(())
}
