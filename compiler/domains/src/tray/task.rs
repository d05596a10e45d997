//! The `domain = "tray"` task file: schema and validation.

use super::mechanics::{Wall, WALLS};
use super::placement::{Placement, When};
use super::several::SetPart;
use super::{Beam, GoalKind, Goals, SetGoal, TraySet, TrayTask};
use crate::part::{self, PartSection};
use crate::ranges::{self, number};
use crate::source::{Pair, Source, TaskError};
use crate::task::Task;
use serde::Deserialize;
use toml::Spanned;

mod rig;
use rig::rig_config;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    domain: String,
    name: Spanned<String>,
    part: Spanned<part::Entries<PartSection>>,
    tray: Spanned<TraySection>,
    start: Option<StartSection>,
    goal: Option<GoalSection>,
    rig: Option<Spanned<RigSection>>,
}

/// Optional rig calibration; defaults in `gwn_runtime::tray::DEFAULT_SERVO`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RigSection {
    settle_ms: Option<Spanned<i64>>,
    servo_min_us: Option<Spanned<f64>>,
    servo_center_us: Option<Spanned<f64>>,
    servo_max_us: Option<Spanned<f64>>,
    servo_max_deg: Option<Spanned<f64>>,
    servo_limit_deg: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TraySection {
    width_mm: Spanned<f64>,
    height_mm: Spanned<f64>,
    wall_friction: Option<Spanned<f64>>,
    tilt_deg: Option<Spanned<f64>>,
    bottom_friction: Option<Spanned<f64>>,
    #[serde(default)]
    beam: Vec<BeamSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BeamSection {
    wall: Spanned<String>,
    distance_mm: Option<Spanned<Pair>>,
    /// The places a configurable beam may sit at, each `[min, max]`.
    positions_mm: Option<Spanned<Vec<Spanned<Pair>>>>,
    configurable: Option<Spanned<String>>,
    /// A fixed beam whose place within `distance_mm` is to be found out.
    calibrate: Option<Spanned<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StartSection {
    walls: Option<Spanned<Vec<Spanned<String>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalSection {
    kind: Spanned<String>,
}

fn wall(src: &Source, name: &Spanned<String>) -> Result<Wall, TaskError> {
    WALLS
        .into_iter()
        .find(|w| w.word() == name.get_ref())
        .ok_or_else(|| {
            src.error(
                name.span(),
                format!(
                    "unknown wall \"{}\"; expected north, east, south or west",
                    name.get_ref()
                ),
            )
        })
}

/// A tray task file: one part ([`TrayTask`]) or several ([`TraySet`]).
pub fn parse_any(src: &Source) -> Result<Box<dyn Task>, TaskError> {
    Ok(match parse_file(src)? {
        Parsed::One(t) => Box::new(t),
        Parsed::Several(t) => Box::new(t),
    })
}

/// A tray task file of one part (a file naming several is refused).
pub fn parse(src: &Source) -> Result<TrayTask, TaskError> {
    match parse_file(src)? {
        Parsed::One(t) => Ok(t),
        Parsed::Several(t) => Err(src.error(
            0..0,
            format!(
                "the task names {} parts{}; this command takes a tray task of one part and fixed beams",
                t.names.len().max(1),
                if t.placement.is_some() { " and a configurable beam" } else { "" }
            ),
        )),
    }
}

enum Parsed {
    One(TrayTask),
    Several(TraySet),
}

fn parse_file(src: &Source) -> Result<Parsed, TaskError> {
    let file: File = src.parse()?;
    let dir = src.file.parent().unwrap_or(std::path::Path::new("."));
    let whole = file.part.span();
    let entries = file.part.into_inner().into_vec(whole);
    let catalog = part::load_all(src, &entries, dir)?;
    let part = match catalog.single() {
        Some(p) => p.clone(),
        None => catalog.variants[0].part.clone(),
    };
    let size = catalog
        .variants
        .iter()
        .map(|v| v.part.diameter())
        .fold(0.0, f64::max);
    let t = file.tray.get_ref();
    let dims = dimensions(src, t, size)?;
    let wall_friction = ranges::WALL_FRICTION.check_or(src, t.wall_friction.as_ref(), 0.0)?;
    let tilt_deg = ranges::TILT_DEG.check_or(src, t.tilt_deg.as_ref(), 10.0)?;
    let bottom_friction = ranges::BOTTOM_FRICTION.check_or(src, t.bottom_friction.as_ref(), 0.0)?;
    let (beams, placement) = beams(src, t, dims)?;
    let start = start_walls(src, file.start)?;
    let several = catalog.single().is_none();
    let goal = goal_kind(src, file.goal.as_ref(), several)?;
    let rig = rig_config(
        src,
        file.rig.as_ref(),
        tilt_deg,
        t.tilt_deg.as_ref(),
        file.tray.span(),
    )?;
    let base = TrayTask {
        name: file.name.into_inner(),
        part,
        width: dims[0],
        height: dims[1],
        wall_friction,
        tilt_deg,
        bottom_friction,
        tilt_given: t.tilt_deg.is_some(),
        beams,
        start,
        goal: match goal {
            Goal::One(k) => k,
            Goal::Set(_) => GoalKind::Pose,
        },
        rig,
    };
    if let Some(why) = base.held_everywhere() {
        let at = t.bottom_friction.as_ref().map(|b| b.span());
        return Err(src.error(at.unwrap_or(file.tray.span()), why));
    }
    let goal = match (goal, placement) {
        (Goal::One(_), None) => return Ok(Parsed::One(base)),
        (Goal::One(kind), Some(p)) => {
            // One part, a beam to place: the same task with the place in
            // the state.
            let part = SetPart {
                identity: 0,
                part: base.part.clone(),
            };
            return Ok(Parsed::Several(TraySet {
                base,
                names: Vec::new(),
                parts: vec![part],
                goal: Goals::One(kind),
                placement: Some(p),
                confusable: None,
            }));
        }
        (Goal::Set(goal), p) => (goal, p),
    };
    let (goal, placement) = goal;
    let parts = planned_parts(src, &catalog, &entries)?;
    Ok(Parsed::Several(TraySet {
        base,
        names: catalog.identities.iter().map(|i| i.name.clone()).collect(),
        parts,
        goal: Goals::Set(goal),
        placement,
        confusable: catalog.confusable(),
    }))
}

/// The parts the planner plans with: each identity's drawing (the tray
/// domain plans no tolerance samples).
fn planned_parts(
    src: &Source,
    catalog: &part::Catalog,
    entries: &[Spanned<PartSection>],
) -> Result<Vec<SetPart>, TaskError> {
    let mut parts: Vec<SetPart> = Vec::new();
    for v in catalog.variants.iter().filter(|v| v.planned) {
        if parts.iter().any(|p: &SetPart| p.identity == v.identity) {
            let at = entries.first().map_or(0..0, |e| e.span());
            return Err(src.error(
                at,
                "tolerance_mm is not planned in the tray domain: give each part's outline exactly",
            ));
        }
        parts.push(SetPart {
            identity: v.identity,
            part: v.part.clone(),
        });
    }
    Ok(parts)
}

/// The tray's width and height, each at least 3 part diameters (`size`).
fn dimensions(src: &Source, t: &TraySection, size: f64) -> Result<[f64; 2], TaskError> {
    let mut dims = [0.0; 2];
    for (k, (v, range)) in [
        (&t.width_mm, ranges::TRAY_WIDTH_MM),
        (&t.height_mm, ranges::TRAY_HEIGHT_MM),
    ]
    .into_iter()
    .enumerate()
    {
        let x = range.check(src, v)?;
        if x < 3.0 * size {
            return Err(src.error(
                v.span(),
                format!(
                    "{} = {} mm is less than 3 part diameters ({:.1} mm): the model assumes a tray large against the part",
                    range.key,
                    number(x),
                    3.0 * size
                ),
            ));
        }
        dims[k] = x;
    }
    Ok(dims)
}

/// Most places a configurable beam may list.
pub const MAX_PLACES: usize = 32;

/// What a `[[tray.beam]]` entry is.
enum Kind<'a> {
    /// At a distance in `[min, max]`; `calibrate = true` (the span) when
    /// where within it is to be found out.
    Fixed(&'a Spanned<Pair>, Option<std::ops::Range<usize>>),
    /// At one of several places, moved by the plan.
    Places(&'a Spanned<Vec<Spanned<Pair>>>, When),
}

fn beam_kind<'a>(src: &Source, b: &'a BeamSection) -> Result<Kind<'a>, TaskError> {
    let calibrate = b
        .calibrate
        .as_ref()
        .filter(|c| *c.get_ref())
        .map(|c| c.span());
    match (&b.distance_mm, &b.positions_mm, &b.configurable) {
        (Some(d), None, None) => Ok(Kind::Fixed(d, calibrate)),
        (Some(d), Some(_), _) => Err(src.error(
            d.span(),
            "a beam takes distance_mm (a fixed beam) or positions_mm (a configurable one), not both",
        )),
        (None, None, _) => Err(src.error(
            b.wall.span(),
            "the beam needs distance_mm = [min, max], or positions_mm with configurable",
        )),
        (Some(_), None, Some(c)) => Err(src.error(
            c.span(),
            "configurable = \"first\" or \"any\" goes with positions_mm = [[min, max], ...], the places the beam may sit at",
        )),
        (None, Some(p), None) => Err(src.error(
            p.span(),
            "positions_mm needs configurable = \"first\" (placed before the first tilt) or \"any\" (moved at any step)",
        )),
        (None, Some(_), Some(_)) if calibrate.is_some() => Err(src.error(
            calibrate.unwrap_or(0..0),
            "calibrate = true is for a fixed beam (distance_mm), not a configurable one",
        )),
        (None, Some(p), Some(c)) => match c.get_ref().as_str() {
            "first" => Ok(Kind::Places(p, When::First)),
            "any" => Ok(Kind::Places(p, When::Any)),
            other => Err(src.error(
                c.span(),
                format!(
                    "configurable = \"{other}\" is not known; expected \"first\" (placed before the first tilt) or \"any\" (moved at any step)"
                ),
            )),
        },
    }
}

/// The beams, each across the tray from its wall (`dims`: width, height),
/// and the one beam that is configurable (it starts at its first listed
/// place) or calibrated, if any.
fn beams(
    src: &Source,
    t: &TraySection,
    dims: [f64; 2],
) -> Result<(Vec<Beam>, Option<Placement>), TaskError> {
    let mut beams = Vec::new();
    let mut placement: Option<Placement> = None;
    for (k, b) in t.beam.iter().enumerate() {
        let w = wall(src, &b.wall)?;
        let across = match w {
            Wall::North | Wall::South => dims[1],
            Wall::East | Wall::West => dims[0],
        };
        let kind = beam_kind(src, b)?;
        let (places, when, at) = match kind {
            Kind::Fixed(d, None) => {
                let [near, far] = distance(src, d, across)?;
                beams.push(Beam { wall: w, near, far });
                continue;
            }
            Kind::Fixed(d, Some(at)) => {
                let [near, far] = distance(src, d, across)?;
                if far <= near {
                    return Err(src.error(
                        d.span(),
                        "a beam to calibrate needs a range of distances, distance_mm = [min, max] with min < max",
                    ));
                }
                (vec![[near, far]], When::Unknown, at)
            }
            Kind::Places(list, when) => (places(src, list, across)?, when, list.span()),
        };
        if placement.is_some() {
            return Err(src.error(at, "only one beam may be configurable or calibrated"));
        }
        beams.push(Beam {
            wall: w,
            near: places[0][0],
            far: places[0][1],
        });
        placement = Some(Placement {
            beam: k,
            places,
            when,
        });
    }
    Ok((beams, placement))
}

/// A configurable beam's places, each a distance inside the tray.
fn places(
    src: &Source,
    list: &Spanned<Vec<Spanned<Pair>>>,
    across: f64,
) -> Result<Vec<[f64; 2]>, TaskError> {
    let n = list.get_ref().len();
    if n == 0 || n > MAX_PLACES {
        return Err(src.error(
            list.span(),
            format!("positions_mm lists {n} places; a configurable beam has 1 to {MAX_PLACES}"),
        ));
    }
    let mut at = Vec::new();
    for p in list.get_ref() {
        let d = distance(src, p, across)?;
        if at.contains(&d) {
            return Err(src.error(p.span(), "this place is listed twice"));
        }
        at.push(d);
    }
    Ok(at)
}

/// A beam's distance `[min, max]` from its wall, inside the tray
/// (`across`: its size across that wall).
fn distance(src: &Source, d: &Spanned<Pair>, across: f64) -> Result<[f64; 2], TaskError> {
    let Pair([near, far]) = *d.get_ref();
    let range = ranges::BEAM_DISTANCE_MM;
    for x in [near, far] {
        if !range.contains(x) {
            return Err(src.error(d.span(), range.message(x)));
        }
    }
    if far < near || far >= across {
        return Err(src.error(
            d.span(),
            format!(
                "beam distance_mm = [{}, {}] must be [min, max] with min <= max < {} mm (the tray's size across that wall)",
                number(near),
                number(far),
                number(across)
            ),
        ));
    }
    Ok([near, far])
}

/// The walls a part may start on: every wall unless the file names some.
fn start_walls(src: &Source, start: Option<StartSection>) -> Result<Vec<Wall>, TaskError> {
    Ok(match start.and_then(|s| s.walls) {
        None => WALLS.to_vec(),
        Some(ws) => {
            if ws.get_ref().is_empty() {
                return Err(src.error(ws.span(), "start.walls must name at least one wall"));
            }
            let mut out = Vec::new();
            for w in ws.get_ref() {
                let w2 = wall(src, w)?;
                if out.contains(&w2) {
                    return Err(src.error(
                        w.span(),
                        format!("wall \"{}\" is listed twice", w.get_ref()),
                    ));
                }
                out.push(w2);
            }
            out
        }
    })
}

/// A file's goal: of one part, or of several.
enum Goal {
    One(GoalKind),
    Set(SetGoal),
}

/// The goal kinds, as files name them; the `identify` ones need several
/// parts (or a mirror).
const GOAL_KINDS: [(&str, Goal); 5] = [
    ("pose", Goal::One(GoalKind::Pose)),
    ("orientation", Goal::One(GoalKind::Orientation)),
    ("identify", Goal::Set(SetGoal::Identify)),
    (
        "identify+orientation",
        Goal::Set(SetGoal::IdentifyOrientation),
    ),
    ("identify+pose", Goal::Set(SetGoal::IdentifyPose)),
];

fn goal_kind(src: &Source, goal: Option<&GoalSection>, several: bool) -> Result<Goal, TaskError> {
    let Some(g) = goal else {
        return Ok(if several {
            Goal::Set(SetGoal::IdentifyOrientation)
        } else {
            Goal::One(GoalKind::Pose)
        });
    };
    let word = g.kind.get_ref().as_str();
    let Some((_, kind)) = GOAL_KINDS.iter().find(|(w, _)| *w == word) else {
        return Err(src.error(
            g.kind.span(),
            format!(
                "goal.kind \"{word}\" is not known; expected \"pose\" or \"orientation\", or with several parts \"identify\", \"identify+orientation\" or \"identify+pose\""
            ),
        ));
    };
    Ok(match (kind, several) {
        (Goal::One(k), false) => Goal::One(*k),
        (Goal::One(GoalKind::Pose), true) => Goal::Set(SetGoal::Pose),
        (Goal::One(GoalKind::Orientation), true) => Goal::Set(SetGoal::Orientation),
        (Goal::Set(k), true) => Goal::Set(*k),
        (Goal::Set(_), false) => {
            return Err(src.error(
                g.kind.span(),
                format!(
                    "goal.kind \"{word}\" needs several parts to tell apart: [[part]] entries, or mirror = true"
                ),
            ))
        }
    })
}
