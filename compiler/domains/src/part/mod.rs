//! The `[part]` section shared by the polygon domains: a rigid planar
//! polygon given by its vertices (mm, either winding) or by an SVG file, and
//! its centre of mass.
//!
//! SVG input is one closed shape, read by [`svg`] (its module doc gives
//! the rules: units, curves, precision). An outline may also be a CSV file
//! of `x,y` lines (`outline = "part.csv"`, read by [`outline`]): for large
//! parts, much cheaper to read than a TOML array.

pub mod geometry;
pub mod kernel;
pub mod outline;
pub mod several;
pub mod svg;

pub use several::{load_all, Catalog, Entries, Identity, Variant};

use crate::source::{Pair, Source, TaskError};
use geometry::Vec2;
use gwn_planner::limits::Deadline;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Lengths below this (mm) count as zero in validation.
pub const EPS_MM: f64 = 1e-9;

/// A vertex within this fraction of the part's size (mm across) of the
/// line through its neighbours is collinear with them, for the symmetry.
pub const COLLINEAR: f64 = 1e-12;

pub use crate::ranges::MAX_SIZE_MM;

/// A part may lie at most this many of its sizes from the origin: its
/// coordinates then still hold the shape to about 1e-7 of its size.
pub const MAX_OFFSET_SIZES: f64 = 1e8;

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct PartSection {
    vertices: Option<Spanned<Vec<Pair>>>,
    svg: Option<Spanned<String>>,
    /// A CSV file of the vertices, `x,y` a line ([`outline`]).
    outline: Option<Spanned<String>>,
    center_of_mass: Option<Spanned<Pair>>,
    /// The part's name: required with several `[[part]]` entries.
    pub name: Option<Spanned<String>>,
    /// The part may come flipped (its mirror image is a second identity).
    pub mirror: Option<Spanned<bool>>,
    /// Outlines within this (mm) of the drawing are planned for.
    pub tolerance_mm: Option<Spanned<f64>>,
}

impl PartSection {
    /// With `mirror = true`.
    pub fn mirror_flag(&self) -> bool {
        self.mirror.as_ref().is_some_and(|m| *m.get_ref())
    }

    /// The keys that name a part among several, for a domain that builds
    /// its section with [`PartSection::new`].
    pub fn with_identity(
        mut self,
        name: Option<Spanned<String>>,
        mirror: Option<Spanned<bool>>,
        tolerance_mm: Option<Spanned<f64>>,
    ) -> PartSection {
        self.name = name;
        self.mirror = mirror;
        self.tolerance_mm = tolerance_mm;
        self
    }

    /// The `outline` key (a CSV file of the vertices), for a domain that
    /// builds its section with [`PartSection::new`].
    pub fn with_outline(mut self, outline: Option<Spanned<String>>) -> PartSection {
        self.outline = outline;
        self
    }

