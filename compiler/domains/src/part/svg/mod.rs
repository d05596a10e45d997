//! A part's outline from an SVG file, read with `usvg`, which resolves
//! units, the `viewBox`, transforms, `<use>` and every shape (`<rect rx>`,
//! `<circle>`, arcs) into paths. Rules (the README states them):
//!
//! - The file holds exactly one shape (outside `<defs>`): a closed outline,
//!   by `Z`, or by ending on its first point. Its fill and stroke are not
//!   read: the outline is the path's geometry.
//! - Lengths are millimetres: `width`/`height` in `mm`, `cm`, `in`, `pt`
//!   or `pc` scale the `viewBox` as SVG says; user units and `px` are CSS
//!   pixels, 96 to the inch. The y axis is flipped, so that the part appears
//!   as drawn.
//! - Curves are flattened to within [`FLATNESS_MM`] of the curve.
//! - `usvg` computes in single precision (about 1e-7 of the drawing's
//!   extent); each coordinate is then rounded to a grid of a power of ten
//!   mm, about 1e-6 of the extent ([`GRID`]), so that round numbers are
//!   read exactly.
//! - `<text>`, `<image>` and `<foreignObject>` are refused, not ignored;
//!   so are arcs `usvg` would make too many pieces of ([`arcs`]).

mod arcs;

use super::geometry::Vec2;
use crate::source::{Source, TaskError};
use std::ops::Range;
use usvg::tiny_skia_path::{PathSegment, Point};

/// Curves are replaced by chords within this distance of them (mm).
pub const FLATNESS_MM: f64 = 0.01;

/// The rounding grid, as a fraction of the drawing's extent (the largest
/// coordinate): above single precision's error, below any part's detail.
pub const GRID: f64 = 1e-6;

/// At most this many vertices from flattening (a part of a 16 MiB task
/// has about 400,000).
pub const MAX_VERTICES: usize = 1_000_000;

/// Millimetres per CSS pixel.
const MM_PER_PX: f64 = 25.4 / 96.0;

/// Elements whose contents are not drawn where they stand.
const UNDRAWN: &[&str] = &[
    "defs",
    "clipPath",
    "mask",
    "marker",
    "pattern",
    "symbol",
    "linearGradient",
    "radialGradient",
    "filter",
    "style",
    "metadata",
    "title",
    "desc",
];

/// What draws a shape.
const SHAPES: &[&str] = &[
    "path", "rect", "circle", "ellipse", "line", "polyline", "polygon",
];

/// The one outline in an SVG file (mm, y up), with the span of its element
/// where it is known.
pub fn polygon(src: &Source) -> Result<(Vec<Vec2>, Range<usize>), TaskError> {
    let doc = usvg::roxmltree::Document::parse(src.text).map_err(|e| {
        let pos = e.pos();
        TaskError {
            file: src.file.to_path_buf(),
            line: pos.row as usize,
            column: pos.col as usize,
            message: format!("not valid SVG: {e}"),
        }
    })?;
    let mut shapes: Vec<(&str, Range<usize>)> = Vec::new();
    drawn(doc.root_element(), &mut |node| {
        let name = node.tag_name().name();
        if matches!(name, "text" | "image" | "foreignObject") {
            return Err(src.error(
                node.range(),
                format!("<{name}> is not read: the part must be one shape; convert it to a path"),
            ));
        }
        if SHAPES.contains(&name) {
            shapes.push((name, node.range()));
        }
        Ok(())
    })?;
    // Before usvg: arcs it would turn into more pieces than memory holds.
    let mut pieces = 0.0;
    for path in doc.descendants().filter(|n| n.has_tag_name("path")) {
        pieces += path.attribute("d").map_or(0.0, arcs::pieces);
        if pieces > MAX_VERTICES as f64 {
            return Err(src.error(
                path.range(),
                format!("the <path>'s arcs would become more than {MAX_VERTICES} curve pieces: an arc's radius (or its radii's ratio, on a long chord) is too large to read"),
            ));
        }
    }
    let options = usvg::Options {
        // Nothing outside the file is read.
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: usvg::ImageHrefResolver::default_data_resolver(),
            resolve_string: Box::new(|_, _| None),
        },
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_xmltree(&doc, &options)
        .map_err(|e| src.error(0..0, format!("not an SVG drawing: {e}")))?;
    let mut paths: Vec<&usvg::Path> = Vec::new();
    collect(tree.root(), &mut paths);
    // usvg keeps the document's order; where it made as many paths as
    // there are shape elements, each path is located at its element.
    let located = paths.len() == shapes.len();
    let at = |k: usize| -> (&str, Range<usize>) {
        match shapes.get(k) {
            Some((name, span)) if located => (name, span.clone()),
            _ => ("outline", 0..0),
        }
    };
    match paths.len() {
        1 => {}
        0 => {
            return Err(src.error(
                0..0,
                "the SVG file has no shape (<path>, <polygon>, <rect>, ...) to read as the part",
            ))
        }
        n => {
            let span = shapes.get(1).map_or(0..0, |s| s.1.clone());
            return Err(src.error(
                span,
                format!("the SVG file has {n} shapes; the part must be exactly one"),
            ));
        }
    }
    let (what, span) = at(0);
    let what = if what == "outline" {
        "outline".to_string()
    } else {
        format!("<{what}>")
    };
    let points = outline(paths[0]).map_err(|why| src.error(span.clone(), why.text(&what)))?;
    Ok((points, span))
}

