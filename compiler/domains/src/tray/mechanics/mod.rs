//! Quasi-static mechanics of a polygon in a tilted rectangular tray.
//!
//! # Model
//! After Erdmann & Mason (1988), simplified as stated here:
//! - the part is a rigid polygon (only its convex hull touches walls) with a
//!   known centre of mass; the tray bottom is frictionless and the walls have
//!   Coulomb friction `μ`, static equal to dynamic;
//! - a tilt sets gravity in the tray plane to the unit direction `u`
//!   (azimuth `ψ`); its magnitude does not matter quasi-statically, and
//!   every tilt waits until the part is at rest;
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
//!   lose its race); it lands within a part size of a corner and tips or
//!   sticks there, or lands on a vertex and may lose the race; it tips while
//!   it slides from an unknown place on a wall; or a quantity is within
//!   [`EPS`] of a boundary.
//!
//! An outcome is a set of poses, or confusing; the domain prunes any action
//! that can have a confusing outcome from its node. `gwn validate --physics`
//! checks all this against rapier2d ([`crate::physics::tray`]).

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
    /// The vertex it turns about, relative to the centre of mass.
    pivot: Vec2,
    /// How far it turns (radians), and the orientation it ends in.
    angle: f64,
    to: f64,
}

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

    /// Stick or slide on wall `w` pressed by `u`, and tip until the contact
    /// force's line meets the contact segment.
    fn roll(&self, w: Wall, theta: f64, u: Vec2) -> Result<Settled, Confusion> {
        let (d, t) = (w.out(), w.along());
        let (press, tang) = (u.dot(&d), u.dot(&t));
        if press < EPS {
            return Err(Confusion::Undecided);
        }
        let excess = tang.abs() - self.friction * press;
        if excess.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        let slide = (excess > 0.0).then_some(tang.signum());
        // Direction from the centre of mass along the contact force's line
        // to the wall.
        let line = match slide {
            None => u,
            Some(s) => d + self.friction * s * t,
        };
        let (theta, tips) = self.tip_over(w, theta, line)?;
        Ok(Settled { theta, slide, tips })
    }

    /// Tips a part on wall `w` until the contact force's line, direction
    /// `line` from the centre of mass, meets the contact segment.
    fn tip_over(&self, w: Wall, theta: f64, line: Vec2) -> Result<(f64, Vec<Tip>), Confusion> {
        let d = w.out();
        let slope = line.dot(&w.along()) / line.dot(&d);
        let n = self.hull.len();
        let mut theta = theta;
        let mut tips: Vec<Tip> = Vec::new();
        for _ in 0..=n {
            let points = self.points(theta);
            let (lo, hi, ilo, ihi) = self.contact(&points, w);
            let h = Self::support(&points, d);
            let hit = h * slope;
            let margin = EPS * self.size;
            if hit > lo + margin && hit < hi - margin {
                return Ok((theta, tips));
            }
            let dir = if hit >= hi + margin {
                1.0
            } else if hit <= lo - margin {
                -1.0
            } else {
                return Err(Confusion::Undecided);
            };
            if tips.last().is_some_and(|l| l.dir != dir) {
                // It would come back: a rest on a vertex.
                return Err(Confusion::Undecided);
            }
            // Counter-clockwise, the edge after the +t end goes up on the
            // +t side; the edge before the -t end on the -t side.
            let (edge, pivot) = if dir > 0.0 {
                (ihi, points[ihi])
            } else {
                ((ilo + n - 1) % n, points[ilo])
            };
            let to = self.flush(w, edge);
            let turn = (to - theta).rem_euclid(self.period);
            tips.push(Tip {
                dir,
                pivot,
                angle: turn.min(self.period - turn),
                to,
            });
            theta = to;
        }
        Err(Confusion::Undecided)
    }

    /// For a part that starts from `center` at rest, crosses a gap `gap`
    /// to wall `w` (0 if it is on it) and slides on it in direction
    /// `sigma` while tipping through `tips` from `theta`: the largest
    /// `x = |tangential| / press` of gravity at which every tip surely ends
    /// before the part can reach the wall ahead.
    ///
    /// Gravity's press `p` on the wall turns the part about a tip's pivot
    /// `c` with angular acceleration `p |c × l| / (I + |c|²)`, `l` the
    /// contact force's direction; the slide accelerates at
    /// `p (x - μ)`, and the gap ahead shrinks by `gap · x` where it lands.
    /// From rest the tips take `(Σ √(2 angle / α))²` against the slide's
    /// `2 L / a`; both scale as `1 / p`, so the race is won below one `x`.
    fn race_limit(
        &self,
        w: Wall,
        sigma: f64,
        theta: f64,
        tips: &[Tip],
        center: Vec2,
        gap: f64,
    ) -> f64 {
        let (d, t) = (w.out(), w.along());
        let line = d + self.friction * sigma * t;
        let mut root = 0.0;
        for tip in tips {
            let lever = crate::part::geometry::cross(tip.pivot, line).abs();
            if lever < EPS * self.size {
                return self.friction;
            }
            root += (tip.angle * (self.inertia + tip.pivot.norm_squared()) / lever).sqrt();
        }
        let k = RACE_MARGIN * RACE_MARGIN * root * root;
        let ahead = Wall::facing(sigma * t);
        let reach = std::iter::once(theta)
            .chain(tips.iter().map(|tip| tip.to))
            .map(|th| Self::support(&self.points(th), ahead.out()))
            .fold(f64::MIN, f64::max);
        let room = self.offset(ahead) - reach - center.dot(&ahead.out());
        (room + k * self.friction) / (k + gap)
    }

    /// Whether a part settled as `s` on wall `w` (from `theta`, see
    /// [`Self::race_limit`]) is surely flush before it can reach the
    /// corner: no tip, or tips quick enough against the slide.
    fn tips_in_time(
        &self,
        w: Wall,
        s: &Settled,
        theta: f64,
        u: Vec2,
        center: Vec2,
        gap: f64,
    ) -> bool {
        let Some(sigma) = s.slide else {
            return true;
        };
        if s.tips.is_empty() {
            return true;
        }
        let x = u.dot(&w.along()).abs() / u.dot(&w.out());
        x < self.race_limit(w, sigma, theta, &s.tips, center, gap) - EPS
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

    /// Torque limits of the normal forces on a part pressed into `corner`
    /// by `u`: 0 must lie strictly between them for it to balance.
    fn corner_torque(&self, corner: Corner, theta: f64, u: Vec2) -> (f64, f64) {
        let points = self.points(theta);
        let [a, b] = corner.walls();
        let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
        let (alo, ahi, _, _) = self.contact(&points, a);
        let (blo, bhi, _, _) = self.contact(&points, b);
        // Normal forces pa, pb at tangent coordinates tau give torque
        // pa * tau_a + pb * tau_b about the centre.
        (pa * alo + pb * blo, pa * ahi + pb * bhi)
    }

    /// A part pressed into `corner` by `u` rests if wall forces within the
    /// friction cones can balance it ([`holds`]). Otherwise, on frictionless
    /// walls, it turns the way the torque drives it, keeping both contacts,
    /// to the next pose with an edge flush on either wall, and again;
    /// turning back means it would rest on two vertices. With friction it
    /// may jam part way, so that is left undecided.
    fn corner_rest(&self, corner: Corner, theta: f64, u: Vec2) -> Outcome {
        let margin = EPS * self.size;
        let [a, b] = corner.walls();
        if self.friction > 0.0 {
            let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
            return if holds(&self.corner_rows(corner, theta), pa, pb) {
                Ok(vec![Pose {
                    place: Place::Corner(corner),
                    theta,
                }])
            } else {
                // It turns, and friction at both walls may jam it part way,
                // resting on two vertices: not a state.
                Err(Confusion::Undecided)
            };
        }
        let flush: Vec<f64> = (0..self.hull.len())
            .flat_map(|i| [self.flush(a, i), self.flush(b, i)])
            .collect();
        let mut theta = theta;
        let mut last = 0.0;
        for _ in 0..=flush.len() {
            let (low, high) = self.corner_torque(corner, theta, u);
            if low < -margin && high > margin {
                return Ok(vec![Pose {
                    place: Place::Corner(corner),
                    theta,
                }]);
            }
            if low.abs() <= margin || high.abs() <= margin {
                return Err(Confusion::Undecided);
            }
            let dir = if low > 0.0 { 1.0 } else { -1.0 };
            if last == -dir {
                return Err(Confusion::Undecided);
            }
            last = dir;
            let step = flush
                .iter()
                .map(|f| (dir * (f - theta)).rem_euclid(self.period))
                .filter(|d| *d > 1e-9)
                .fold(f64::MAX, f64::min);
            if step == f64::MAX {
                return Err(Confusion::Undecided);
            }
            theta = self.normalize(theta + dir * step);
        }
        Err(Confusion::Undecided)
    }

    /// The balance of a part in `corner` as homogeneous linear constraints
    /// `row · (pa, pb, fa, fb) >= 0`: `pa`, `pb` gravity's components into
    /// the two walls, `fa`, `fb` the friction forces along them. Rows: the
    /// four friction-cone sides, then the torque limits (divided by the
    /// part's size) of the normal forces spread over the contacts.
    fn corner_rows(&self, corner: Corner, theta: f64) -> [[f64; 4]; 6] {
        let points = self.points(theta);
        let [a, b] = corner.walls();
        let (alo, ahi, _, _) = self.contact(&points, a);
        let (blo, bhi, _, _) = self.contact(&points, b);
        let (ha, hb) = (
            Self::support(&points, a.out()),
            Self::support(&points, b.out()),
        );
        // Wall b's friction pushes along a's normal and the other way round:
        // Na = pa + sb fb, Nb = pb + sa fa.
        let sa = a.along().dot(&b.out());
        let sb = b.along().dot(&a.out());
        let mu = self.friction;
        let k = 1.0 / self.size;
        [
            [mu, 0.0, -1.0, mu * sb],
            [mu, 0.0, 1.0, mu * sb],
            [0.0, mu, mu * sa, -1.0],
            [0.0, mu, mu * sa, 1.0],
            [
                -alo * k,
                -blo * k,
                -(sa * blo + ha) * k,
                -(sb * alo + hb) * k,
            ],
            [ahi * k, bhi * k, (sa * bhi + ha) * k, (sb * ahi + hb) * k],
        ]
    }

    /// Where a part on wall `w` ends after settling `s` under `u`.
    fn after(&self, w: Wall, s: &Settled, u: Vec2, from_corner: Option<Wall>) -> Outcome {
        match s.slide {
            None => Ok(vec![Pose {
                place: Place::Mid(w),
                theta: s.theta,
            }]),
            Some(dir) => {
                let ahead = Wall::facing(dir * w.along());
                if from_corner == Some(ahead) {
                    return Err(Confusion::Undecided);
                }
                let corner = Corner::of(w, ahead).ok_or(Confusion::Undecided)?;
                self.corner_rest(corner, s.theta, u)
            }
        }
    }

    /// The poses a part at rest in `pose` may reach under gravity `u`.
    pub fn tilt(&self, pose: Pose, u: Vec2) -> Outcome {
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

    fn tilt_mid(&self, w: Wall, theta: f64, u: Vec2) -> Outcome {
        let press = u.dot(&w.out());
        if press.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        if press > 0.0 {
            let s = self.roll(w, theta, u)?;
            if s.slide.is_some() && !s.tips.is_empty() {
                return Err(Confusion::Undecided);
            }
            return self.after(w, &s, u, None);
        }
        // Across the tray from an unknown position: any wall ahead.
        let mut out = Vec::new();
        for ahead in WALLS {
            let p = u.dot(&ahead.out());
            if p.abs() < EPS {
                return Err(Confusion::Undecided);
            }
            if p < 0.0 {
                continue;
            }
            let s = self.roll(ahead, theta, u)?;
            if s.slide.is_none() {
                return Err(Confusion::NoContact);
            }
            out.extend(self.after(ahead, &s, u, None)?);
        }
        Ok(out)
    }

    fn tilt_corner(&self, c: Corner, theta: f64, u: Vec2) -> Outcome {
        let [a, b] = c.walls();
        let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
        if pa.abs() < EPS || pb.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        match (pa > 0.0, pb > 0.0) {
            (true, true) => self.corner_rest(c, theta, u),
            (true, false) => self.leave_corner(c, a, b, theta, u),
            (false, true) => self.leave_corner(c, b, a, theta, u),
            (false, false) => self.cross_from(self.corner_center(c, theta), theta, u),
        }
    }

    /// In corner `c`, pressed into wall `on` only, away from wall `off`.
    fn leave_corner(&self, c: Corner, on: Wall, off: Wall, theta: f64, u: Vec2) -> Outcome {
        let s = self.roll(on, theta, u)?;
        let toward_off = on.along().dot(&off.out()).signum();
        if s.tips.iter().any(|tip| tip.dir == toward_off) {
            return Err(Confusion::Undecided);
        }
        match (s.slide, s.tips.is_empty()) {
            // It does not move.
            (None, true) => Ok(vec![Pose {
                place: Place::Corner(c),
                theta,
            }]),
            // Tipping away from `off` lifts the part off it, though perhaps
            // by less than it can tell: it may still touch.
            (None, false) => Err(Confusion::Undecided),
            (Some(_), _) => {
                // Tipping while it slides races the slide to the corner.
                if !self.tips_in_time(on, &s, theta, u, self.corner_center(c, theta), 0.0) {
                    return Err(Confusion::Undecided);
                }
                self.after(on, &s, u, Some(off))
            }
        }
    }

    /// The tangent coordinates of wall `w`'s two ends.
    pub fn ends(&self, w: Wall) -> Vec<f64> {
        WALLS
            .into_iter()
            .filter(|x| x.out().dot(&w.along()).abs() > 0.5)
            .map(|x| self.offset(x) * x.out().dot(&w.along()))
            .collect()
    }

    /// Across the tray from a known centre `center`.
    fn cross_from(&self, center: Vec2, theta: f64, u: Vec2) -> Outcome {
        let points = self.points(theta);
        let mut hits: Vec<(f64, Wall)> = WALLS
            .into_iter()
            .filter(|w| u.dot(&w.out()) > 0.0)
            .map(|w| {
                let gap = self.offset(w) - Self::support(&points, w.out()) - center.dot(&w.out());
                (gap / u.dot(&w.out()), w)
            })
            .collect();
        hits.sort_by(|x, y| x.0.total_cmp(&y.0));
        let Some(&(s, w)) = hits.first() else {
            return Err(Confusion::Undecided);
        };
        if hits.get(1).is_some_and(|h| h.0 - s < EPS * self.size) {
            return Err(Confusion::Undecided);
        }
        let landed = center + s * u;
        let settled = self.roll(w, theta, u)?;
        // Near a corner the other wall may block the part tipping about the
        // vertex it lands on (it sweeps within `size` of it), and a part
        // resting there may touch that wall.
        let (_, _, lo, _) = self.contact(&points, w);
        let along = (landed + points[lo]).dot(&w.along());
        let clear = self
            .ends(w)
            .iter()
            .all(|end| (end - along).abs() > self.size);
        if !clear && (settled.slide.is_none() || !settled.tips.is_empty()) {
            return Err(Confusion::Undecided);
        }
        if !self.tips_in_time(w, &settled, theta, u, center, s * u.dot(&w.out())) {
            return Err(Confusion::Undecided);
        }
        self.after(w, &settled, u, None)
    }

    /// Azimuths where some outcome from one of `poses` may change: the
    /// wall directions, the friction cones' edges, lines from the centre of
    /// mass through a vertex (tipping), the corner-balance limits and the
    /// directions from a corner pose to where two walls' landings tie.
    pub fn critical(&self, poses: &[Pose]) -> Vec<f64> {
        let mut out = Vec::new();
        let cone = self.friction.atan();
        for w in WALLS {
            let d = w.out();
            let base = d.y.atan2(d.x);
            out.extend([base + PI / 2.0, base - PI / 2.0, base + cone, base - cone]);
        }
        // Tipping changes where the stick line from the centre of mass
        // passes a contact vertex: an end of a flush edge, or the vertex a
        // translating part lands on.
        let n = self.hull.len();
        for w in WALLS {
            for i in 0..n {
                let points = self.points(self.flush(w, i));
                for p in [points[i], points[(i + 1) % n]] {
                    out.push(p.y.atan2(p.x));
                }
                for x in WALLS {
                    let (_, _, lo, hi) = self.contact(&points, x);
                    for p in [points[lo], points[hi]] {
                        out.push(p.y.atan2(p.x));
                    }
                }
            }
        }
        let dir = |v: Vec2| v.y.atan2(v.x);
        // Corner balance limits, for every pose a part may turn through in
        // a corner.
        for c in CORNERS {
            let [a, b] = c.walls();
            for i in 0..n {
                for theta in [self.flush(a, i), self.flush(b, i)] {
                    let points = self.points(theta);
                    let (alo, ahi, _, _) = self.contact(&points, a);
                    let (blo, bhi, _, _) = self.contact(&points, b);
                    for (ta, tb) in [(alo, blo), (ahi, bhi)] {
                        let normal = ta * a.out() + tb * b.out();
                        if normal.norm() > EPS {
                            let base = dir(normal);
                            out.extend([base + PI / 2.0, base - PI / 2.0]);
                        }
                    }
                    if self.friction > 0.0 {
                        for (pa, pb) in holding_limits(&self.corner_rows(c, theta)) {
                            out.push(dir(pa * a.out() + pb * b.out()));
                        }
                    }
                }
            }
        }
        for pose in poses {
            let Place::Corner(c) = pose.place else {
                continue;
            };
            let points = self.points(pose.theta);
            let center = self.corner_center(c, pose.theta);
            // Where tipping stops winning its race with a slide, on each
            // wall the part leaves along or lands on.
            for w in WALLS {
                let (d, t) = (w.out(), w.along());
                let [a, b] = c.walls();
                // Leaving the corner along one of its walls, it slides away
                // from the other; landing on another wall, either way.
                let (gap, other) = if w == a || w == b {
                    (0.0, Some(if w == a { b } else { a }))
                } else {
                    let gap = self.offset(w) - Self::support(&points, d) - center.dot(&d);
                    (gap, None)
                };
                for sigma in [1.0, -1.0] {
                    if other.is_some_and(|o| (sigma * t).dot(&o.out()) > 0.0) {
                        continue;
                    }
                    let line = d + self.friction * sigma * t;
                    if let Ok((_, tips)) = self.tip_over(w, pose.theta, line) {
                        if !tips.is_empty() {
                            let x = self.race_limit(w, sigma, pose.theta, &tips, center, gap);
                            // Below the cone it does not slide: no race.
                            if x > self.friction {
                                out.push(dir(d + x * sigma * t));
                            }
                        }
                    }
                }
            }
            // Landings must be clear of the corners.
            for x in WALLS {
                let (_, _, lo, _) = self.contact(&points, x);
                let base = (self.offset(x) - Self::support(&points, x.out())) * x.out();
                for end in self.ends(x) {
                    for a in [end - self.size, end + self.size] {
                        let v = base + (a - points[lo].dot(&x.along())) * x.along() - center;
                        if v.norm() > EPS {
                            out.push(dir(v));
                        }
                    }
                }
            }
            for k in CORNERS {
                let [x, y] = k.walls();
                let gap = |w: Wall| {
                    self.offset(w) - Self::support(&points, w.out()) - center.dot(&w.out())
                };
                let v = gap(x) * x.out() + gap(y) * y.out();
                if v.norm() > EPS {
                    out.push(dir(v));
                }
            }
        }
        let mut out: Vec<f64> = out.into_iter().map(|a| a.rem_euclid(TAU)).collect();
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        out
    }

    /// The classes of azimuths: the middle of each gap between consecutive
    /// critical azimuths and the gap's width, skipping gaps narrower than
    /// `min_gap`.
    pub fn classes(&self, poses: &[Pose], min_gap: f64) -> Vec<(f64, f64)> {
        let c = self.critical(poses);
        let mut out = Vec::new();
        for (k, a) in c.iter().enumerate() {
            let b = c.get(k + 1).copied().unwrap_or(c[0] + TAU);
            if b - a >= min_gap {
                out.push((((a + b) / 2.0).rem_euclid(TAU), b - a));
            }
        }
        out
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
}

/// Whether friction forces `(fa, fb)` satisfy every row with margin
/// [`EPS`] for gravity components `(pa, pb)`: a 2-D feasibility test by
/// the vertices of the region (bounded by a box of 10 times gravity).
fn holds(rows: &[[f64; 4]; 6], pa: f64, pb: f64) -> bool {
    let mut lines: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [r[2], r[3], r[0] * pa + r[1] * pb - EPS])
        .collect();
    let bound = 10.0;
    lines.extend([
        [1.0, 0.0, bound],
        [-1.0, 0.0, bound],
        [0.0, 1.0, bound],
        [0.0, -1.0, bound],
    ]);
    let ok = |x: f64, y: f64| lines.iter().all(|l| l[0] * x + l[1] * y + l[2] >= -1e-12);
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (p, q) = (lines[i], lines[j]);
            let det = p[0] * q[1] - p[1] * q[0];
            if det.abs() < 1e-12 {
                continue;
            }
            let x = (-p[2] * q[1] + q[2] * p[1]) / det;
            let y = (-p[0] * q[2] + q[0] * p[2]) / det;
            if ok(x, y) {
                return true;
            }
        }
    }
    false
}

