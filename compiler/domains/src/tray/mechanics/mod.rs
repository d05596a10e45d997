//! Quasi-static mechanics of a polygon in a tilted rectangular tray.
//!
//! # Model
//! After Erdmann & Mason (1988), simplified as stated here:
//! - the part is a rigid polygon (only its convex hull touches walls) with a
//!   known centre of mass; the walls have Coulomb friction `μ`, static
//!   equal to dynamic; the bottom is frictionless, or has Coulomb friction
//!   `μb` ([`bottom`]: then a tilt's size matters);
//! - a tilt sets gravity in the tray plane to the unit direction `u`
//!   (azimuth `ψ`); on a frictionless bottom its magnitude does not matter
//!   quasi-statically, and every tilt waits until the part is at rest;
//! - the tray is large against the part: a part in the middle of a wall can
//!   tip in place without reaching another wall.
//!
//! A part at rest touches one wall with a flush hull edge ([`Place::Mid`],
//! position along the wall unknown) or sits in a corner ([`Place::Corner`]:
//! flush on one wall, touching the other, so fully known).
//!
//! # A tilt
//! On a wall pressed by gravity (`u·d > 0`, `d` the wall's outward normal)
//! the part sticks if `u` lies inside the friction cone, and slides along the
//! wall otherwise. The contact force then points along `-u` (sticking) or
//! along the cone's edge (sliding); it acts on the wall and its line passes
//! through the centre of mass. If that line meets the wall outside the
//! contact segment, the part tips over the segment's end onto the next hull
//! edge, and again, until it meets inside (`roll`). A sliding part ends in
//! the corner ahead. Pressed into a corner, it rests if normal and friction
//! forces at both walls can balance it (a small linear program); without
//! friction it otherwise turns, keeping both contacts, to the next pose
//! with a flush edge. A part that gravity pulls off its wall crosses the
//! tray: from a corner its landing is computed; from the middle of a wall
//! its position is unknown, so it may land on any wall ahead.
//!
//! # Races
//! A part that must tip onto an edge while it slides (it lands on a
//! vertex, or leaves a corner along the wall it touches with a vertex)
//! races the slide: if it reaches the corner ahead before it is flush, it
//! arrives on a vertex and may jam or turn there. Quasi-statics has no
//! speeds, so the race is decided by rigid-body dynamics from rest
//! (`race_limit`): each tip's angular acceleration from the press and its
//! least lever, against the slide's acceleration over the room ahead. The
//! tips must win by [`RACE_MARGIN`] in time, or the outcome is undecided.
//! From an unknown place on a wall (pressed into it) the room ahead may be
//! nil, so tipping while sliding there is undecided. A crossing from an
//! unknown place is the exception the planner cannot do without (every
//! first tilt sends the parts on some wall across): the model keeps its
//! outcome though a part landing near the corner ahead may lose the race;
//! `gwn validate --physics` measures what that costs.
//!
//! # Confusing outcomes (the paper's section 6)
//! - **no contact**: a part sent across the tray from an unknown position
//!   that does not then slide into a corner. It may come to rest anywhere on
//!   the far wall, near or against a corner, which no state describes.
//! - **undecided**: the model cannot say where the part rests: it would
//!   balance on a vertex; in a corner with friction it cannot balance (it
//!   would turn, and may jam on two vertices); it tips while leaving a
//!   corner (it may still touch the wall it leaves, or, sliding, it may
//!   lose its race); with wall friction it slides into a corner along a
//!   wall it presses at less than [`GRAZE`]; it lands within a part size of a corner and tips or
//!   sticks there, or lands on a vertex and may lose the race; it tips while
//!   it slides from an unknown place on a wall; or a quantity is within
//!   [`EPS`] of a boundary.
//!
//! An outcome is a set of poses, or confusing; the domain prunes any action
//! that can have a confusing outcome from its node. `gwn validate --physics`
//! checks all this against rapier2d (`gwn_physics::tray`).

mod bottom;
pub use bottom::{mean_distance, BOTTOM_SLACK};
mod corner;
mod critical;
pub use critical::{classes_between, union_critical};
mod cross;
mod race;
mod wall;

use crate::part::geometry::Vec2;
use std::f64::consts::{PI, TAU};