/// Visits the drawn elements under `node` in document order.
fn drawn<'a>(
    node: usvg::roxmltree::Node<'a, 'a>,
    f: &mut impl FnMut(usvg::roxmltree::Node<'a, 'a>) -> Result<(), TaskError>,
) -> Result<(), TaskError> {
    for child in node.children().filter(|n| n.is_element()) {
        if UNDRAWN.contains(&child.tag_name().name()) {
            continue;
        }
        f(child)?;
        drawn(child, f)?;
    }
    Ok(())
}

/// Every path of a group, in order, markers and clip paths aside.
fn collect<'a>(g: &'a usvg::Group, out: &mut Vec<&'a usvg::Path>) {
    for node in g.children() {
        match node {
            usvg::Node::Path(p) => out.push(p),
            usvg::Node::Group(g) => collect(g, out),
            usvg::Node::Image(_) | usvg::Node::Text(_) => {}
        }
    }
}

/// Why an outline cannot be read, to be told of the element it came from.
enum Why {
    Open(Vec2, Vec2),
    Several,
    TooMany,
    Empty,
    Far(f64, f64),
}

impl Why {
    fn text(&self, what: &str) -> String {
        let at = |p: &Vec2| format!("({}, {})", p.x, p.y);
        match self {
            Why::Open(end, start) => format!(
                "the {what} is open: it ends at {}, not at its start {}; end it on its first point, or close it with Z",
                at(end),
                at(start)
            ),
            Why::Several => format!("the {what} has more than one outline; the part must be one"),
            Why::TooMany => format!(
                "the {what}'s curves flattened to within {FLATNESS_MM} mm give more than {MAX_VERTICES} vertices"
            ),
            Why::Empty => format!("the {what} has no points"),
            Why::Far(size, extent) => format!(
                "the {what} is {size:e} mm across but reaches {extent:e} mm from the drawing's origin: SVG is read in single precision, which cannot hold its shape; draw it nearer the origin"
            ),
        }
    }
}

