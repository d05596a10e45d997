//! `gwn plot` for tray tasks: the tray with its beams and the part in its
//! start poses, and the plan graphs with and without sensing (the paper's
//! Figure 7), each node drawn as a small tray holding the part in every
//! state of the node. A mid-wall state is drawn at the middle of its wall
//! (its place along the wall is unknown).

use super::mechanics::{Place, Pose, Tray, Wall};
use super::{TrayDomain, TrayModel, TrayTask};
use crate::graph::{self, Layout, PlanPictureError};
use crate::part::geometry::Vec2;
use crate::svg::{header, write_files};
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::search::{self, Choice, Options};
use gwn_planner::Describe;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The centre of mass of a pose as drawn: mid-wall poses at the wall's middle.
fn drawn_center(tray: &Tray, p: &Pose) -> Vec2 {
    match p.place {
        Place::Corner(c) => tray.corner_center(c, p.theta),
        Place::Mid(w) => {
            let ends = tray.ends(w);
            tray.wall_center(w, p.theta, (ends[0] + ends[1]) / 2.0)
        }
    }
}

/// Draws the tray (walls, beams) scaled into the box at `(x, y)` of width
/// `w`, and the part in each pose.
fn draw_tray(out: &mut String, t: &TrayTask, tray: &Tray, poses: &[Pose], x: f64, y: f64, w: f64) {
    let s = w / t.width;
    let h = t.height * s;
    // Tray y is up, SVG y is down.
    let at = |p: Vec2| (x + p.x * s, y + h - p.y * s);
    let _ = writeln!(
        out,
        "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"#f7f7f2\" stroke=\"#333\" stroke-width=\"1.5\"/>"
    );
    for b in &t.beams {
        for d in [b.near, b.far] {
            let (a, c) = match b.wall {
                Wall::South => (Vec2::new(0.0, d), Vec2::new(t.width, d)),
                Wall::North => (
                    Vec2::new(0.0, t.height - d),
                    Vec2::new(t.width, t.height - d),
                ),
                Wall::West => (Vec2::new(d, 0.0), Vec2::new(d, t.height)),
                Wall::East => (
                    Vec2::new(t.width - d, 0.0),
                    Vec2::new(t.width - d, t.height),
                ),
            };
            let ((x1, y1), (x2, y2)) = (at(a), at(c));
            let _ = writeln!(out, "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#c0392b\" stroke-width=\"0.7\" stroke-dasharray=\"3,2\"/>");
        }
    }
    let alpha = (0.9 / poses.len().max(1) as f64).max(0.15);
    for p in poses {
        let c = drawn_center(tray, p);
        let pts: Vec<String> = tray
            .points(p.theta)
            .iter()
            .map(|q| {
                let (px, py) = at(c + q);
                format!("{px:.1},{py:.1}")
            })
            .collect();
        let _ = writeln!(
            out,
            "<polygon points=\"{}\" fill=\"#1f4e79\" fill-opacity=\"{alpha:.2}\" stroke=\"#1f4e79\" stroke-width=\"0.6\"/>",
            pts.join(" ")
        );
    }
}

/// The tray, its beams (dashed: each beam's distance interval) and the
/// part in every start pose.
pub fn tray_svg(t: &TrayTask, model: &TrayModel) -> String {
    let w = 600.0;
    let h = w * t.height / t.width + 80.0;
    let mut out = header(
        w + 40.0,
        h,
        &format!(
            "{}: tray, beams and the {} start poses",
            t.name,
            model.finite.initial.len()
        ),
    );
    let starts: Vec<Pose> = model.starts();
    draw_tray(&mut out, t, &model.tray, &starts, 20.0, 40.0, w);
    out.push_str("</svg>\n");
    out
}

/// A tray that may hold one of several parts: one drawing of the tray
/// and its beams per part, one below the other, each with the part in
/// every start pose (`parts`: each part's name, task and model).
pub fn trays_svg(name: &str, parts: &[(String, TrayTask, TrayModel)]) -> String {
    let w = 600.0;
    let each = parts
        .first()
        .map_or(0.0, |(_, t, _)| w * t.height / t.width)
        + 50.0;
    let mut out = header(
        w + 40.0,
        40.0 + each * parts.len() as f64,
        &format!("{name}: tray, beams and each part's start poses"),
    );
    for (k, (label, t, model)) in parts.iter().enumerate() {
        let y = 40.0 + each * k as f64;
        let _ = writeln!(
            out,
            "<text x=\"20\" y=\"{:.1}\">part {}: {} start poses</text>",
            y + 12.0,
            crate::svg::escape(label),
            model.finite.initial.len()
        );
        draw_tray(&mut out, t, &model.tray, &model.starts(), 20.0, y + 20.0, w);
    }
    out.push_str("</svg>\n");
    out
}

/// The plan graph, sensing or not.
pub fn plan_svg(t: &TrayTask, sensing: bool) -> Result<String, PlanPictureError> {
    let model = TrayModel::new(t, sensing);
    let d = TrayDomain::<Wide>::new(&model);
    let solution = search::solve(&d, &Options::default())?;
    let Some(strategy) = solution.strategy() else {
        return Err(PlanPictureError::NoStrategy {
            what: t.name.clone(),
            how: if sensing {
                " with sensing"
            } else {
                " without sensing"
            },
        });
    };
    let (g, nodes) = graph::of_strategy(
        &d,
        &strategy,
        |a, _| d.action_label(a),
        |s, b| format!("{} = {}", d.sensor_label(s), d.reading_label(s, b)),
    );
    let cell = 150.0;
    let cell_h = cell * t.height / t.width;
    let layout = Layout {
        col: cell + 40.0,
        row: cell_h + 70.0,
        top: 50.0,
        box_w: cell,
        box_h: cell_h,
    };
    let title = format!(
        "{}: plan {} sensing, {} steps in the worst case",
        t.name,
        if sensing { "with" } else { "without" },
        strategy.worst_case()
    );
    Ok(g.svg(&title, &layout, |out, k, x, y| {
        let n = &strategy.nodes[nodes[k].0];
        let poses: Vec<Pose> = n.belief.members().iter().map(|s| model.poses[*s]).collect();
        draw_tray(out, t, &model.tray, &poses, x - cell / 2.0, y, cell);
        if let Choice::Done { .. } = n.choice {
            let _ = writeln!(out, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#1f4e79\" stroke-width=\"2.5\" rx=\"6\"/>", x - cell / 2.0 - 4.0, y - 4.0, cell + 8.0, cell_h + 8.0);
        }
        None
    }))
}

/// Writes `tray.svg`, `plan.svg` and `plan-blind.svg` (where a plan
/// exists) into `dir`, returning their paths.
pub fn write_all(t: &TrayTask, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let model = TrayModel::new(t, true);
    let mut files = vec![("tray.svg", tray_svg(t, &model))];
    let sensing = plan_svg(t, true);
    let blind = plan_svg(t, false);
    if sensing.is_err() && blind.is_err() {
        return Err(format!("{} has no winning strategy", t.name));
    }
    if let Ok(s) = sensing {
        files.push(("plan.svg", s));
    }
    if let Ok(s) = blind {
        files.push(("plan-blind.svg", s));
    }
    write_files(dir, files)
}
