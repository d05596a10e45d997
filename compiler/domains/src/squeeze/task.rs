//! The `domain = "squeeze"` task file: schema and validation.

use super::prior::{self, Prior};
use super::{mechanics, SensorSpec, SqueezeTask, DEFAULT_COUNTS_PER_MM};
use crate::part;
use crate::part::PartSection;
use crate::ranges::{self, number};
use crate::source::{Pair, Source, TaskError};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    domain: String,
    name: Spanned<String>,
    part: Spanned<SqueezePart>,
    gripper: Option<Gripper>,
    sensor: Option<Spanned<SensorSection>>,
    goal: Option<Goal>,
}

/// The shared `[part]` keys ([`PartSection`]) and the prior over the
/// orientation ([`prior`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SqueezePart {
    vertices: Option<Spanned<Vec<Pair>>>,
    svg: Option<Spanned<String>>,
    center_of_mass: Option<Spanned<Pair>>,
    prior: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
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
    let span = file.part.span();
    let p = file.part.into_inner();
    let orientation = p
        .prior
        .as_ref()
        .map(|pr| prior::parse(src, pr))
        .transpose()?
        .unwrap_or_else(Prior::uniform);
    let section = Spanned::new(span, PartSection::new(p.vertices, p.svg, p.center_of_mass));
    let part = part::load(src, &section, dir)?;
    let friction =
        ranges::FRICTION.check_or(src, file.gripper.and_then(|g| g.friction).as_ref(), 0.0)?;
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
        prior: orientation,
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
    let section = s.span();
    let s = s.into_inner();
    let tol = ranges::TOLERANCE_MM.check(src, &s.tolerance_mm)?;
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
        Some(b) => ranges::BINS.check_int(src, b)? as u8,
        None => 16,
    };
    let counts_per_mm =
        ranges::COUNTS_PER_MM.check_or(src, s.counts_per_mm.as_ref(), DEFAULT_COUNTS_PER_MM)?;
    let (lo, hi) = widths;
    let top = (hi + tol) * counts_per_mm;
    if top >= f64::from(i32::MAX) {
        // Blame the larger term the file gives: the tolerance, or the
        // calibration (else the section: the part is that wide).
        let span = match &s.counts_per_mm {
            _ if tol > hi => s.tolerance_mm.span(),
            Some(c) => c.span(),
            None => section.clone(),
        };
        return Err(src.error(
            span,
            format!(
                "sensor.tolerance_mm = {} and counts_per_mm = {} put the part's greatest width plus the tolerance ({} mm) at {:.3e} counts, beyond the encoder's 32-bit range ({})",
                number(tol),
                number(counts_per_mm),
                number(hi + tol),
                top,
                i32::MAX
            ),
        ));
    }
    let bin_counts = (hi - lo) / f64::from(bins) * counts_per_mm;
    if bin_counts < 1.0 {
        let span = match (&s.bins, &s.counts_per_mm) {
            (Some(b), _) => b.span(),
            (None, Some(c)) => c.span(),
            (None, None) => section,
        };
        return Err(src.error(
            span,
            format!(
                "sensor.bins = {bins}{} splits the part's widths ({lo:.3} to {hi:.3} mm) into bins of {:.4} mm, narrower than one encoder count ({:.4} mm at counts_per_mm = {}): neighbouring thresholds would be the same count; use fewer bins",
                if s.bins.is_none() { " (the default)" } else { "" },
                (hi - lo) / f64::from(bins),
                1.0 / counts_per_mm,
                number(counts_per_mm)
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
