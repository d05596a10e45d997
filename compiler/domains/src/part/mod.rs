//! The `[part]` section shared by the polygon domains: a rigid planar
//! polygon given by its vertices (mm, either winding) or by an SVG file, and
//! its centre of mass.
//!
//! SVG input takes exactly one `<polygon>`, closed `<polyline>`, `<rect>` or
//! `<path>` made of straight segments (`M L H V Z`, absolute or relative);
//! user units are millimetres and the y axis is flipped so that the part
//! appears as drawn. Transforms are not supported.

pub mod geometry;

use crate::source::{Pair, Source, TaskError};
use geometry::Vec2;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Lengths below this (mm) count as zero in validation.
pub const EPS_MM: f64 = 1e-9;

/// The largest part (mm across): beyond it, products of coordinates lose
/// the precision the checks and models rely on, or overflow.
pub const MAX_SIZE_MM: f64 = 1e6;

/// A part may lie at most this many of its sizes from the origin: its
/// coordinates then still hold the shape to about 1e-7 of its size.
pub const MAX_OFFSET_SIZES: f64 = 1e8;

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct PartSection {
    vertices: Option<Spanned<Vec<Pair>>>,
    svg: Option<Spanned<String>>,
    center_of_mass: Option<Spanned<Pair>>,
}

/// A validated part.
#[derive(Clone, Debug)]
pub struct Part {
    /// Counter-clockwise, as given (the winding is normalised).
    pub vertices: Vec<Vec2>,
    /// Convex hull, counter-clockwise, no collinear vertices.
    pub hull: Vec<Vec2>,
    pub center_of_mass: Vec2,
    /// Order of the part's rotational symmetry about its centre of mass.
    pub symmetry: usize,
}