/// The path's one closed outline in mm, y up, curves flattened, rounded to
/// the grid.
fn outline(path: &usvg::Path) -> Result<Vec<Vec2>, Why> {
    let t = path.abs_transform();
    let map = |p: Point| {
        let (x, y) = (f64::from(p.x), f64::from(p.y));
        let px = Vec2::new(
            f64::from(t.sx) * x + f64::from(t.kx) * y + f64::from(t.tx),
            f64::from(t.ky) * x + f64::from(t.sy) * y + f64::from(t.ty),
        );
        // SVG's y axis points down; flip it so the part appears as drawn.
        Vec2::new(px.x * MM_PER_PX, -px.y * MM_PER_PX)
    };
    let mut pts: Vec<Vec2> = Vec::new();
    let (mut started, mut closed) = (false, false);
    for seg in path.data().segments() {
        if closed || (started && matches!(seg, PathSegment::MoveTo(_))) {
            return Err(Why::Several);
        }
        let from = pts.last().copied().unwrap_or_else(Vec2::zeros);
        match seg {
            PathSegment::MoveTo(p) => {
                started = true;
                pts.push(map(p));
            }
            PathSegment::LineTo(p) => pts.push(map(p)),
            PathSegment::QuadTo(a, b) => flatten(&mut pts, [from, map(a), map(a), map(b)], true),
            PathSegment::CubicTo(a, b, c) => {
                flatten(&mut pts, [from, map(a), map(b), map(c)], false)
            }
            PathSegment::Close => closed = true,
        }
        if pts.len() > MAX_VERTICES {
            return Err(Why::TooMany);
        }
    }
    let extent = pts.iter().map(|p| p.abs().max()).fold(0.0, f64::max);
    if extent == 0.0 || !extent.is_finite() {
        return match pts.is_empty() {
            true => Err(Why::Empty),
            // (Refused as the same point, or for its size, by the part.)
            false => Ok(pts),
        };
    }
    // The grid: 10^-k mm, k whole; dividing by 10^k (exact) gives the
    // double nearest the decimal, as parsing it would.
    let k = (-(extent * GRID).log10().ceil()).clamp(-300.0, 22.0);
    let scale = 10f64.powi(k as i32);
    for p in pts.iter_mut() {
        *p = Vec2::new((p.x * scale).round() / scale, (p.y * scale).round() / scale);
    }
    pts.dedup();
    let (lo, hi) = pts
        .iter()
        .fold((pts[0], pts[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let size = (hi - lo).max();
    if size > 0.0 && size < 1e3 * extent * GRID {
        return Err(Why::Far(size, extent));
    }
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    } else if !closed {
        let end = pts.last().copied().unwrap_or_else(Vec2::zeros);
        return Err(Why::Open(end, pts[0]));
    }
    Ok(pts)
}

/// A point of a Bézier curve at a parameter.
type Bezier = fn(&[Vec2; 4], f64) -> Vec2;

/// Appends the chords of a Bézier curve from `c[0]` (already in `pts`),
/// as many as keep every chord within [`FLATNESS_MM`] of the curve: the
/// chord of a piece of parameter length `h` lies within `h² max|B''| / 8`
/// of it, and `|B''|` is at most twice (quadratic) or six times (cubic)
/// the largest second difference of the control points.
fn flatten(pts: &mut Vec<Vec2>, c: [Vec2; 4], quad: bool) {
    let (second, at): (f64, Bezier) = if quad {
        // c = [p0, p1, p1, p2].
        (2.0 * (c[0] - 2.0 * c[1] + c[3]).norm(), |c, t| {
            let s = 1.0 - t;
            c[0] * (s * s) + c[1] * (2.0 * s * t) + c[3] * (t * t)
        })
    } else {
        let d = (c[0] - 2.0 * c[1] + c[2])
            .norm()
            .max((c[1] - 2.0 * c[2] + c[3]).norm());
        (6.0 * d, |c, t| {
            let s = 1.0 - t;
            c[0] * (s * s * s)
                + c[1] * (3.0 * s * s * t)
                + c[2] * (3.0 * s * t * t)
                + c[3] * (t * t * t)
        })
    };
    let n = (second / (8.0 * FLATNESS_MM)).sqrt().ceil();
    // More than the cap is refused by the caller; a non-finite curve is one chord.
    let n = if n.is_finite() {
        n.clamp(1.0, (MAX_VERTICES + 1) as f64) as usize
    } else {
        1
    };
    for i in 1..n {
        pts.push(at(&c, i as f64 / n as f64));
        if pts.len() > MAX_VERTICES {
            return;
        }
    }
    pts.push(c[3]);
}
