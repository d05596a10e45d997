//! The `domain = "squeeze"` task file: schema and validation.

use super::{mechanics, SensorSpec, SqueezeTask, DEFAULT_COUNTS_PER_MM};
use crate::part;
use crate::part::PartSection;
use crate::source::{Source, TaskError};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    domain: String,
    name: Spanned<String>,
    part: Spanned<PartSection>,
    gripper: Option<Gripper>,
    sensor: Option<Spanned<SensorSection>>,
    goal: Option<Goal>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Gripper {
    friction: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorSection {
    tolerance_mm: Spanned<f64>,
    bins: Option<Spanned<i64>>,
    resolution: Option<Spanned<String>>,
    counts_per_mm: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Goal {
    kind: Spanned<String>,
    release: Option<bool>,
}

pub fn parse(src: &Source) -> Result<SqueezeTask, TaskError> {
    let file: File = src.parse()?;
    let dir = src.file.parent().unwrap_or(std::path::Path::new("."));
    let part = part::load(src, &file.part, dir)?;
    let friction = match file.gripper.and_then(|g| g.friction) {
        Some(f) if !f.get_ref().is_finite() || *f.get_ref() < 0.0 || *f.get_ref() > 10.0 => {
            return Err(src.error(f.span(), "gripper.friction must be a number from 0 to 10"));
        }
        Some(f) => *f.get_ref(),
        None => 0.0,
    };
    if let Some(g) = &file.goal {
        if g.kind.get_ref() != "orientation" {
            return Err(src.error(g.kind.span(), format!("goal.kind \"{}\" is not known here; the squeeze domain's goal is \"orientation\"", g.kind.get_ref())));
        }
    }
    let period = mechanics::period(part.symmetry);
    let widths = mechanics::Diameter::new(&part.hull, period).range();
    let sensor = file
        .sensor
        .map(|s| sensor_spec(src, s, widths))
        .transpose()?;
    Ok(SqueezeTask {
        name: file.name.into_inner(),
        period,
        part,
        friction,
        sensor,
        release: file.goal.as_ref().and_then(|g| g.release).unwrap_or(false),
    })
}

/// `widths`: the part's least and greatest width, which the encoder's
/// counts must hold and the bins divide.
fn sensor_spec(
    src: &Source,
    s: Spanned<SensorSection>,
    widths: (f64, f64),
) -> Result<SensorSpec, TaskError> {
    let s = s.into_inner();
    let tol = *s.tolerance_mm.get_ref();
    if !tol.is_finite() || tol < 0.0 {
        return Err(src.error(
            s.tolerance_mm.span(),
            "sensor.tolerance_mm must be a finite number >= 0",
        ));
    }
    let variable = match &s.resolution {
        None => false,
        Some(r) if r.get_ref() == "fixed" => false,
        Some(r) if r.get_ref() == "variable" => true,
        Some(r) => {
            return Err(src.error(
                r.span(),
                format!(
                    "sensor.resolution must be \"fixed\" or \"variable\", not \"{}\"",
                    r.get_ref()
                ),
            ))
        }
    };
    let bins = match &s.bins {
        Some(b) if !(2..=255).contains(b.get_ref()) => {
            return Err(src.error(b.span(), "sensor.bins must be from 2 to 255"));
        }
        Some(b) => *b.get_ref() as u8,
        None => 16,
    };
    let counts_per_mm = match &s.counts_per_mm {
        Some(c) if !c.get_ref().is_finite() || *c.get_ref() <= 0.0 => {
            return Err(src.error(c.span(), "sensor.counts_per_mm must be a positive number"));
        }
        Some(c) => *c.get_ref(),
        None => DEFAULT_COUNTS_PER_MM,
    };
    let (lo, hi) = widths;
    let top = (hi + tol) * counts_per_mm;
    if top >= f64::from(i32::MAX) {
        let span = s.counts_per_mm.as_ref().map_or(0..0, |c| c.span());
        return Err(src.error(
            span,
            format!(
                "sensor.counts_per_mm = {counts_per_mm} puts the part's greatest width ({hi:.3} mm) at {top:.3e} counts, beyond the encoder's 32-bit range ({})",
                i32::MAX
            ),
        ));
    }
    let bin_counts = (hi - lo) / f64::from(bins) * counts_per_mm;
    if bin_counts < 1.0 {
        let span = s.bins.as_ref().map_or(0..0, |b| b.span());
        return Err(src.error(
            span,
            format!(
                "sensor.bins = {bins} splits the part's widths ({lo:.3} to {hi:.3} mm) into bins of {:.4} mm, narrower than one encoder count ({:.4} mm at counts_per_mm = {counts_per_mm}): neighbouring thresholds would be the same count; use fewer bins",
                (hi - lo) / f64::from(bins),
                1.0 / counts_per_mm
            ),
        ));
    }
    Ok(SensorSpec {
        tolerance_mm: tol,
        bins,
        variable,
        counts_per_mm,
    })
}