impl Part {
    /// Validates a polygon; `at` locates errors (vertex indexes are named in
    /// the message). The part is kept relative to its first vertex, so that
    /// a part drawn far from the origin is computed as accurately as one
    /// drawn at it.
    pub fn new(
        mut points: Vec<Vec2>,
        mut com: Option<Vec2>,
        at: impl Fn(String) -> TaskError,
    ) -> Result<Part, TaskError> {
        if points.len() < 3 {
            return Err(at(format!(
                "a part needs at least 3 vertices, found {}",
                points.len()
            )));
        }
        for (i, p) in points.iter().enumerate() {
            if !p.x.is_finite() || !p.y.is_finite() {
                return Err(at(format!(
                    "vertex {i} has a non-finite coordinate ({}, {})",
                    p.x, p.y
                )));
            }
        }
        if let Some(c) = com.filter(|c| !c.x.is_finite() || !c.y.is_finite()) {
            return Err(at(format!(
                "the centre of mass ({}, {}) must be finite",
                c.x, c.y
            )));
        }
        let origin = points[0];
        let (lo, hi) = points
            .iter()
            .fold((origin, origin), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let size = (hi - lo).max();
        if size > MAX_SIZE_MM {
            return Err(at(format!(
                "the part is {size:e} mm across; parts may be at most {MAX_SIZE_MM:e} mm across (are the coordinates in mm?)"
            )));
        }
        let far = lo.abs().max().max(hi.abs().max());
        // (A part of no size is refused below, for its duplicate points.)
        if size > 0.0 && far > MAX_OFFSET_SIZES * size {
            return Err(at(format!(
                "the part is {size:e} mm across but {far:e} mm from the origin: its coordinates cannot hold its shape accurately; draw it nearer the origin"
            )));
        }
        for p in points.iter_mut() {
            *p -= origin;
        }
        com = com.map(|c| c - origin);
        if let Some((i, j)) = geometry::near_duplicate(&points, EPS_MM) {
            return Err(at(format!(
                "vertices {i} and {j} are the same point ({}, {})",
                points[i].x + origin.x,
                points[i].y + origin.y
            )));
        }
        if let Some((i, j)) = geometry::self_intersection(&points) {
            let n = points.len();
            return Err(at(format!(
                "the outline intersects itself: edge {i} (vertices {i}-{}) crosses edge {j} (vertices {j}-{})",
                (i + 1) % n,
                (j + 1) % n
            )));
        }
        let area = geometry::signed_area(&points);
        let scale = points.iter().map(|p| p.norm()).fold(1.0, f64::max);
        if area.abs() <= EPS_MM * scale {
            return Err(at("the part has zero area".into()));
        }
        let mut vertices = points;
        if area < 0.0 {
            vertices.reverse();
        }
        let hull = geometry::convex_hull(&vertices);
        let centroid = geometry::centroid(&vertices);
        let center_of_mass = com.unwrap_or(centroid);
        if !center_of_mass.x.is_finite() || !center_of_mass.y.is_finite() {
            return Err(at("center_of_mass must be finite".into()));
        }
        if !geometry::in_convex(&hull, center_of_mass, 1e-9 * scale) {
            return Err(at(format!(
                "the centre of mass ({}, {}) lies outside the part's convex hull",
                center_of_mass.x + origin.x,
                center_of_mass.y + origin.y
            )));
        }
        let simple = geometry::without_collinear(&vertices, 1e-9 * scale);
        let symmetry = geometry::rotational_symmetry(&simple, center_of_mass, 1e-7 * scale);
        Ok(Part {
            vertices,
            hull,
            center_of_mass,
            symmetry,
        })
    }

    /// A random star-shaped `n`-gon ([`geometry::random_polygon`]), or
    /// `None` if the draw is not a valid part (it can be degenerate).
    pub fn random(n: usize, radius: f64, rng: &mut impl rand::Rng) -> Option<Part> {
        let points = geometry::random_polygon(n, radius, rng);
        Part::new(points, None, |m| TaskError {
            file: "random".into(),
            line: 0,
            column: 0,
            message: m,
        })
        .ok()
    }

    /// The part's diameter: the largest distance between two hull vertices.
    pub fn diameter(&self) -> f64 {
        let h = &self.hull;
        h.iter()
            .flat_map(|a| h.iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max)
    }
}

/// Loads `[part]`; `dir` is where relative SVG paths are resolved.
pub fn load(src: &Source, section: &Spanned<PartSection>, dir: &Path) -> Result<Part, TaskError> {
    let s = section.get_ref();
    let com = s
        .center_of_mass
        .as_ref()
        .map(|c| Vec2::new(c.get_ref().0[0], c.get_ref().0[1]));
    let com_err = |e: TaskError| match &s.center_of_mass {
        Some(c) if e.message.contains("centre of mass") => src.error(c.span(), e.message),
        _ => e,
    };
    match (&s.vertices, &s.svg) {
        (Some(v), None) => {
            let points = v
                .get_ref()
                .iter()
                .map(|p| Vec2::new(p.0[0], p.0[1]))
                .collect();
            Part::new(points, com, |m| src.error(v.span(), m)).map_err(com_err)
        }
        (None, Some(svg)) => {
            let path = dir.join(svg.get_ref());
            let text = crate::source::read_text(&path)
                .map_err(|e| src.error(svg.span(), e.to_string()))?;
            let svg_src = Source {
                file: &path,
                text: &text,
            };
            let (points, span) = svg_polygon(&svg_src)?;
            Part::new(points, com, |m| svg_src.error(span.clone(), m)).map_err(com_err)
        }
        (Some(v), Some(_)) => {
            Err(src.error(v.span(), "give either part.vertices or part.svg, not both"))
        }
        (None, None) => Err(src.error(
            section.span(),
            "the part needs vertices = [[x, y], ...] or svg = \"file.svg\"",
        )),
    }
}

/// The one polygon in an SVG file, with the span of its element.
fn svg_polygon(src: &Source) -> Result<(Vec<Vec2>, std::ops::Range<usize>), TaskError> {
    let doc = roxmltree::Document::parse(src.text).map_err(|e| {
        let pos = e.pos();
        TaskError {
            file: src.file.to_path_buf(),
            line: pos.row as usize,
            column: pos.col as usize,
            message: format!("not valid SVG: {e}"),
        }
    })?;
    let mut found = Vec::new();
    for node in doc.descendants().filter(|n| n.is_element()) {
        let name = node.tag_name().name();
        let span = node.range();
        if node.attribute("transform").is_some() && name != "svg" {
            return Err(src.error(
                span,
                format!("<{name}> has a transform; transforms are not supported"),
            ));
        }
        let points = match name {
            "polygon" | "polyline" => points_attr(src, &node, span.clone(), name == "polyline")?,
            "rect" => {
                let num = |a: &str| {
                    node.attribute(a)
                        .unwrap_or("0")
                        .trim_end_matches("mm")
                        .parse::<f64>()
                };
                let (Ok(x), Ok(y), Ok(w), Ok(h)) =
                    (num("x"), num("y"), num("width"), num("height"))
                else {
                    return Err(src.error(span, "<rect> has a non-numeric x, y, width or height"));
                };
                vec![
                    Vec2::new(x, y),
                    Vec2::new(x + w, y),
                    Vec2::new(x + w, y + h),
                    Vec2::new(x, y + h),
                ]
            }
            "path" => path_attr(src, &node, span.clone())?,
            "circle" | "ellipse" | "line" | "text" | "image" | "use" => {
                return Err(src.error(span, format!("<{name}> is not a polygon; use <polygon>, <rect> or a straight-segment <path>")));
            }
            _ => continue,
        };
        found.push((points, span));
    }
    match found.len() {
        1 => {
            let (points, span) = found.remove(0);
            // SVG's y axis points down; flip it so the part appears as drawn.
            Ok((
                points.into_iter().map(|p| Vec2::new(p.x, -p.y)).collect(),
                span,
            ))
        }
        0 => Err(src.error(0..0, "the SVG file has no <polygon>, <rect> or <path>")),
        n => Err(src.error(
            found[1].1.clone(),
            format!("the SVG file has {n} shapes; the part must be exactly one"),
        )),
    }
}

fn points_attr(
    src: &Source,
    node: &roxmltree::Node,
    span: std::ops::Range<usize>,
    polyline: bool,
) -> Result<Vec<Vec2>, TaskError> {
    let Some(text) = node.attribute("points") else {
        return Err(src.error(span, "the polygon has no points attribute"));
    };
    let nums: Vec<f64> = text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            src.error(
                span.clone(),
                "the points attribute holds something that is not a number",
            )
        })?;
    if !nums.len().is_multiple_of(2) {
        return Err(src.error(
            span,
            "the points attribute has an odd number of coordinates",
        ));
    }
    let mut pts: Vec<Vec2> = nums.chunks(2).map(|c| Vec2::new(c[0], c[1])).collect();
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    } else if polyline {
        return Err(open_outline(src, span, "<polyline>", &pts));
    }
    Ok(pts)
}

