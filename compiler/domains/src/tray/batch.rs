//! `gwn batch`: plan many random polygons in one tray, with and without its
//! beams, and report how many are orientable, how long their plans are and
//! how long planning takes (the paper: "random polygons plan well, though
//! some are not orientable").

use super::mechanics::Wall;
use super::{Beam, GoalKind, TrayTask};
use crate::part::Part;
use crate::source::TaskError;
use crate::task::Task;
use gwn_planner::search::Options;
use gwn_runtime::tray::{TrayConfig, DEFAULT_SERVO};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::collections::BTreeMap;

/// Vertex counts tried when `--vertices` is not given.
pub const DEFAULT_VERTICES: [usize; 5] = [3, 4, 6, 8, 12];

/// The tray used when no task gives one: 200 x 150 mm, wall friction 0.3,
/// a beam along every wall at 18-22 mm, any start, a pose goal. (Its part,
/// a triangle, is replaced by each random polygon.)
pub fn default_tray() -> Result<TrayTask, TaskError> {
    let beam = |wall| Beam {
        wall,
        near: 18.0,
        far: 22.0,
    };
    let v = crate::part::geometry::Vec2::new;
    let part = Part::new(
        vec![v(0.0, 0.0), v(40.0, 0.0), v(10.0, 25.0)],
        None,
        None,
        |m| TaskError {
            file: "batch".into(),
            line: 0,
            column: 0,
            message: m,
        },
    )?;
    Ok(TrayTask {
        name: "batch".into(),
        part,
        width: 200.0,
        height: 150.0,
        wall_friction: 0.3,
        tilt_deg: 10.0,
        bottom_friction: 0.0,
        tilt_given: true,
        beams: vec![
            beam(Wall::North),
            beam(Wall::East),
            beam(Wall::South),
            beam(Wall::West),
        ],
        start: vec![Wall::North, Wall::East, Wall::South, Wall::West],
        goal: GoalKind::Pose,
        rig: TrayConfig::new(10.0, 500, DEFAULT_SERVO),
    })
}

/// The `--json` report of `gwn batch`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct BatchReport {
    pub seed: u64,
    pub settings: Vec<Setting>,
    pub seconds: f64,
}

/// One vertex count.
#[derive(Clone, Debug, Serialize)]
pub struct Setting {
    pub vertices: usize,
    pub parts: usize,
    /// Fractions of the parts with a winning strategy.
    pub orientable_with_sensing: f64,
    pub orientable_without: f64,
    /// Worst-case plan lengths: steps -> number of parts.
    pub steps_with_sensing: BTreeMap<u32, usize>,
    pub steps_without: BTreeMap<u32, usize>,
    /// Parts whose sensing plan is strictly shorter than the sensorless one
    /// (or exists where that does not).
    pub shortened_by_sensing: usize,
    /// Planning time per part (both plans), milliseconds.
    pub mean_plan_ms: f64,
    pub max_plan_ms: f64,
}

/// Plans `n` random polygons per vertex count in `base`'s tray; `tick` is
/// called after every part.
pub fn run(
    base: &TrayTask,
    n: usize,
    seed: u64,
    vertices: &[usize],
    mut tick: impl FnMut(usize),
) -> BatchReport {
    let start = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let radius = base.width.min(base.height) / 8.0;
    let mut settings = Vec::new();
    for &k in vertices {
        let mut s = Setting {
            vertices: k,
            parts: 0,
            orientable_with_sensing: 0.0,
            orientable_without: 0.0,
            steps_with_sensing: BTreeMap::new(),
            steps_without: BTreeMap::new(),
            shortened_by_sensing: 0,
            mean_plan_ms: 0.0,
            max_plan_ms: 0.0,
        };
        let (mut with, mut without) = (0, 0);
        while s.parts < n {
            let Some(part) = Part::random(k, radius, &mut rng) else {
                continue;
            };
            let task = TrayTask {
                name: format!("random-{k}-{}", s.parts),
                part,
                ..base.clone()
            };
            let t0 = std::time::Instant::now();
            let blind_options = Options {
                sensing: false,
                ..Options::default()
            };
            let (Ok(a), Ok(b)) = (
                task.compile(&Options::default(), &mut |_| {}),
                task.compile(&blind_options, &mut |_| {}),
            ) else {
                continue;
            };
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            s.parts += 1;
            s.mean_plan_ms += ms;
            s.max_plan_ms = s.max_plan_ms.max(ms);
            let (da, db) = (a.summary.worst_case_steps, b.summary.worst_case_steps);
            if let Some(d) = da {
                with += 1;
                *s.steps_with_sensing.entry(d).or_default() += 1;
            }
            if let Some(d) = db {
                without += 1;
                *s.steps_without.entry(d).or_default() += 1;
            }
            if da.is_some() && (db.is_none() || da < db) {
                s.shortened_by_sensing += 1;
            }
            tick(1);
        }
        s.orientable_with_sensing = with as f64 / n.max(1) as f64;
        s.orientable_without = without as f64 / n.max(1) as f64;
        s.mean_plan_ms /= n.max(1) as f64;
        settings.push(s);
    }
    BatchReport {
        seed,
        settings,
        seconds: start.elapsed().as_secs_f64(),
    }
}
