//! The `domain = "squeeze"` task file: schema and validation.

use super::prior::{self, Prior};
use super::several::{GoalKind, SeveralTask, Shape};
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
    part: Spanned<part::Entries<SqueezePart>>,
    gripper: Option<Gripper>,
    sensor: Option<Spanned<SensorSection>>,
    goal: Option<Goal>,
}

/// The shared `[part]` keys ([`PartSection`]), those that name a part
/// among several, and the prior over the orientation ([`prior`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SqueezePart {
    vertices: Option<Spanned<Vec<Pair>>>,
    svg: Option<Spanned<String>>,
    outline: Option<Spanned<String>>,
    center_of_mass: Option<Spanned<Pair>>,
    prior: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
    name: Option<Spanned<String>>,
    mirror: Option<Spanned<bool>>,
    tolerance_mm: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Gripper {
    friction: Option<Spanned<f64>>,
    angle_error_deg: Option<Spanned<f64>>,
    shallow_mm: Option<Spanned<f64>>,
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

/// A squeeze task: one part as before issue 21 ([`SqueezeTask`]), or
/// several ([`SeveralTask`]).
pub fn parse_any(src: &Source) -> Result<Box<dyn crate::task::Task>, TaskError> {
    let File {
        name,
        part,
        gripper,
        sensor,
        goal,
        ..
    } = src.parse()?;
    let dir = src.file.parent().unwrap_or(std::path::Path::new("."));
    let whole = part.span();
    let mut entries = part.into_inner().into_vec(whole);
    let sections: Vec<Spanned<PartSection>> = entries
        .iter_mut()
        .map(|e| {
            let span = e.span();
            let p = e.get_mut();
            let section =
                PartSection::new(p.vertices.take(), p.svg.take(), p.center_of_mass.take())
                    .with_identity(p.name.take(), p.mirror.take(), p.tolerance_mm.take())
                    .with_outline(p.outline.take());
            Spanned::new(span, section)
        })
        .collect();
    let catalog = part::load_all(src, &sections, dir)?;
    if let Some(one) = catalog.single() {
        let p = entries.pop().map(Spanned::into_inner);
        let prior = p.and_then(|p| p.prior);
        let one = one.clone();
        return Ok(Box::new(single(
            src, name, one, prior, gripper, sensor, goal,
        )?));
    }
    let keys = Keys {
        name,
        gripper,
        sensor,
        goal,
    };
    let several = several_task(src, keys, &entries, &sections, &catalog)?;
    Ok(Box::new(several))
}

/// The one-part task, as it was parsed before several parts existed.
pub fn parse(src: &Source) -> Result<SqueezeTask, TaskError> {
    let file: File = src.parse()?;
    let dir = src.file.parent().unwrap_or(std::path::Path::new("."));
    let whole = file.part.span();
    let mut entries = file.part.into_inner().into_vec(whole);
    if entries.len() != 1 {
        let span = entries.get(1).map_or(0..0, Spanned::span);
        return Err(src.error(
            span,
            "this task names several parts; plan it with `gwn plan`, which takes [[part]] entries",
        ));
    }
    let e = entries.remove(0);
    let span = e.span();
    let p = e.into_inner();
    let section = Spanned::new(
        span,
        PartSection::new(p.vertices, p.svg, p.center_of_mass).with_outline(p.outline),
    );
    let part = part::load(src, &section, dir)?;
    single(
        src,
        file.name,
        part,
        p.prior,
        file.gripper,
        file.sensor,
        file.goal,
    )
}

fn single(
    src: &Source,
    name: Spanned<String>,
    part: crate::part::Part,
    prior: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
    gripper: Option<Gripper>,
    sensor: Option<Spanned<SensorSection>>,
    goal: Option<Goal>,
) -> Result<SqueezeTask, TaskError> {
    let orientation = prior
        .as_ref()
        .map(|pr| prior::parse(src, pr))
        .transpose()?
        .unwrap_or_else(Prior::uniform);
    let friction =
        ranges::FRICTION.check_or(src, gripper.as_ref().and_then(|g| g.friction.as_ref()), 0.0)?;
    let contact = contact(src, gripper.as_ref())?;
    if let Some(g) = &goal {
        if g.kind.get_ref() != "orientation" {
            return Err(src.error(g.kind.span(), format!("goal.kind \"{}\" is not known here; the squeeze domain's goal is \"orientation\"", g.kind.get_ref())));
        }
    }
    let period = mechanics::period(part.symmetry);
    let widths = mechanics::Diameter::new(&part.hull, period).range();
    let sensor = sensor.map(|s| sensor_spec(src, s, widths)).transpose()?;
    Ok(SqueezeTask {
        name: name.into_inner(),
        period,
        part,
        friction,
        sensor,
        prior: orientation,
        release: goal.as_ref().and_then(|g| g.release).unwrap_or(false),
        contact,
    })
}

/// `[gripper] angle_error_deg` and `shallow_mm` ([`mechanics::Contact`]).
fn contact(src: &Source, g: Option<&Gripper>) -> Result<mechanics::Contact, TaskError> {
    let e = ranges::ANGLE_ERROR_DEG.check_or(
        src,
        g.and_then(|g| g.angle_error_deg.as_ref()),
        mechanics::DEFAULT_ANGLE_ERROR_DEG,
    )?;
    let shallow_mm = g
        .and_then(|g| g.shallow_mm.as_ref())
        .map(|s| ranges::SHALLOW_MM.check(src, s))
        .transpose()?;
    Ok(mechanics::Contact {
        shallow_mm,
        angle_error: e.to_radians(),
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

/// A task of several parts (or one with a mirror image): frictionless,
/// without a prior or a tolerance (documented limits), with the goal
/// kinds of [`GoalKind`].
/// The file's keys beside `[part]`.
struct Keys {
    name: Spanned<String>,
    gripper: Option<Gripper>,
    sensor: Option<Spanned<SensorSection>>,
    goal: Option<Goal>,
}

/// Several parts are planned for an exact wrist and the default
/// shallow-wall rule: the `[gripper]` keys that say otherwise are refused.
fn exact_wrist_only(src: &Source, g: Option<&Gripper>) -> Result<(), TaskError> {
    if let Some(e) = g.and_then(|g| g.angle_error_deg.as_ref()) {
        if ranges::ANGLE_ERROR_DEG.check(src, e)? > 0.0 {
            return Err(src.error(e.span(), format!("gripper.angle_error_deg = {}: a squeeze task with several parts (or a mirror image) is planned for an exact wrist; set gripper.angle_error_deg = 0 or name one part", number(*e.get_ref()))));
        }
    }
    if let Some(s) = g.and_then(|g| g.shallow_mm.as_ref()) {
        return Err(src.error(s.span(), "gripper.shallow_mm: a squeeze task with several parts (or a mirror image) uses the default shallow-wall rule (0.1% of each part's largest width)"));
    }
    Ok(())
}

fn several_task(
    src: &Source,
    file: Keys,
    entries: &[Spanned<SqueezePart>],
    sections: &[Spanned<PartSection>],
    catalog: &part::Catalog,
) -> Result<SeveralTask, TaskError> {
    for e in entries {
        if let Some(p) = &e.get_ref().prior {
            return Err(src.error(p.span(), "part.prior is for a task of one part; with several parts (or a mirror image) every orientation of every part is taken as possible"));
        }
    }
    exact_wrist_only(src, file.gripper.as_ref())?;
    let friction = file.gripper.and_then(|g| g.friction);
    if let Some(f) = &friction {
        if ranges::FRICTION.check(src, f)? > 0.0 {
            return Err(src.error(f.span(), format!("gripper.friction = {}: a squeeze task with several parts (or a mirror image) is planned without friction only; set gripper.friction = 0 or name one part", number(*f.get_ref()))));
        }
    }
    let kind = match &file.goal {
        None => GoalKind::IdentifyOrientation,
        Some(g) => GoalKind::parse(g.kind.get_ref()).ok_or_else(|| {
            src.error(g.kind.span(), format!("goal.kind \"{}\" is not known here; with several parts it is \"identify\", \"orientation\" or \"identify+orientation\" (the default)", g.kind.get_ref()))
        })?,
    };
    let tolerance = sections.iter().find_map(|s| {
        s.get_ref()
            .tolerance_mm
            .as_ref()
            .filter(|t| *t.get_ref() > 0.0)
    });
    if let (Some(t), true) = (tolerance, kind.oriented()) {
        return Err(src.error(t.span(), format!("part.tolerance_mm: a squeeze task plans for tolerances with goal.kind = \"identify\" only (its variants' grasps differ, so a goal cannot name one); this task's kind is \"{}\"", kind.name())));
    }
    let shape = |v: &part::Variant| Shape {
        name: catalog.identities[v.identity].name.clone(),
        identity: v.identity,
        period: mechanics::period(v.part.symmetry),
        part: v.part.clone(),
    };
    let shapes: Vec<Shape> = catalog
        .variants
        .iter()
        .filter(|v| v.planned)
        .map(shape)
        .collect();
    let held: Vec<Shape> = (0..catalog.identities.len())
        .flat_map(|i| {
            catalog
                .held_out(i, HELD_OUT, 21)
                .into_iter()
                .map(move |part| part::Variant {
                    identity: i,
                    part,
                    planned: false,
                })
        })
        .map(|v| shape(&v))
        .collect();
    let widths = shapes.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
        let (a, b) = mechanics::Diameter::new(&s.part.hull, s.period).range();
        (lo.min(a), hi.max(b))
    });
    let sensor = file
        .sensor
        .map(|s| sensor_spec(src, s, widths))
        .transpose()?;
    let release = file.goal.as_ref().and_then(|g| g.release).unwrap_or(false);
    Ok(SeveralTask::new(
        file.name.into_inner(),
        shapes,
        sensor,
        kind,
        release,
        catalog.confusable(),
    )
    .with_held_out(held))
}

/// Outlines per part, within its tolerance, that `verify` follows beside
/// those planned with.
pub const HELD_OUT: usize = 8;
