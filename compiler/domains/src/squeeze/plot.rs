//! `gwn plot` for squeeze tasks: SVG pictures of the part, its diameter
//! function (the finger separation against orientation, as in the paper's
//! Figure 11), its squeeze function, and the plan graph with each node's
//! orientation set drawn on a dial.
//!
//! Curves are drawn by sampling the exact functions; nothing here feeds
//! back into planning.

use super::arcs::{self, Arcs};
use super::mechanics::{Flow, SHALLOW};
use super::{SqueezeDomain, SqueezeTask};
use crate::graph::{self, Layout, PlanPictureError};
use crate::svg::{escape, header, line_height, wrap, write_files};
use gwn_planner::search::{self, Choice, Options};
use gwn_planner::Describe;
use std::fmt::Write;
use std::path::{Path, PathBuf};

const W: f64 = 640.0;
const H: f64 = 400.0;
const M: f64 = 50.0;
/// A plot frame's left margin (room for the tick labels and, left of
/// them, the rotated axis label) and its top margin (room for the title
/// and, under it, two lines of notes).
const LEFT: f64 = 64.0;
const TOP: f64 = 64.0;

/// A plot frame mapping data (x in [x0, x1], y in [y0, y1]) to the page.
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Frame {
    fn x(&self, x: f64) -> f64 {
        LEFT + (x - self.x0) / (self.x1 - self.x0) * (W - LEFT - M)
    }
    fn y(&self, y: f64) -> f64 {
        H - M - (y - self.y0) / (self.y1 - self.y0) * (H - TOP - M)
    }
    fn axes(&self, out: &mut String, xlabel: &str, ylabel: &str, xticks: &[f64], yticks: &[f64]) {
        let _ = writeln!(
            out,
            "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            W - LEFT - M,
            H - TOP - M
        );
        for &t in xticks {
            let _ = writeln!(
                out,
                "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{t:.0}</text>",
                self.x(t),
                H - M + 16.0
            );
        }
        for &t in yticks {
            let _ = writeln!(
                out,
                "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{t:.1}</text>",
                LEFT - 4.0,
                self.y(t) + 4.0
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            (LEFT + W - M) / 2.0,
            H - 12.0,
            escape(xlabel)
        );
        let mid = (TOP + H - M) / 2.0;
        let _ = writeln!(
            out,
            "<text x=\"14\" y=\"{mid}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {mid})\">{}</text>",
            escape(ylabel)
        );
    }
}

/// A note over a plot frame, wrapped to the frame's width, its last line
/// just above the frame.
fn note(out: &mut String, text: &str) {
    let lines = wrap(text, W - LEFT - M, 12.0);
    let step = line_height(12.0);
    let first = TOP - 8.0 - step * (lines.len() - 1) as f64;
    for (k, line) in lines.iter().enumerate() {
        let _ = writeln!(
            out,
            "<text x=\"{LEFT}\" y=\"{:.1}\">{}</text>",
            first + step * k as f64,
            escape(line)
        );
    }
}

fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect()
}