fn path_attr(
    src: &Source,
    node: &roxmltree::Node,
    span: std::ops::Range<usize>,
) -> Result<Vec<Vec2>, TaskError> {
    use svgtypes::PathSegment as S;
    let Some(d) = node.attribute("d") else {
        return Err(src.error(span, "the path has no d attribute"));
    };
    let mut pts: Vec<Vec2> = Vec::new();
    let mut cur = Vec2::zeros();
    let mut closed = false;
    for seg in svgtypes::PathParser::from(d) {
        let seg = seg.map_err(|e| src.error(span.clone(), format!("bad path data: {e}")))?;
        if closed {
            return Err(src.error(span.clone(), "the path has more than one closed outline"));
        }
        let next = match seg {
            S::MoveTo { abs, x, y } if pts.is_empty() => {
                if abs {
                    Vec2::new(x, y)
                } else {
                    cur + Vec2::new(x, y)
                }
            }
            S::LineTo { abs, x, y } => {
                if abs {
                    Vec2::new(x, y)
                } else {
                    cur + Vec2::new(x, y)
                }
            }
            S::HorizontalLineTo { abs, x } => Vec2::new(if abs { x } else { cur.x + x }, cur.y),
            S::VerticalLineTo { abs, y } => Vec2::new(cur.x, if abs { y } else { cur.y + y }),
            S::ClosePath { .. } => {
                closed = true;
                continue;
            }
            S::MoveTo { .. } => {
                return Err(src.error(span.clone(), "the path has more than one outline"))
            }
            other => {
                return Err(src.error(span.clone(), format!("the path has a curve or arc ({other:?}); only straight segments (M, L, H, V, Z) make a polygon")));
            }
        };
        pts.push(next);
        cur = next;
    }
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    } else if !closed {
        return Err(open_outline(src, span, "<path> (no Z)", &pts));
    }
    Ok(pts)
}

/// An outline whose end is not its start: closing it silently could hide a
/// missing point.
fn open_outline(src: &Source, span: std::ops::Range<usize>, what: &str, pts: &[Vec2]) -> TaskError {
    let at = |p: Option<&Vec2>| p.map_or("none".into(), |p| format!("({}, {})", p.x, p.y));
    src.error(
        span,
        format!(
            "the {what} is open: it ends at {}, not at its start {}; end it on its first point, or use <polygon>",
            at(pts.last()),
            at(pts.first())
        ),
    )
}
