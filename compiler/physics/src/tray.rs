//! Independent physics check of one tray tilt, simulated with `rapier2d`.
//!
//! # What it models
//! The tray bottom is the simulation plane, frictionless unless the setup
//! gives it Coulomb friction ([`bottom`]), so the forces on the
//! part are gravity's in-plane component, the walls, the bottom's friction
//! and a little velocity damping. The part is a dynamic body with its origin at
//! the given centre of mass, its collider the convex hull, mass 1 and the
//! polar inertia of a uniform hull. The four walls are fixed half-planes
//! with Coulomb friction `friction` (both colliders carry it, combined with
//! `Min`) and no restitution.
//!
//! Lengths are divided by the part's radius `R` (the farthest hull vertex
//! from the centre of mass), so rapier's default length scale fits. Gravity
//! is `gravity` radii/s² along `u = (cos ψ, sin ψ)`; its true magnitude
//! `g sin(tilt)` only sets the time scale of a quasi-static motion. A
//! speed governor and a little damping keep speeds low, so impacts do not
//! throw the part about: a stand-in for the quasi-static assumption that,
//! unlike heavy damping, does not slow a slide that barely beats friction.
//! After every step the governor scales the linear and the angular
//! velocity by one factor, the largest that keeps both within `max_speed`
//! and `max_spin`: the part moves the same way, only slower, and points in
//! contact keep moving along the wall. (Capping the two separately did
//! not: a part sliding flush along a wall crept round by tens of degrees.)
//! A tilt ends when, over `rest_steps` steps, the part has
//! moved and turned less than `rest_speed` (radii/s, rad/s) allows, or
//! after `max_steps` (then `settled` is false).
//!
//! While the servos move, gravity changes ([`Transit`]): the caller gives
//! it as a function of time, in real units, and the engine scales it.
//!
//! It shares no code with the planner's tray mechanics (`gwn_domains::tray::mechanics`).

mod bottom;

use bottom::Bottom;
use rapier2d::prelude::*;

/// The part and the tray, in millimetres and radians.
#[derive(Clone, Debug)]
pub struct TraySetup {
    /// Convex hull, relative to the centre of mass.
    pub hull: Vec<[f64; 2]>,
    pub width: f64,
    pub height: f64,
    pub friction: f64,
    /// Coulomb friction against the tray's bottom (`μb`; 0: frictionless,
    /// see [`bottom`]); it acts only where the [`Transit`]
    /// gives gravity's full magnitude.
    pub bottom_friction: f64,
}

/// A part's pose in the tray: its centre of mass (mm) and rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartPose {
    pub center: [f64; 2],
    pub theta: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct TiltResult {
    pub pose: PartPose,
    pub settled: bool,
    /// Whether the part touches (within `touch_gap` radii) the north, east,
    /// south and west walls.
    pub touching: [bool; 4],
    pub steps: usize,
}

#[derive(Clone, Copy, Debug)]
pub struct TiltParams {
    pub dt: f64,
    pub gravity: f64,
    pub linear_damping: f64,
    pub angular_damping: f64,
    /// Speed limits (radii/s, rad/s), enforced after every step.
    pub max_speed: f64,
    pub max_spin: f64,
    pub rest_speed: f64,
    pub rest_steps: usize,
    pub max_steps: usize,
    pub touch_gap: f64,
}

impl Default for TiltParams {
    fn default() -> Self {
        TiltParams {
            dt: 1.0 / 240.0,
            gravity: 20.0,
            linear_damping: 0.5,
            angular_damping: 2.0,
            max_speed: 0.1,
            max_spin: 0.3,
            rest_speed: 1e-3,
            rest_steps: 240,
            max_steps: 200_000,
            touch_gap: 0.02,
        }
    }
}