pub fn part_svg(t: &SqueezeTask) -> String {
    let p = &t.part;
    let (mut lo, mut hi) = (p.vertices[0], p.vertices[0]);
    for v in &p.vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    let span = (hi - lo).max().max(1e-9);
    let scale = (W.min(H) - 2.0 * M) / span;
    let map =
        |v: &crate::part::geometry::Vec2| (M + (v.x - lo.x) * scale, H - M - (v.y - lo.y) * scale);
    let pts = |vs: &[crate::part::geometry::Vec2]| {
        vs.iter()
            .map(|v| {
                let (x, y) = map(v);
                format!("{x:.2},{y:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut out = header(
        W,
        H,
        &format!("{}: part, convex hull (dashed) and centre of mass", t.name),
    );
    let _ = writeln!(
        out,
        "<polygon points=\"{}\" fill=\"#cfd8e3\" stroke=\"black\"/>",
        pts(&p.vertices)
    );
    let _ = writeln!(
        out,
        "<polygon points=\"{}\" fill=\"none\" stroke=\"#c0392b\" stroke-dasharray=\"6 4\"/>",
        pts(&p.hull)
    );
    for (i, v) in p.vertices.iter().enumerate() {
        let (x, y) = map(v);
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\">{i}</text>",
            x + 3.0,
            y - 3.0
        );
    }
    let (cx, cy) = map(&p.center_of_mass);
    let _ = writeln!(
        out,
        "<circle cx=\"{cx:.2}\" cy=\"{cy:.2}\" r=\"4\" fill=\"black\"/>"
    );
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\">symmetry {}-fold; orientation period {:.1}°; {:.1} mm across</text>",
        M,
        H - 12.0,
        p.symmetry,
        t.period.to_degrees(),
        p.diameter()
    );
    out.push_str("</svg>\n");
    out
}

pub fn diameter_svg(d: &SqueezeDomain) -> String {
    let t = d.task;
    let dm = &d.diameter;
    let (lo, hi) = dm.range();
    let pad = (hi - lo).max(1.0) * 0.1;
    let f = Frame {
        x0: 0.0,
        x1: t.period.to_degrees(),
        y0: (lo - pad).max(0.0),
        y1: hi + pad,
    };
    let mut out = header(
        W,
        H,
        &format!(
            "{}: finger separation D(φ) against the jaws' angle φ in the part's frame",
            t.name
        ),
    );
    if let Some(level) = d.levels.last() {
        for e in &level.edges {
            let _ = writeln!(
                out,
                "<line x1=\"{LEFT}\" x2=\"{}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#999\" stroke-dasharray=\"3 3\"/>",
                W - M,
                y = f.y(*e)
            );
        }
    }
    let n = 1000;
    let path: Vec<String> = (0..=n)
        .map(|k| {
            let phi = t.period * k as f64 / n as f64;
            format!("{:.2},{:.2}", f.x(phi.to_degrees()), f.y(dm.at(phi)))
        })
        .collect();
    let _ = writeln!(
        out,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#1f4e79\" stroke-width=\"2\"/>",
        path.join(" ")
    );
    for m in dm.minima() {
        let _ = writeln!(
            out,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"#c0392b\"/>",
            f.x(m.to_degrees()),
            f.y(dm.at(m))
        );
    }
    f.axes(
        &mut out,
        "φ (degrees)",
        "separation (mm)",
        &ticks(f.x0, f.x1, 6),
        &ticks(f.y0, f.y1, 5),
    );
    let note_text = match d.levels.last() {
        Some(l) => format!(
            "red: stable orientations (minima); dashed: the {}-bin sensor's bin edges",
            l.bins
        ),
        None => format!(
            "red: stable orientations (minima); minima with walls under {:.1}% are fragile",
            SHALLOW * 100.0
        ),
    };
    note(&mut out, &note_text);
    out.push_str("</svg>\n");
    out
}

pub fn squeeze_svg(d: &SqueezeDomain) -> String {
    let t = d.task;
    let p = t.period.to_degrees();
    let f = Frame {
        x0: 0.0,
        x1: p,
        y0: 0.0,
        y1: p,
    };
    let deg = |x: u32| d.degrees(x);
    let mut out = header(
        W,
        H,
        &format!(
            "{}: squeeze function, jaw angle before and after (μ = {})",
            t.name, t.friction
        ),
    );
    let seg = |out: &mut String, a: f64, b: f64, ya: f64, yb: f64, colour: &str| {
        // Split segments that wrap past the period.
        let _ = writeln!(
            out,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{colour}\" stroke-width=\"2\"/>",
            f.x(a),
            f.y(ya),
            f.x(b),
            f.y(yb)
        );
    };
    let draw = |out: &mut String, start: u32, len: u32, target: Option<u32>, colour: &str| {
        let a = deg(start);
        let b = a + len as f64 / arcs::TICKS as f64 * p;
        let pieces = if b > p {
            vec![(a, p), (0.0, b - p)]
        } else {
            vec![(a, b)]
        };
        for (x, y) in pieces {
            match target {
                Some(tg) => seg(out, x, y, deg(tg), deg(tg), colour),
                None => seg(out, x, y, x, y, colour),
            }
        }
    };
    for s in &d.squeeze.stops {
        draw(&mut out, s.start, s.len.max(1), None, "#c0392b");
    }
    for g in &d.squeeze.gaps {
        match g.flow {
            Flow::Left => draw(&mut out, g.arc.start, g.arc.len, Some(g.left), "#1f4e79"),
            Flow::Right => draw(&mut out, g.arc.start, g.arc.len, Some(g.right), "#1f4e79"),
            Flow::Split(m) => {
                let l = arcs::sub(m, g.arc.start);
                draw(&mut out, g.arc.start, l, Some(g.left), "#1f4e79");
                draw(&mut out, m, g.arc.len - l, Some(g.right), "#1f4e79");
            }
        }
    }
    f.axes(
        &mut out,
        "φ before (degrees)",
        "φ after (degrees)",
        &ticks(0.0, p, 6),
        &ticks(0.0, p, 6),
    );
    note(
        &mut out,
        "blue: the part turns to a stable angle; red: it stays (minima, and cocked where the chord is in the friction cone)",
    );
    out.push_str("</svg>\n");
    out
}

/// The orientation set on a dial: one turn of the dial is one period.
fn dial(out: &mut String, cx: f64, cy: f64, r: f64, set: &Arcs) {
    let _ = writeln!(
        out,
        "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{r}\" fill=\"white\" stroke=\"#bbb\"/>"
    );
    let at = |t: u64| {
        let a = t as f64 / arcs::TICKS as f64 * std::f64::consts::TAU;
        (cx + r * a.cos(), cy - r * a.sin())
    };
    for a in set.arcs() {
        if a.len <= arcs::SLACK {
            let (x, y) = at(a.start as u64);
            let _ = writeln!(
                out,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"#c0392b\"/>"
            );
        } else {
            let steps = 24;
            let pts: Vec<String> = (0..=steps)
                .map(|k| {
                    let (x, y) = at(a.start as u64 + a.len as u64 * k / steps);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let _ = writeln!(
                out,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#c0392b\" stroke-width=\"4\"/>",
                pts.join(" ")
            );
        }
    }
}

pub fn plan_svg(d: &SqueezeDomain) -> Result<String, PlanPictureError> {
    let solution = search::solve(d, &Options::default())?;
    let Some(strategy) = solution.strategy() else {
        return Err(PlanPictureError::NoStrategy {
            what: "the task".into(),
            how: "",
        });
    };
    let (g, nodes) = graph::of_strategy(
        d,
        &strategy,
        |a, frame| format!("squeeze {:.1}°", d.degrees(arcs::add(a.angle, *frame))),
        |s, b| d.reading_label(s, b),
    );
    let title = format!(
        "{}: plan, {} steps in the worst case (dials: orientations, one turn = {:.0}°)",
        d.task.name,
        strategy.worst_case(),
        d.task.period.to_degrees()
    );
    let layout = Layout {
        col: 180.0,
        row: 150.0,
        top: 40.0,
        box_w: 60.0,
        box_h: 60.0,
    };
    Ok(g.svg(&title, &layout, |out, k, x, top| {
        let (i, frame) = &nodes[k];
        let n = &strategy.nodes[*i];
        let y = top + 30.0;
        dial(out, x, y, 28.0, &n.belief.arcs.rotate(*frame));
        if let Choice::Done { .. } = n.choice {
            let _ = writeln!(out, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"33\" fill=\"none\" stroke=\"#1f4e79\" stroke-width=\"2\"/>");
        }
        match &n.choice {
            Choice::Sense { sensor, .. } => Some(d.sensor_label(sensor)),
            _ => None,
        }
    }))
}

/// Writes the four pictures into `dir`, returning their paths.
pub fn write_all(t: &SqueezeTask, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let d = SqueezeDomain::new(t);
    let files = vec![
        ("part.svg", part_svg(t)),
        ("diameter.svg", diameter_svg(&d)),
        ("squeeze.svg", squeeze_svg(&d)),
        ("plan.svg", plan_svg(&d).map_err(|e| e.to_string())?),
    ];
    write_files(dir, files)
}

/// The part's own pictures (outline, diameter and squeeze functions),
/// without a plan: one part of a several-part task
/// ([`super::several::SeveralTask`]), whose plan is not this part's.
pub fn write_part(t: &SqueezeTask, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let d = SqueezeDomain::new(t);
    let files = vec![
        ("part.svg", part_svg(t)),
        ("diameter.svg", diameter_svg(&d)),
        ("squeeze.svg", squeeze_svg(&d)),
    ];
    write_files(dir, files)
}