/// Tolerance on dimensionless predicates (cosines, torque ratios) and, times
/// the part's size, on lengths.
pub const EPS: f64 = 1e-7;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Wall {
    North,
    East,
    South,
    West,
}

pub const WALLS: [Wall; 4] = [Wall::North, Wall::East, Wall::South, Wall::West];

impl Wall {
    pub fn index(self) -> usize {
        self as usize
    }

    /// The outward normal: the direction from the tray's inside into the wall.
    pub fn out(self) -> Vec2 {
        match self {
            Wall::North => Vec2::new(0.0, 1.0),
            Wall::East => Vec2::new(1.0, 0.0),
            Wall::South => Vec2::new(0.0, -1.0),
            Wall::West => Vec2::new(-1.0, 0.0),
        }
    }

    /// The wall's tangent: its outward normal turned a quarter to the left.
    pub fn along(self) -> Vec2 {
        let d = self.out();
        Vec2::new(-d.y, d.x)
    }

    pub fn name(self) -> &'static str {
        match self {
            Wall::North => "N",
            Wall::East => "E",
            Wall::South => "S",
            Wall::West => "W",
        }
    }

    pub fn word(self) -> &'static str {
        match self {
            Wall::North => "north",
            Wall::East => "east",
            Wall::South => "south",
            Wall::West => "west",
        }
    }

    /// The wall whose outward normal is `d` (an axis direction).
    fn facing(d: Vec2) -> Wall {
        WALLS
            .into_iter()
            .max_by(|a, b| a.out().dot(&d).total_cmp(&b.out().dot(&d)))
            .unwrap_or(Wall::North)
    }
}

/// A corner, by its two walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Corner {
    NorthEast,
    SouthEast,
    SouthWest,
    NorthWest,
}

pub const CORNERS: [Corner; 4] = [
    Corner::NorthEast,
    Corner::SouthEast,
    Corner::SouthWest,
    Corner::NorthWest,
];

impl Corner {
    pub fn walls(self) -> [Wall; 2] {
        match self {
            Corner::NorthEast => [Wall::North, Wall::East],
            Corner::SouthEast => [Wall::South, Wall::East],
            Corner::SouthWest => [Wall::South, Wall::West],
            Corner::NorthWest => [Wall::North, Wall::West],
        }
    }

    pub fn of(a: Wall, b: Wall) -> Option<Corner> {
        CORNERS
            .into_iter()
            .find(|c| c.walls().contains(&a) && c.walls().contains(&b) && a != b)
    }