/// How gravity's in-plane component changes over one tilt, in mm/s²:
/// while the servos move (`transit`, a function of the time since the
/// tilt began, in seconds, `None` once they are done), then `held`.
///
/// The engine's `gravity` (radii/s²) stands for `reference` (mm/s²),
/// which fixes the engine's time scale: a real second is
/// `sqrt(reference / (R · gravity))` engine seconds, `R` the part's radius
/// in mm. A tilt is not at rest before its transit ends.
pub struct Transit<'a> {
    pub transit: &'a dyn Fn(f64) -> Option<[f64; 2]>,
    pub held: [f64; 2],
    pub reference: f64,
    /// Gravity's full magnitude (mm/s²), whose part normal to the tray
    /// (`sqrt(full² - |in-plane|²)`) presses the part on the bottom; 0:
    /// the bottom is not modelled.
    pub full: f64,
}

/// Tilts the tray toward azimuth `psi` with the part at rest in `start`,
/// and lets it come to rest.
pub fn tilt(setup: &TraySetup, start: PartPose, psi: f64) -> TiltResult {
    tilt_with(setup, start, psi, &TiltParams::default())
}

/// A tilt toward `psi` applied at once, at the engine's `gravity`.
pub fn tilt_with(setup: &TraySetup, start: PartPose, psi: f64, p: &TiltParams) -> TiltResult {
    let held = Transit {
        transit: &|_| None,
        held: [psi.cos(), psi.sin()],
        reference: 1.0,
        full: 0.0,
    };
    tilt_through(setup, start, &held, p)
}

/// A tilt of size `size` (radians) toward `psi` applied at once, at the
/// engine's `gravity`; the bottom's friction presses with `cos size`.
pub fn tilt_sized(
    setup: &TraySetup,
    start: PartPose,
    psi: f64,
    size: f64,
    p: &TiltParams,
) -> TiltResult {
    let (s, c) = size.sin_cos();
    let held = Transit {
        transit: &|_| None,
        held: [psi.cos() * s, psi.sin() * s],
        reference: s,
        full: s.hypot(c),
    };
    tilt_through(setup, start, &held, p)
}

/// A tilt whose in-plane gravity follows `g`.
pub fn tilt_through(setup: &TraySetup, start: PartPose, g: &Transit, p: &TiltParams) -> TiltResult {
    let radius = setup
        .hull
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max)
        .max(1e-9);
    let scaled: Vec<Vector> = setup
        .hull
        .iter()
        .map(|v| Vector::new((v[0] / radius) as Real, (v[1] / radius) as Real))
        .collect();
    let (w, h) = (setup.width / radius, setup.height / radius);
    let failed = TiltResult {
        pose: start,
        settled: false,
        touching: [false; 4],
        steps: 0,
    };
    let Some(mut world) = World::build(setup, &scaled, start, radius, p) else {
        return failed;
    };
    // From mm/s² to the engine's units, and engine time to real seconds.
    let to_engine = p.gravity / g.reference.max(1e-12);
    let real_seconds = (radius * p.gravity / g.reference.max(1e-12)).sqrt();
    let engine = |v: [f64; 2]| Vector::new((v[0] * to_engine) as Real, (v[1] * to_engine) as Real);
    let held = engine(g.held);
    let bottom = Bottom::new(
        setup.bottom_friction,
        &scaled,
        f64::from(polar_inertia(&scaled)),
    );
    let normal = |v: [f64; 2]| {
        (g.full * g.full - v[0] * v[0] - v[1] * v[1])
            .max(0.0)
            .sqrt()
            * to_engine
    };
    let mut rest = Rest::new(start, radius);
    let mut steps = 0;
    while steps < p.max_steps {
        let moving = (g.transit)(steps as f64 * p.dt * real_seconds);
        let Some(before) = world.bodies.get(world.part).map(|b| *b.position()) else {
            return failed;
        };
        world.step(moving.map_or(held, engine));
        steps += 1;
        let Some(body) = world.bodies.get_mut(world.part) else {
            return failed;
        };
        bottom.apply(body, before, normal(moving.unwrap_or(g.held)), p.dt);
        govern(body, p);
        if !rest.track(body, moving.is_some(), p) {
            return failed;
        }
        if rest.calm >= p.rest_steps {
            break;
        }
    }
    let Some(body) = world.bodies.get(world.part) else {
        return failed;
    };
    let theta = start.theta + rest.turned;
    let (center, touching) = at_rest(body, &scaled, theta, (w, h), p.touch_gap);
    TiltResult {
        pose: PartPose {
            center: [center[0] * radius, center[1] * radius],
            theta,
        },
        settled: rest.calm >= p.rest_steps,
        touching,
        steps,
    }
}

