//! The `domain = "tray"` task file: schema and validation.

use super::mechanics::{Wall, WALLS};
use super::{Beam, GoalKind, TrayTask};
use crate::part::{self, PartSection};
use crate::source::{Pair, Source, TaskError};
use gwn_runtime::tray::{Servo, TrayConfig, DEFAULT_SERVO};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    domain: String,
    name: Spanned<String>,
    part: Spanned<PartSection>,
    tray: TraySection,
    start: Option<StartSection>,
    goal: Option<GoalSection>,
    rig: Option<RigSection>,
}

/// Optional rig calibration; defaults in `gwn_runtime::tray::DEFAULT_SERVO`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RigSection {
    settle_ms: Option<Spanned<u32>>,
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
    #[serde(default)]
    beam: Vec<BeamSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BeamSection {
    wall: Spanned<String>,
    distance_mm: Spanned<Pair>,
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

pub fn parse(src: &Source) -> Result<TrayTask, TaskError> {
    let file: File = src.parse()?;
    let dir = src.file.parent().unwrap_or(std::path::Path::new("."));
    let part = part::load(src, &file.part, dir)?;
    let size = part.diameter();
    let t = &file.tray;
    let mut dims = [0.0; 2];
    for (k, (v, what)) in [(&t.width_mm, "width_mm"), (&t.height_mm, "height_mm")]
        .into_iter()
        .enumerate()
    {
        let x = *v.get_ref();
        if !x.is_finite() || x <= 0.0 {
            return Err(src.error(v.span(), format!("tray.{what} must be a positive number")));
        }
        if x > part::MAX_SIZE_MM {
            return Err(src.error(
                v.span(),
                format!(
                    "tray.{what} = {x:e} mm is larger than any tray ({:e} mm at most; are the sizes in mm?)",
                    part::MAX_SIZE_MM
                ),
            ));
        }
        if x < 3.0 * size {
            return Err(src.error(
                v.span(),
                format!(
                    "tray.{what} = {x} mm is less than 3 part diameters ({:.1} mm): the model assumes a tray large against the part",
                    3.0 * size
                ),
            ));
        }
        dims[k] = x;
    }
    let wall_friction = match &t.wall_friction {
        Some(f) if !f.get_ref().is_finite() || *f.get_ref() < 0.0 || *f.get_ref() > 10.0 => {
            return Err(src.error(f.span(), "tray.wall_friction must be a number from 0 to 10"));
        }
        Some(f) => *f.get_ref(),
        None => 0.0,
    };
    let tilt_deg = match &t.tilt_deg {
        Some(a) if !a.get_ref().is_finite() || *a.get_ref() <= 0.0 || *a.get_ref() >= 90.0 => {
            return Err(src.error(
                a.span(),
                "tray.tilt_deg must be a number above 0 and below 90",
            ));
        }
        Some(a) => *a.get_ref(),
        None => 10.0,
    };
    let mut beams = Vec::new();
    for b in &t.beam {
        let w = wall(src, &b.wall)?;
        let Pair([near, far]) = *b.distance_mm.get_ref();
        let across = match w {
            Wall::North | Wall::South => dims[1],
            Wall::East | Wall::West => dims[0],
        };
        if !near.is_finite() || !far.is_finite() || near < 0.0 || far < near || far >= across {
            return Err(src.error(
                b.distance_mm.span(),
                format!("beam distance_mm must be [min, max] with 0 <= min <= max < {across} (the tray's size across that wall)"),
            ));
        }
        beams.push(Beam { wall: w, near, far });
    }
    let start = match file.start.and_then(|s| s.walls) {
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
    };
    let goal = match &file.goal {
        None => GoalKind::Pose,
        Some(g) => match g.kind.get_ref().as_str() {
            "pose" => GoalKind::Pose,
            "orientation" => GoalKind::Orientation,
            other => {
                return Err(src.error(
                    g.kind.span(),
                    format!(
                        "goal.kind \"{other}\" is not known; expected \"pose\" or \"orientation\""
                    ),
                ))
            }
        },
    };
    let rig = rig_config(src, file.rig.as_ref(), tilt_deg, t.tilt_deg.as_ref())?;
    Ok(TrayTask {
        name: file.name.into_inner(),
        part,
        width: dims[0],
        height: dims[1],
        wall_friction,
        tilt_deg,
        beams,
        start,
        goal,
        rig,
    })
}

fn rig_config(
    src: &Source,
    r: Option<&RigSection>,
    tilt_deg: f64,
    tilt_at: Option<&Spanned<f64>>,
) -> Result<TrayConfig, TaskError> {
    let d = DEFAULT_SERVO;
    let get = |v: Option<&Spanned<f64>>, default: f32| v.map_or(default, |x| *x.get_ref() as f32);
    let servo = Servo {
        min_us: get(r.and_then(|r| r.servo_min_us.as_ref()), d.min_us),
        center_us: get(r.and_then(|r| r.servo_center_us.as_ref()), d.center_us),
        max_us: get(r.and_then(|r| r.servo_max_us.as_ref()), d.max_us),
        max_deg: get(r.and_then(|r| r.servo_max_deg.as_ref()), d.max_deg),
        limit_deg: get(r.and_then(|r| r.servo_limit_deg.as_ref()), d.limit_deg),
    };
    let settle_ms = r
        .and_then(|r| r.settle_ms.as_ref())
        .map_or(500, |s| *s.get_ref());
    let config = TrayConfig::new(tilt_deg as f32, settle_ms, servo);
    if TrayConfig::decode(&config.encode()).is_some() {
        return Ok(config);
    }
    let span = tilt_at
        .map(|t| t.span())
        .or_else(|| r.and_then(|r| r.servo_limit_deg.as_ref().map(|x| x.span())))
        .unwrap_or(0..0);
    Err(src.error(
        span,
        format!(
            "the rig calibration does not hold: pulses must increase ({} < {} < {} µs, within the 20,000 µs period), 0 < servo_limit_deg ({}) <= servo_max_deg ({}), and tray.tilt_deg ({tilt_deg}) within the limit",
            servo.min_us, servo.center_us, servo.max_us, servo.limit_deg, servo.max_deg
        ),
    ))
}