    /// A section from its fields, for a domain whose `[part]` has more
    /// keys of its own (the squeeze domain's `prior`).
    pub(crate) fn new(
        vertices: Option<Spanned<Vec<Pair>>>,
        svg: Option<Spanned<String>>,
        center_of_mass: Option<Spanned<Pair>>,
    ) -> PartSection {
        PartSection {
            vertices,
            svg,
            outline: None,
            center_of_mass,
            name: None,
            mirror: None,
            tolerance_mm: None,
        }
    }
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
    /// The part's size across, once its coordinates are known to be
    /// finite, few enough mm and near enough the origin to hold its shape.
    fn extent(
        points: &[Vec2],
        com: Option<Vec2>,
        at: &impl Fn(String, &[usize]) -> TaskError,
    ) -> Result<f64, TaskError> {
        if points.len() < 3 {
            let m = format!("a part needs at least 3 vertices, found {}", points.len());
            return Err(at(m, &[]));
        }
        for (i, p) in points.iter().enumerate() {
            if !p.x.is_finite() || !p.y.is_finite() {
                let m = format!("vertex {i} has a non-finite coordinate ({}, {})", p.x, p.y);
                return Err(at(m, &[i]));
            }
        }
        if let Some(c) = com.filter(|c| !c.x.is_finite() || !c.y.is_finite()) {
            let m = format!("the centre of mass ({}, {}) must be finite", c.x, c.y);
            return Err(at(m, &[]));
        }
        let origin = points[0];
        let (lo, hi) = points
            .iter()
            .fold((origin, origin), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let size = (hi - lo).max();
        if size > MAX_SIZE_MM {
            return Err(at(format!(
            "the part is {size:e} mm across; parts may be at most {MAX_SIZE_MM:e} mm across (are the coordinates in mm?)"
        ), &[]));
        }
        let far = lo.abs().max().max(hi.abs().max());
        // (A part of no size is refused below, for its duplicate points.)
        if size > 0.0 && far > MAX_OFFSET_SIZES * size {
            return Err(at(format!(
            "the part is {size:e} mm across but {far:e} mm from the origin: its coordinates cannot hold its shape accurately; draw it nearer the origin"
        ), &[]));
        }
        Ok(size)
    }

    /// Validates a polygon; `at` locates errors (vertex indexes are named in
    /// the message). The part is kept relative to its first vertex, so that
    /// a part drawn far from the origin is computed as accurately as one
    /// drawn at it. Its checks stop once past `limit` (`--time-limit`).
    pub fn new(
        points: Vec<Vec2>,
        com: Option<Vec2>,
        limit: Option<Deadline>,
        at: impl Fn(String) -> TaskError,
    ) -> Result<Part, TaskError> {
        Part::located(points, com, limit, |m, _| at(m))
    }

    /// [`Part::new`], `at` also given the indexes of the vertices an error
    /// names (in the order given), to locate it by them.
    pub fn located(
        mut points: Vec<Vec2>,
        mut com: Option<Vec2>,
        limit: Option<Deadline>,
        at: impl Fn(String, &[usize]) -> TaskError,
    ) -> Result<Part, TaskError> {
        let deadline = |doing: &str| {
            crate::source::check_deadline(limit, doing).map_err(|e| at(e.to_string(), &[]))
        };
        deadline("reading the part")?;
        let size = Part::extent(&points, com, &at)?;
        let origin = points[0];
        for p in points.iter_mut() {
            *p -= origin;
        }
        com = com.map(|c| c - origin);
        if let Some((i, j)) = geometry::near_duplicate(&points, EPS_MM) {
            let m = format!(
                "vertices {i} and {j} are the same point ({}, {})",
                points[i].x + origin.x,
                points[i].y + origin.y
            );
            return Err(at(m, &[i, j]));
        }
        deadline("checking the part's vertices")?;
        if let Some((i, j)) = geometry::self_intersection(&points) {
            let n = points.len();
            let m = format!(
                "the outline intersects itself: edge {i} (vertices {i}-{}) crosses edge {j} (vertices {j}-{})",
                (i + 1) % n,
                (j + 1) % n
            );
            return Err(at(m, &[i, (i + 1) % n, j, (j + 1) % n]));
        }
        deadline("checking that the part's outline does not cross itself")?;
        let area = geometry::signed_area(&points);
        let scale = points.iter().map(|p| p.norm()).fold(1.0, f64::max);
        if area.abs() <= EPS_MM * scale {
            return Err(at("the part has zero area".into(), &[]));
        }
        let mut vertices = points;
        if area < 0.0 {
            vertices.reverse();
        }
        let hull = geometry::convex_hull(&vertices);
        deadline("computing the part's convex hull")?;
        let centroid = geometry::centroid(&vertices);
        let center_of_mass = com.unwrap_or(centroid);
        if !center_of_mass.x.is_finite() || !center_of_mass.y.is_finite() {
            return Err(at("center_of_mass must be finite".into(), &[]));
        }
        if !geometry::in_convex(&hull, center_of_mass, 1e-9 * scale) {
            let m = format!(
                "the centre of mass ({}, {}) lies outside the part's convex hull",
                center_of_mass.x + origin.x,
                center_of_mass.y + origin.y
            );
            return Err(at(m, &[]));
        }
        // Relative to the part's size, and far above the rounding of the
        // products that test it (about 1e-16 of the size): a regular
        // polygon of up to three million vertices keeps them all.
        let simple = geometry::without_collinear(&vertices, COLLINEAR * size);
        if simple.len() < 3 {
            let m = format!(
                "the outline is a line: every vertex lies within {:.1e} mm of the line through its neighbours",
                COLLINEAR * size
            );
            return Err(at(m, &[]));
        }
        deadline("checking the part's symmetry")?;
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
        Part::new(points, None, None, |m| TaskError {
            file: "random".into(),
            line: 0,
            column: 0,
            message: m,
        })
        .ok()
    }

    /// The part's diameter: the largest distance between two hull vertices
    /// (rotating calipers over the antipodal pairs, `O(n)`).
    pub fn diameter(&self) -> f64 {
        geometry::hull_diameter(&self.hull)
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
    match (&s.vertices, &s.svg, &s.outline) {
        (Some(v), None, None) => {
            let points = v
                .get_ref()
                .iter()
                .map(|p| Vec2::new(p.0[0], p.0[1]))
                .collect();
            Part::new(points, com, src.deadline, |m| src.error(v.span(), m)).map_err(com_err)
        }
        (None, Some(svg), None) => {
            let path = dir.join(svg.get_ref());
            let text = crate::source::read_text(&path, src.limit)
                .map_err(|e| src.error(svg.span(), e.to_string()))?;
            let svg_src = Source {
                file: &path,
                text: &text,
                limit: src.limit,
                deadline: src.deadline,
            };
            let (points, span) = svg::polygon(&svg_src)?;
            Part::new(points, com, svg_src.deadline, |m| {
                svg_src.error(span.clone(), m)
            })
            .map_err(com_err)
        }
        (None, None, Some(csv)) => {
            let path = dir.join(csv.get_ref());
            let text = crate::source::read_text(&path, src.limit)
                .map_err(|e| src.error(csv.span(), e.to_string()))?;
            let mut outline = outline::Csv::parse(&path, &text)?;
            let points = std::mem::take(&mut outline.points);
            Part::located(points, com, src.deadline, |m, named| {
                outline.error(m, named)
            })
            .map_err(com_err)
        }
        (None, None, None) => Err(src.error(
            section.span(),
            "the part needs vertices = [[x, y], ...], svg = \"file.svg\" or outline = \"file.csv\"",
        )),
        _ => {
            let given = [
                s.vertices.as_ref().map(|v| ("vertices", v.span())),
                s.svg.as_ref().map(|v| ("svg", v.span())),
                s.outline.as_ref().map(|v| ("outline", v.span())),
            ];
            let given: Vec<_> = given.into_iter().flatten().collect();
            let names: Vec<String> = given.iter().map(|(k, _)| format!("part.{k}")).collect();
            let at = given.get(1).map_or(section.span(), |g| g.1.clone());
            Err(src.error(
                at,
                format!(
                    "give one of part.vertices, part.svg and part.outline, not {}",
                    names.join(" and ")
                ),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn triangle() -> Vec<Vec2> {
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(40.0, 0.0),
            Vec2::new(10.0, 25.0),
        ]
    }

    fn error(m: String) -> TaskError {
        TaskError {
            file: "t.toml".into(),
            line: 0,
            column: 0,
            message: m,
        }
    }

    #[test]
    fn checking_a_part_honours_the_deadline_it_is_given() {
        let past = Deadline::after(Instant::now(), 1e-9);
        std::thread::sleep(std::time::Duration::from_millis(1));
        let e = Part::new(triangle(), None, Some(past), error).unwrap_err();
        assert!(
            e.message
                .starts_with("the time limit of 0.000000001 s was reached while reading the part"),
            "{e}"
        );
        assert!(crate::source::is_limit(&e), "{e}");
        let later = Deadline::after(Instant::now(), 60.0);
        assert!(Part::new(triangle(), None, Some(later), error).is_ok());
        assert!(Part::new(triangle(), None, None, error).is_ok());
    }
}