/// The rapier world of one tilt: the part, the four walls and the solver.
struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    part: RigidBodyHandle,
    integration: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad: DefaultBroadPhase,
    narrow: NarrowPhase,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    soft: SoftBodySet,
    ccd: CCDSolver,
}

impl World {
    /// The part at `start` (hull `scaled`, in radii) in a tray of
    /// `setup`'s size; `None` if the hull is not convex.
    fn build(
        setup: &TraySetup,
        scaled: &[Vector],
        start: PartPose,
        radius: f64,
        p: &TiltParams,
    ) -> Option<World> {
        let (w, h) = (setup.width / radius, setup.height / radius);
        let polygon = ConvexPolygon::from_convex_polyline_unmodified(scaled.to_vec())?;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let friction = setup.friction as Real;
        let inertia = polar_inertia(scaled);
        let part = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(
                    (start.center[0] / radius) as Real,
                    (start.center[1] / radius) as Real,
                ))
                .rotation(start.theta as Real)
                .linear_damping(p.linear_damping as Real)
                .angular_damping(p.angular_damping as Real)
                .can_sleep(false),
        );
        colliders.insert_with_parent(
            wall_contact(
                ColliderBuilder::new(SharedShape::new(polygon))
                    .mass_properties(MassProperties::new(Vector::ZERO, 1.0, inertia)),
                friction,
            ),
            part,
            &mut bodies,
        );
        // Walls: half-planes whose normals point into the tray.
        for (at, normal) in [
            (Vector::new(0.0, h as Real), Vector::new(0.0, -1.0)),
            (Vector::new(w as Real, 0.0), Vector::new(-1.0, 0.0)),
            (Vector::new(0.0, 0.0), Vector::new(0.0, 1.0)),
            (Vector::new(0.0, 0.0), Vector::new(1.0, 0.0)),
        ] {
            let body = bodies.insert(RigidBodyBuilder::fixed().translation(at));
            colliders.insert_with_parent(
                wall_contact(
                    ColliderBuilder::new(SharedShape::halfspace(normal)),
                    friction,
                ),
                body,
                &mut bodies,
            );
        }
        Some(World {
            bodies,
            colliders,
            part,
            integration: IntegrationParameters {
                dt: p.dt as Real,
                length_unit: 1.0,
                ..IntegrationParameters::default()
            },
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad: DefaultBroadPhase::default(),
            narrow: NarrowPhase::new(),
            joints: ImpulseJointSet::new(),
            multibody: MultibodyJointSet::new(),
            soft: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        })
    }

    /// One step under `gravity` (engine units).
    fn step(&mut self, gravity: Vector) {
        self.pipeline.step(
            gravity,
            &self.integration,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            &mut self.soft,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

/// A speed governor: the part moves as slowly as quasi-statics wants,
/// without the drag that damping would add to a slow slide.
fn govern(body: &mut RigidBody, p: &TiltParams) {
    let v = body.linvel();
    let w = body.angvel();
    let speed = f64::from(v.length());
    let scale = (p.max_speed / speed.max(1e-12))
        .min(p.max_spin / f64::from(w.abs()).max(1e-12))
        .min(1.0);
    if scale < 1.0 {
        body.set_linvel(v * scale as Real, true);
        body.set_angvel(w * scale as Real, true);
    }
}

/// The rest test's state: how far the part has turned since the start and
/// how long it has stayed within the window it last left.
struct Rest {
    calm: usize,
    turned: f64,
    last_angle: f64,
    window: (f64, f64, f64),
}

impl Rest {
    fn new(start: PartPose, radius: f64) -> Rest {
        Rest {
            calm: 0,
            turned: 0.0,
            last_angle: start.theta,
            window: (start.center[0] / radius, start.center[1] / radius, 0.0),
        }
    }

    /// Follows the part one step on; false if its pose is no longer finite.
    fn track(&mut self, body: &RigidBody, moving: bool, p: &TiltParams) -> bool {
        let rot = body.rotation();
        let angle = f64::from(rot.sin()).atan2(f64::from(rot.cos()));
        let mut d = angle - self.last_angle;
        d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        self.turned += d;
        self.last_angle = angle;
        let t = body.translation();
        let at = (f64::from(t.x), f64::from(t.y), self.turned);
        if !at.0.is_finite() || !at.1.is_finite() || !self.turned.is_finite() {
            return false;
        }
        // At rest: over the whole window it moved and turned less than
        // `rest_speed` allows (a slow creep is not rest).
        self.calm += 1;
        let limit = p.rest_speed * self.calm as f64 * p.dt;
        let moved = (at.0 - self.window.0).hypot(at.1 - self.window.1);
        if moving || moved > limit || (at.2 - self.window.2).abs() > limit {
            self.window = at;
            self.calm = 0;
        }
        true
    }
}

/// The part's centre (in radii) and the walls it touches in a `w` × `h`
/// tray, turned to `theta`.
fn at_rest(
    body: &RigidBody,
    scaled: &[Vector],
    theta: f64,
    (w, h): (f64, f64),
    gap: f64,
) -> ([f64; 2], [bool; 4]) {
    let t = body.translation();
    let (cx, cy) = (f64::from(t.x), f64::from(t.y));
    let (s, c) = theta.sin_cos();
    let pts: Vec<(f64, f64)> = scaled
        .iter()
        .map(|v| {
            let (x, y) = (f64::from(v.x), f64::from(v.y));
            (cx + c * x - s * y, cy + s * x + c * y)
        })
        .collect();
    let max_y = pts.iter().map(|q| q.1).fold(f64::MIN, f64::max);
    let max_x = pts.iter().map(|q| q.0).fold(f64::MIN, f64::max);
    let min_y = pts.iter().map(|q| q.1).fold(f64::MAX, f64::min);
    let min_x = pts.iter().map(|q| q.0).fold(f64::MAX, f64::min);
    let touching = [h - max_y < gap, w - max_x < gap, min_y < gap, min_x < gap];
    ([cx, cy], touching)
}

/// The part's and the walls' contact: Coulomb friction `friction`, no
/// restitution (both sides carry it, combined with `Min`).
fn wall_contact(c: ColliderBuilder, friction: Real) -> ColliderBuilder {
    c.friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .restitution_combine_rule(CoefficientCombineRule::Min)
}

/// Polar moment of inertia per unit mass of a uniform convex polygon about
/// the origin.
fn polar_inertia(v: &[Vector]) -> Real {
    let (mut twice_area, mut twelve_polar) = (0.0, 0.0);
    for (p, q) in v.iter().zip(v.iter().cycle().skip(1)) {
        let (px, py, qx, qy) = (
            f64::from(p.x),
            f64::from(p.y),
            f64::from(q.x),
            f64::from(q.y),
        );
        let cross = px * qy - py * qx;
        twice_area += cross;
        twelve_polar += cross * (px * px + py * py + px * qx + py * qy + qx * qx + qy * qy);
    }
    let j = (twelve_polar / (6.0 * twice_area)).abs();
    (if j.is_finite() && j > 1e-6 { j } else { 0.5 }) as Real
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bar() -> TraySetup {
        TraySetup {
            hull: vec![[-20.0, -10.0], [20.0, -10.0], [20.0, 10.0], [-20.0, 10.0]],
            width: 200.0,
            height: 150.0,
            friction: 0.3,
            bottom_friction: 0.0,
        }
    }

    #[test]
    fn slides_into_the_corner_beyond_the_friction_cone() {
        let start = PartPose {
            center: [100.0, 10.0],
            theta: 0.0,
        };
        // 60° off the south wall's normal: slides east into the corner.
        let r = tilt(&bar(), start, (-30f64).to_radians());
        assert!(r.settled, "{r:?}");
        assert_eq!(r.touching, [false, true, true, false], "{r:?}");
        assert!((r.pose.center[0] - 180.0).abs() < 0.5, "{r:?}");
        assert!(r.pose.theta.abs() < 0.01, "{r:?}");
        // 10° off: sticks where it is.
        let r = tilt(&bar(), start, (-80f64).to_radians());
        assert!(r.settled && (r.pose.center[0] - 100.0).abs() < 0.5, "{r:?}");
        assert_eq!(r.touching, [false, false, true, false], "{r:?}");
    }

    /// The transit is applied: a second of gravity toward -30° first slides
    /// the bar east, although the held tilt (-80°) would keep it where it
    /// is; gravity that only shrinks to zero and grows again (through
    /// level) leaves it there.
    #[test]
    fn the_transit_moves_the_part_before_the_held_tilt() {
        let start = PartPose {
            center: [100.0, 10.0],
            theta: 0.0,
        };
        let g = 1000.0;
        let at = |deg: f64, k: f64| {
            let r = deg.to_radians();
            [k * g * r.cos(), k * g * r.sin()]
        };
        let swept = Transit {
            transit: &|t| (t < 1.0).then(|| at(-30.0, 1.0)),
            held: at(-80.0, 1.0),
            reference: g,
            full: 0.0,
        };
        let p = TiltParams::default();
        let r = tilt_through(&bar(), start, &swept, &p);
        assert!(r.settled && r.pose.center[0] > 101.0, "{r:?}");
        let level = Transit {
            transit: &|t| (t < 2.0).then(|| at(-80.0, (1.0 - t).abs())),
            held: at(-80.0, 1.0),
            reference: g,
            full: 0.0,
        };
        let r = tilt_through(&bar(), start, &level, &p);
        assert!(r.settled && (r.pose.center[0] - 100.0).abs() < 0.5, "{r:?}");
        assert_eq!(r.touching, [false, false, true, false], "{r:?}");
        assert!(
            r.steps > 240 + 2 * 240,
            "no rest before the transit ends: {r:?}"
        );
    }

    /// A part sliding flush along a wall keeps its orientation. A governor
    /// that capped the speed and the spin separately made this pentagon
    /// creep round by 32° on the way (its contact points no longer moved
    /// along the wall); one factor for both keeps them on it.
    #[test]
    fn a_flush_slide_does_not_turn_the_part() {
        let pentagon = [
            [7.379, 4.534],
            [0.733, 13.421],
            [-15.733, 3.306],
            [-6.226, -6.790],
            [8.507, -9.320],
        ];
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for (p, q) in pentagon.iter().zip(pentagon.iter().cycle().skip(1)) {
            let c = p[0] * q[1] - q[0] * p[1];
            (a, cx, cy) = (a + c / 2.0, cx + (p[0] + q[0]) * c, cy + (p[1] + q[1]) * c);
        }
        let com = [cx / (6.0 * a), cy / (6.0 * a)];
        let setup = TraySetup {
            hull: pentagon
                .iter()
                .map(|p| [p[0] - com[0], p[1] - com[1]])
                .collect(),
            width: 200.0,
            height: 150.0,
            friction: 0.3,
            bottom_friction: 0.0,
        };
        // Edge 0-1 flush against the north wall, 25 mm short of the east
        // wall; the tilt slides it east into the corner.
        let e = [
            pentagon[0][0] - pentagon[1][0],
            pentagon[0][1] - pentagon[1][1],
        ];
        let theta = -e[1].atan2(e[0]);
        let (s, c) = theta.sin_cos();
        let rotated: Vec<[f64; 2]> = setup
            .hull
            .iter()
            .map(|v| [c * v[0] - s * v[1], s * v[0] + c * v[1]])
            .collect();
        let top = rotated.iter().map(|v| v[1]).fold(f64::MIN, f64::max);
        let east = rotated.iter().map(|v| v[0]).fold(f64::MIN, f64::max);
        let start = PartPose {
            center: [200.0 - east - 25.0, 150.0 - top - 0.01],
            theta,
        };
        let r = tilt(&setup, start, 48.75f64.to_radians());
        assert!(r.settled, "{r:?}");
        assert_eq!(r.touching, [true, true, false, false], "{r:?}");
        assert!((r.pose.theta - theta).abs().to_degrees() < 0.1, "{r:?}");
    }
}