/// The gravity directions `(pa, pb)` where [`holds`] may change: rays of
/// the cone of feasible `(pa, pb, fa, fb)`, three rows tight.
fn holding_limits(rows: &[[f64; 4]; 6]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 0..6 {
        for j in i + 1..6 {
            for k in j + 1..6 {
                let m = [rows[i], rows[j], rows[k]];
                // The null vector of three rows in 4-D, by cofactors.
                let minor = |c: [usize; 3]| {
                    let e = |r: usize, col: usize| m[r][c[col]];
                    e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1))
                        - e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0))
                        + e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0))
                };
                let z = [
                    minor([1, 2, 3]),
                    -minor([0, 2, 3]),
                    minor([0, 1, 3]),
                    -minor([0, 1, 2]),
                ];
                for sign in [1.0, -1.0] {
                    let z = z.map(|v| v * sign);
                    let feasible = rows
                        .iter()
                        .all(|r| r.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>() >= -1e-9);
                    if feasible && z[0] > 1e-12 && z[1] > 1e-12 {
                        out.push((z[0], z[1]));
                    }
                }
            }
        }
    }
    out
}

/// Unit gravity direction at azimuth `psi`.
pub fn gravity(psi: f64) -> Vec2 {
    Vec2::new(psi.cos(), psi.sin())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::geometry::random_polygon;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A `w` x `h` rectangle centred on its centre of mass.
    fn rectangle(w: f64, h: f64, friction: f64) -> Tray {
        let hull = vec![
            Vec2::new(-w / 2.0, -h / 2.0),
            Vec2::new(w / 2.0, -h / 2.0),
            Vec2::new(w / 2.0, h / 2.0),
            Vec2::new(-w / 2.0, h / 2.0),
        ];
        Tray::new(hull, 300.0, 200.0, friction, 2)
    }

    fn deg(a: f64) -> f64 {
        a.to_radians()
    }

    fn mid(w: Wall, theta: f64) -> Pose {
        Pose {
            place: Place::Mid(w),
            theta,
        }
    }

    #[test]
    fn straight_down_a_stable_edge_stays() {
        let t = rectangle(40.0, 20.0, 0.3);
        let lying = t.flush(Wall::South, 0);
        assert_eq!(t.stable(Wall::South).len(), 2);
        let out = t
            .tilt(mid(Wall::South, lying), gravity(deg(-90.0)))
            .unwrap();
        assert_eq!(out, vec![mid(Wall::South, lying)]);
    }

    #[test]
    fn friction_cone_decides_stick_or_slide() {
        // atan(0.3) = 16.7°: 10° off the normal sticks, 30° slides east.
        let t = rectangle(40.0, 20.0, 0.3);
        let lying = t.flush(Wall::South, 0);
        let stick = t
            .tilt(mid(Wall::South, lying), gravity(deg(-80.0)))
            .unwrap();
        assert_eq!(stick, vec![mid(Wall::South, lying)]);
        let slide = t
            .tilt(mid(Wall::South, lying), gravity(deg(-60.0)))
            .unwrap();
        assert_eq!(slide.len(), 1);
        assert_eq!(slide[0].place, Place::Corner(Corner::SouthEast));
        // The corner pose's centre is half the sides from both walls.
        let c = t.corner_center(Corner::SouthEast, slide[0].theta);
        assert!((c - Vec2::new(300.0 - 20.0, 10.0)).norm() < 1e-9, "{c:?}");
    }

    #[test]
    fn a_tall_part_tips_over_onto_its_side() {
        // Standing on its 10 mm end, 60 mm tall: the stick line leaves the
        // base beyond atan(5 / 30) = 9.5° off the normal.
        let t = rectangle(60.0, 10.0, 1.0);
        let standing = t.flush(Wall::South, 1);
        let lying = t.flush(Wall::South, 0);
        let upright = t
            .tilt(mid(Wall::South, standing), gravity(deg(-85.0)))
            .unwrap();
        assert_eq!(upright, vec![mid(Wall::South, standing)]);
        let fallen = t
            .tilt(mid(Wall::South, standing), gravity(deg(-70.0)))
            .unwrap();
        assert_eq!(fallen.len(), 1);
        assert!(t.same(fallen[0].theta, lying), "{fallen:?}");
        assert_eq!(fallen[0].place, Place::Mid(Wall::South));
    }

    #[test]
    fn crossing_from_an_unknown_place_ends_in_the_corner_ahead() {
        let t = rectangle(40.0, 20.0, 0.3);
        let on_north = t.flush(Wall::North, 0);
        let out = t
            .tilt(mid(Wall::North, on_north), gravity(deg(-45.0)))
            .unwrap();
        assert!(!out.is_empty());
        assert!(out
            .iter()
            .all(|p| p.place == Place::Corner(Corner::SouthEast)));
        // Nearly straight across, it may rest anywhere on the south wall.
        assert_eq!(
            t.tilt(mid(Wall::North, on_north), gravity(deg(-89.0))),
            Err(Confusion::NoContact)
        );
    }

    #[test]
    fn a_corner_pose_crosses_to_a_known_landing() {
        let t = rectangle(40.0, 20.0, 0.3);
        let theta = t.flush(Wall::South, 0);
        let corner = Pose {
            place: Place::Corner(Corner::SouthWest),
            theta,
        };
        // Straight north from the south-west corner: it lands against the
        // north wall, and slides back west (the tilt leans 30° west).
        let out = t.tilt(corner, gravity(deg(120.0))).unwrap();
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].place, Place::Corner(Corner::NorthWest));
    }

    /// A part that tips while it slides races the slide to the corner
    /// ahead; whether it is flush by then depends on speeds the model does
    /// not have (the engine's parts often arrive mid-tip).
    #[test]
    fn tipping_while_sliding_is_undecided() {
        // Standing on its 10 mm end and sliding (30° off the normal, past
        // the 16.7° cone): the cone's line leaves the base, so it tips too.
        let t = rectangle(60.0, 10.0, 0.3);
        let standing = t.flush(Wall::South, 1);
        assert_eq!(
            t.tilt(mid(Wall::South, standing), gravity(deg(-60.0))),
            Err(Confusion::Undecided)
        );
        // A triangle in the south-west corner, flush on the south wall,
        // touching the west wall with a vertex, sent north along the west
        // wall: it must turn to lie flush on it while it slides.
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(40.0, 0.0),
            Vec2::new(10.0, 25.0),
        ];
        let com = crate::part::geometry::centroid(&pts);
        let t = Tray::new(pts.iter().map(|p| p - com).collect(), 300.0, 200.0, 0.0, 1);
        let corner = Pose {
            place: Place::Corner(Corner::SouthWest),
            theta: t.flush(Wall::South, 0),
        };
        // Pressed lightly into the west wall, the slide wins the race.
        assert_eq!(
            t.tilt(corner, gravity(deg(95.0))),
            Err(Confusion::Undecided)
        );
        // Pressed hard, it is flush long before it nears the north wall.
        let out = t.tilt(corner, gravity(deg(150.0))).unwrap();
        assert!(
            out.iter()
                .all(|p| p.place == Place::Corner(Corner::NorthWest)),
            "{out:?}"
        );
        // In between, the race is lost exactly where the limit says.
        let center = t.corner_center(Corner::SouthWest, corner.theta);
        let (_, tips) = t
            .tip_over(Wall::West, corner.theta, Wall::West.out())
            .unwrap();
        assert!(!tips.is_empty());
        // The sign of north along the west wall.
        let sigma = Wall::West.along().y;
        let x = t.race_limit(Wall::West, sigma, corner.theta, &tips, center, 0.0);
        let at = |x: f64| {
            let u = Wall::West.out() + x * sigma * Wall::West.along();
            t.tilt(corner, u / u.norm())
        };
        assert!(at(x * 0.99).is_ok(), "{x}");
        assert_eq!(at(x * 1.01), Err(Confusion::Undecided));
    }

    /// Within a class of azimuths every pose has the same outcome: the
    /// critical azimuths are all the boundaries there are.
    #[test]
    fn outcomes_are_constant_between_critical_azimuths() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for n in [3, 4, 6, 9] {
            let pts = random_polygon(n, 20.0, &mut rng);
            let com = crate::part::geometry::centroid(&pts);
            let hull: Vec<Vec2> = crate::part::geometry::convex_hull(&pts)
                .iter()
                .map(|p| p - com)
                .collect();
            for friction in [0.0, 0.3] {
                let t = Tray::new(hull.clone(), 400.0, 300.0, friction, 1);
                let mut poses: Vec<Pose> = Vec::new();
                for w in WALLS {
                    for theta in t.stable(w) {
                        poses.push(mid(w, theta));
                        for c in CORNERS.into_iter().filter(|c| c.walls().contains(&w)) {
                            poses.push(Pose {
                                place: Place::Corner(c),
                                theta,
                            });
                        }
                    }
                }
                let critical = t.critical(&poses);
                let reps = t.classes(&poses, 0.0);
                for _ in 0..200 {
                    let psi = rng.random_range(0.0..TAU);
                    let k = critical.partition_point(|c| *c < psi);
                    let (lo, hi) = match k {
                        0 => (critical[critical.len() - 1] - TAU, critical[0]),
                        k if k == critical.len() => (critical[k - 1], critical[0] + TAU),
                        k => (critical[k - 1], critical[k]),
                    };
                    if (psi - lo).min(hi - psi) < 1e-6 {
                        continue;
                    }
                    let mid_angle = ((lo + hi) / 2.0).rem_euclid(TAU);
                    let rep = reps
                        .iter()
                        .map(|c| c.0)
                        .find(|r| (r - mid_angle).abs() < 1e-9)
                        .expect("a representative per class");
                    for p in &poses {
                        let a = t.tilt(*p, gravity(psi));
                        let b = t.tilt(*p, gravity(rep));
                        assert_eq!(a, b, "n {n} mu {friction} pose {p:?} at {psi} vs {rep}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 5000, "{checked}");
    }
}