    pub fn name(self) -> &'static str {
        match self {
            Corner::NorthEast => "NE",
            Corner::SouthEast => "SE",
            Corner::SouthWest => "SW",
            Corner::NorthWest => "NW",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Place {
    Mid(Wall),
    Corner(Corner),
}

impl Place {
    pub fn touches(self, w: Wall) -> bool {
        match self {
            Place::Mid(m) => m == w,
            Place::Corner(c) => c.walls().contains(&w),
        }
    }
}

/// A resting configuration: where, and the part's rotation (radians, modulo
/// its rotational symmetry).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub place: Place,
    pub theta: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Confusion {
    NoContact,
    Undecided,
}

pub type Outcome = Result<Vec<Pose>, Confusion>;

/// The part and the tray.
#[derive(Clone, Debug)]
pub struct Tray {
    /// Convex hull relative to the centre of mass, counter-clockwise.
    pub hull: Vec<Vec2>,
    pub width: f64,
    pub height: f64,
    pub friction: f64,
    /// Rotations that map the part onto itself repeat with this period.
    pub period: f64,
    /// Length scale for tolerances and corner clearances (the hull's
    /// diameter).
    pub size: f64,
    /// `flushes[w][i]`: the rotation laying hull edge `i` flush on wall `w`.
    flushes: [Vec<f64>; 4],
    /// Polar moment of inertia per unit mass about the centre of mass, of
    /// the hull taken as uniform: only races use it.
    inertia: f64,
    /// The bottom's friction against the in-plane gravity, `μb / tan θ`,
    /// as the least and the most it may be ([`bottom`]); `[0, 0]`: a
    /// frictionless bottom.
    bottom: [f64; 2],
    /// The mean distance of the hull's area from each hull vertex.
    spread: Vec<f64>,
}

/// How a part settles on one wall.
struct Settled {
    theta: f64,
    /// `Some(±1)`: it slides along the wall's tangent in that direction.
    slide: Option<f64>,
    tips: Vec<Tip>,
}

/// One tip onto the next hull edge.
struct Tip {
    /// The tangent direction it tips in (±1).
    dir: f64,
    /// The vertex it turns about, relative to the centre of mass, before
    /// and after the tip.
    pivot: Vec2,
    pivot_end: Vec2,
    /// The pivot's hull vertex.
    vertex: usize,
    /// How far it turns (radians), and the orientation it ends in.
    angle: f64,
    to: f64,
}

/// With wall friction, a part that slides into a corner along a wall it
/// presses at less than this angle (radians, 25°) is undecided: it hits
/// the wall ahead at speed and may turn off the wall it slid along, where
/// the corner's balance would hold it at rest (`gwn validate --physics`
/// found this at wall friction 0.6, pressed at 1.6° to 21°; see
/// docs/tray-fidelity.md).
pub const GRAZE: f64 = 25.0 * PI / 180.0;

/// How much faster than the slide a tip must be to count as done first:
/// the model's estimate of the times (from rest, each tip's least torque)
/// is taken as good within this factor.
pub const RACE_MARGIN: f64 = 2.0;

impl Tray {
    pub fn new(hull: Vec<Vec2>, width: f64, height: f64, friction: f64, symmetry: usize) -> Tray {
        let size = hull
            .iter()
            .flat_map(|a| hull.iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        let mut tray = Tray {
            hull,
            width,
            height,
            friction,
            period: TAU / symmetry.max(1) as f64,
            size,
            flushes: Default::default(),
            inertia: 0.0,
            bottom: [0.0; 2],
            spread: Vec::new(),
        };
        tray.inertia = crate::part::geometry::polar_inertia(&tray.hull).abs();
        for w in WALLS {
            tray.flushes[w.index()] = (0..tray.hull.len())
                .map(|i| tray.flush_angle(w, i))
                .collect();
        }
        tray
    }

    /// `theta` in `[0, period)`.
    pub fn normalize(&self, theta: f64) -> f64 {
        let t = theta.rem_euclid(self.period);
        if self.period - t < 1e-9 {
            0.0
        } else {
            t
        }
    }

    pub fn points(&self, theta: f64) -> Vec<Vec2> {
        let (s, c) = theta.sin_cos();
        self.hull
            .iter()
            .map(|p| Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y))
            .collect()
    }

    fn support(points: &[Vec2], d: Vec2) -> f64 {
        points.iter().map(|p| p.dot(&d)).fold(f64::MIN, f64::max)
    }

    /// Where the wall lies along its outward normal.
    pub fn offset(&self, w: Wall) -> f64 {
        match w {
            Wall::North => self.height,
            Wall::East => self.width,
            Wall::South | Wall::West => 0.0,
        }
    }

    /// The rotation that lays hull edge `i` (from vertex `i` to `i + 1`)
    /// flush on wall `w`.
    pub fn flush(&self, w: Wall, i: usize) -> f64 {
        self.flushes[w.index()][i % self.hull.len()]
    }

    fn flush_angle(&self, w: Wall, i: usize) -> f64 {
        let n = self.hull.len();
        let e = self.hull[(i + 1) % n] - self.hull[i];
        let normal = Vec2::new(e.y, -e.x);
        let d = w.out();
        self.normalize(d.y.atan2(d.x) - normal.y.atan2(normal.x))
    }

    /// Edges that rest flush on a wall when gravity presses straight into
    /// it: the centre of mass projects strictly inside them.
    pub fn stable(&self, w: Wall) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        let margin = EPS * self.size;
        for i in 0..self.hull.len() {
            let theta = self.flush(w, i);
            let (lo, hi, _, _) = self.contact(&self.points(theta), w);
            if lo < -margin && hi > margin && !out.iter().any(|t| self.same(*t, theta)) {
                out.push(theta);
            }
        }
        out
    }

    pub fn same(&self, a: f64, b: f64) -> bool {
        let d = (a - b).rem_euclid(self.period);
        d.min(self.period - d) < 1e-7
    }

    /// The contact vertices' tangent coordinates on wall `w` (relative to
    /// the centre of mass) and the centre's distance from the wall.
    fn contact(&self, points: &[Vec2], w: Wall) -> (f64, f64, usize, usize) {
        let d = w.out();
        let t = w.along();
        let h = Self::support(points, d);
        let (mut lo, mut hi, mut ilo, mut ihi) = (f64::MAX, f64::MIN, 0, 0);
        for (i, p) in points.iter().enumerate() {
            if p.dot(&d) >= h - EPS * self.size {
                let tau = p.dot(&t);
                if tau < lo {
                    (lo, ilo) = (tau, i);
                }
                if tau > hi {
                    (hi, ihi) = (tau, i);
                }
            }
        }
        (lo, hi, ilo, ihi)
    }

    /// The centre of mass of a part resting on wall `w` at tangent
    /// coordinate `along` (a mid-wall pose placed somewhere).
    pub fn wall_center(&self, w: Wall, theta: f64, along: f64) -> Vec2 {
        let reach = Self::support(&self.points(theta), w.out());
        (self.offset(w) - reach) * w.out() + along * w.along()
    }

    /// The centre of mass of a part at rest in `corner`.
    pub fn corner_center(&self, corner: Corner, theta: f64) -> Vec2 {
        let points = self.points(theta);
        corner
            .walls()
            .iter()
            .map(|w| (self.offset(*w) - Self::support(&points, w.out())) * w.out())
            .sum()
    }

    /// The poses a part at rest in `pose` may reach under gravity `u`.
    pub fn tilt(&self, pose: Pose, u: Vec2) -> Outcome {
        if let Some(held) = self.held_by_bottom(pose) {
            return held;
        }
        let mut out = match pose.place {
            Place::Mid(w) => self.tilt_mid(w, pose.theta, u),
            Place::Corner(c) => self.tilt_corner(c, pose.theta, u),
        }?;
        for p in &mut out {
            p.theta = self.normalize(p.theta);
        }
        let mut unique: Vec<Pose> = Vec::new();
        for p in out {
            if !unique
                .iter()
                .any(|q| q.place == p.place && self.same(q.theta, p.theta))
            {
                unique.push(p);
            }
        }
        Ok(unique)
    }

    /// The tangent coordinates of wall `w`'s two ends.
    pub fn ends(&self, w: Wall) -> Vec<f64> {
        WALLS
            .into_iter()
            .filter(|x| x.out().dot(&w.along()).abs() > 0.5)
            .map(|x| self.offset(x) * x.out().dot(&w.along()))
            .collect()
    }

    /// The part's extent from wall `w`, `[near, far]`, in a pose: `None` when
    /// the pose does not fix it (a part in the middle of a perpendicular
    /// wall may be anywhere along it).
    pub fn extent(&self, pose: Pose, w: Wall) -> Option<(f64, f64)> {
        let points = self.points(pose.theta);
        let d = w.out();
        let depth = Self::support(&points, d) + Self::support(&points, -d);
        let across = match w {
            Wall::North | Wall::South => self.height,
            Wall::East | Wall::West => self.width,
        };
        match pose.place {
            Place::Mid(m) if m == w => Some((0.0, depth)),
            Place::Mid(m) if m.out().dot(&d) < -0.5 => Some((across - depth, across)),
            Place::Mid(_) => None,
            Place::Corner(c) => {
                let center = self.corner_center(c, pose.theta);
                let gap = self.offset(w) - center.dot(&d);
                Some((
                    gap - Self::support(&points, d),
                    gap + Self::support(&points, -d),
                ))
            }
        }
    }

    /// Where [`Tray::extent`] is `None` (a part mid-wall on a wall
    /// perpendicular to `w`): the part's depth from `w` and the room its
    /// near side has, `[0, room]`, along its own wall.
    pub fn loose_extent(&self, pose: Pose, w: Wall) -> Option<(f64, f64)> {
        if self.extent(pose, w).is_some() {
            return None;
        }
        let points = self.points(pose.theta);
        let d = w.out();
        let depth = Self::support(&points, d) + Self::support(&points, -d);
        let across = match w {
            Wall::North | Wall::South => self.height,
            Wall::East | Wall::West => self.width,
        };
        Some((depth, (across - depth).max(0.0)))
    }
}

/// Unit gravity direction at azimuth `psi`.
pub fn gravity(psi: f64) -> Vec2 {
    Vec2::new(psi.cos(), psi.sin())
}

#[cfg(test)]
mod tests;
