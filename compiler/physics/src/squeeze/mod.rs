//! Independent physics check of a single parallel-jaw squeeze, simulated with `rapier2d`.
//!
//! # What it models
//!
//! A planar convex part (its convex hull, in millimetres) lies on a *frictionless* support
//! plane, so in 2D there is no gravity and the only forces on the part come from the two jaws
//! (plus a small velocity damping that makes the motion quasi-static, see below). The part is a
//! dynamic rigid body whose origin is the given centre of mass: it rotates about that point and
//! translates freely. Its collider is the convex hull; its mass is normalised to 1 and its
//! rotational inertia is the polar moment of a uniform hull about the given centre of mass (the
//! inertia only affects transients, not where a quasi-static squeeze ends).
//!
//! The jaws are two rigid, parallel, infinitely broad plates: half-plane colliders whose
//! boundary lines are the jaw faces, on position-based kinematic bodies driven along the squeeze
//! direction `u = (cos alpha, sin alpha)`. (Half-planes rather than long thin boxes: with boxes,
//! rapier's convex-convex contact search sometimes lost the contact of a corner pressed into
//! the jaw and let the part tip past its resting edge.) Jaw-part contacts use Coulomb friction
//! with coefficient exactly `SqueezeSetup::friction` (both colliders carry that coefficient,
//! combined with [`CoefficientCombineRule::Min`]) and zero restitution.
//!
//! # How a squeeze is driven
//!
//! All lengths inside the simulation are divided by the part's radius `R` (largest distance of a
//! hull vertex from the centre of mass), so the tolerances below are relative to the part size
//! and rapier's default length scale (objects of about one unit) fits every part.
//!
//! 1. *Approach.* The jaw faces start at `+-(1 + start_clearance) * R` from the centre of
//!    mass, which is outside the part in every orientation, and move toward each other at
//!    `approach_speed`, slowing to `squeeze_speed` within `slow_zone` of the part. Each jaw
//!    stops `hold_gap` short of the part's current supporting line (the extreme projection of
//!    the hull vertices onto `u`). So neither jaw touches the part before the other one is
//!    there too: the pushing phase that would precede the second contact in a real gripper is
//!    left out. Both jaws touch the part at the same moment.
//! 2. *Squeeze.* Once both jaws are at their hold gaps, they close as one symmetric mechanism:
//!    both by the same amount each step, at `squeeze_speed`, and never open. A jaw may go at
//!    most `max_penetration` past the part's current supporting line on its side, and the two
//!    together at most twice that; when either jaw reaches its limit, both wait. The limits are
//!    recomputed every step from the part's pose, so the jaws stop when further motion would
//!    squash the part, and a kinematic body never drives deep into a part that cannot give way.
//!    While the part can turn to reduce its width, the jaws keep closing and the contacts turn
//!    it. When it can't (the width is at a local minimum, or friction jams it), the jaws stay
//!    at the penetration limit. Closing both jaws together matters with friction: if one jaw
//!    could keep closing while the other waits, it would force the part to creep round even
//!    where friction should hold it.
//! 3. *At rest.* The squeeze ends as *settled* once, for `settle_steps` consecutive steps, the
//!    jaws have been held back by the penetration limit and both have pressed on the part (a
//!    contact with a positive impulse), while the part turned by less than
//!    `angular_speed_tolerance` and moved along `u` by less than `linear_speed_tolerance`
//!    times the window's duration (measured from the window's start, so contact jitter that
//!    doesn't move the part on balance is tolerated). Sliding along the jaws is ignored: it
//!    doesn't change the squeeze, and a part held between frictionless jaws may keep drifting
//!    slowly that way. Otherwise the squeeze stops after `max_steps` and reports
//!    `settled = false`.
//!
//! The simulation runs in the jaw frame (`u` along +x): the part starts rotated by
//! `theta - alpha`. The setup has no gravity and no preferred direction, so this is the same as
//! rotating the jaws by `alpha`, and the reported orientation is `theta` plus the total
//! (unwrapped) rotation the part made.
//!
//! Solver settings that differ from rapier's defaults: contact recycling is off (contacts are
//! recomputed every step, since the part turns slowly), and friction also acts while
//! penetrations are pushed out (`friction_in_bias_pass`), because otherwise that correction
//! slides a jammed part by a few tenths of a degree.
//!
//! # Assumptions and limits
//!
//! * Quasi-static: jaw speed is small and the part is damped (`linear_damping`,
//!   `angular_damping`), so inertia has no visible effect on where the part ends. The damping
//!   acts like a weak viscous support friction. Against the squeezing forces it is negligible,
//!   but it's what stops free drift along the jaws.
//! * Both jaws touch the part at once (see *Approach*). Any rotation that a single jaw would
//!   cause by pushing the part before the second jaw arrives is not modelled.
//! * Rigid bodies with slightly soft contacts: at rest, `separation_mm` is the part's width
//!   along `u` minus at most about `2 * max_penetration * R` (0.1 mm for a 45 mm part).
//! * The final angle is accurate to about 0.1 degree. A part that starts within a few
//!   hundredths of a degree of a local *maximum* of its width (an unstable equilibrium) can
//!   stay there (reported as settled) or leave it to either side.
//! * With friction, the part jams where the line through its two contacts is within the
//!   friction angle `atan(friction)` of `u`, and otherwise slides to a width minimum. A start
//!   within about a degree of that boundary can go either way, depending on the simulation
//!   parameters.
//! * Features that change the width by less than the contact penetration (for example the
//!   tiny facets of a finely tessellated curve) are not resolved: such a part ends near the
//!   minimum of the smooth shape, up to about a degree from the polygon's own minimum.
//! * `friction` may be any finite value `>= 0`. The expected range is `0.0 ..= 1.0`.
//!
//! This module shares **no code** with the planner's own mechanics (squeeze / diameter functions):
//! it only uses the input geometry (hull, centre of mass, friction) and the physics engine.
//! The only geometry it computes itself is generic: the convex hull of the given points, its
//! polar moment (for the inertia), and its extreme projections onto `u`, which it needs to
//! stop the jaws at the part and to report the final width.

use rapier2d::prelude::*;

/// A part and the jaw friction, in millimetres.
#[derive(Debug, Clone, PartialEq)]
pub struct SqueezeSetup {
    /// Convex hull of the part, counter-clockwise, in the part's own frame (mm).
    pub hull: Vec<[f64; 2]>,
    /// Centre of mass in the part's frame (mm); the part rotates about it freely.
    pub center_of_mass: [f64; 2],
    /// Coulomb friction coefficient between jaws and part (0.0 ..= 1.0).
    pub friction: f64,
}

/// Outcome of one simulated squeeze.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqueezeResult {
    /// Final rotation of the part (radians), continuous from the start value `theta`
    /// (i.e. theta + the total rotation the part made; not wrapped).
    pub orientation: f64,
    /// Final distance between the two jaw faces (mm).
    pub separation_mm: f64,
    /// True if the part came to rest before the step limit.
    pub settled: bool,
    /// Simulation steps taken.
    pub steps: usize,
    /// Width of the hull along `u` in the final pose (mm), from the final orientation. It is
    /// `separation_mm` plus the small residual jaw penetration.
    pub width_mm: f64,
}

/// Why a squeeze could not be simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SqueezeError {
    /// The hull has fewer than three vertices.
    TooFewVertices,
    /// A coordinate, angle or the friction coefficient is NaN or infinite.
    NonFinite,
    /// The friction coefficient is negative.
    NegativeFriction,
    /// The hull has (almost) no area or all its vertices are at the centre of mass.
    Degenerate,
    /// A [`SqueezeParams`] value is out of range (see [`SqueezeParams::is_valid`]).
    InvalidParams,
}

impl std::fmt::Display for SqueezeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text = match self {
            SqueezeError::TooFewVertices => "the hull needs at least three vertices",
            SqueezeError::NonFinite => "an input value is NaN or infinite",
            SqueezeError::NegativeFriction => "the friction coefficient is negative",
            SqueezeError::Degenerate => "the hull is degenerate (no area)",
            SqueezeError::InvalidParams => "a simulation parameter is out of range",
        };
        f.write_str(text)
    }
}

impl std::error::Error for SqueezeError {}

/// Tuning of the simulation. Lengths are in units of the part radius `R` (largest distance of
/// a hull vertex from the centre of mass), times in seconds of simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqueezeParams {
    /// Time step (s).
    pub dt: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Initial clearance of each jaw face beyond the part's radius (`R`).
    pub start_clearance: f64,
    /// Jaw speed while far from the part (`R`/s).
    pub approach_speed: f64,
    /// Jaw speed near and in contact with the part (`R`/s), each jaw.
    pub squeeze_speed: f64,
    /// Distance from the part's supporting line below which a jaw moves at `squeeze_speed` (`R`).
    pub slow_zone: f64,
    /// Gap at which a jaw waits for the other one before the squeeze starts (`R`).
    pub hold_gap: f64,
    /// Deepest a jaw face may go past the part's current supporting line (`R`).
    pub max_penetration: f64,
    /// Linear velocity damping of the part (1/s).
    pub linear_damping: f64,
    /// Angular velocity damping of the part (1/s).
    pub angular_damping: f64,
    /// Mean angular speed over the settle window below which the part counts as at rest
    /// (rad/s).
    pub angular_speed_tolerance: f64,
    /// Mean speed along the squeeze direction over the settle window below which the part
    /// counts as at rest (`R`/s).
    pub linear_speed_tolerance: f64,
    /// Consecutive at-rest steps (jaws held back, both pressing) that end the squeeze.
    pub settle_steps: usize,
    /// Step limit.
    pub max_steps: usize,
}

impl SqueezeParams {
    /// True if every time, speed and distance is finite and positive (penetration, gaps,
    /// damping and tolerances may be zero) and the step counts are at least one.
    pub fn is_valid(&self) -> bool {
        let positive = [self.dt, self.approach_speed, self.squeeze_speed];
        let non_negative = [
            self.start_clearance,
            self.slow_zone,
            self.hold_gap,
            self.max_penetration,
            self.linear_damping,
            self.angular_damping,
            self.angular_speed_tolerance,
            self.linear_speed_tolerance,
        ];
        positive.iter().all(|v| v.is_finite() && *v > 0.0)
            && non_negative.iter().all(|v| v.is_finite() && *v >= 0.0)
            && self.solver_iterations >= 1
            && self.settle_steps >= 1
            && self.max_steps >= 1
    }
}

impl Default for SqueezeParams {
    /// Defaults tuned for parts of any size (lengths scale with `R`). Results at `mu = 0` are
    /// unchanged (same final minimum, within 0.05 degree) when `dt`, `squeeze_speed`, the
    /// damping or `max_penetration` are halved or doubled (damping even from 1 to 20 per second).
    fn default() -> Self {
        SqueezeParams {
            // 240 Hz: the part turns by less than 0.1 degree per step at squeeze speed.
            dt: 1.0 / 240.0,
            solver_iterations: 4,
            start_clearance: 0.25,
            // Moving fast is harmless before the jaws get near the part.
            approach_speed: 2.0,
            // 0.1 R/s: a 45 mm part is closed at about 2 mm/s per jaw; a typical squeeze takes
            // 300..1700 steps.
            squeeze_speed: 0.1,
            slow_zone: 0.02,
            hold_gap: 0.001,
            // Enough penetration to drive the rotation out of a near-maximum, small enough that
            // the separation is within 2 * 0.002 R of the part's width.
            max_penetration: 0.002,
            // Velocity relaxation time 0.2 s, short against the 1..7 s squeeze.
            linear_damping: 5.0,
            angular_damping: 5.0,
            // At rest: turned less than 0.06 degree over a settle window of 0.5 s.
            angular_speed_tolerance: 2.0e-3,
            linear_speed_tolerance: 2.0e-3,
            settle_steps: 120,
            // 25 s of simulated time; the longest squeeze seen took 1700 steps.
            max_steps: 6000,
        }
    }
}

/// Places the part rotated by `theta` (radians; world point = R(theta) * (v - com)),
/// its centre of mass at the world origin, and closes two parallel jaws
/// symmetrically along the unit direction u = (cos alpha, sin alpha): the jaw faces
/// are lines perpendicular to u, starting well outside the part, moving toward each
/// other slowly until the part is squeezed and at rest. Returns the final pose.
///
/// Invalid input (see [`SqueezeError`]) gives `settled = false`, `steps = 0`,
/// `orientation = theta` and NaN lengths; use [`try_squeeze`] to get the reason.
pub fn squeeze(setup: &SqueezeSetup, theta: f64, alpha: f64) -> SqueezeResult {
    match try_squeeze(setup, theta, alpha, &SqueezeParams::default()) {
        Ok(result) => result,
        Err(_) => SqueezeResult {
            orientation: theta,
            separation_mm: f64::NAN,
            settled: false,
            steps: 0,
            width_mm: f64::NAN,
        },
    }
}

/// [`squeeze`] with explicit simulation parameters, reporting invalid input as an error.
pub fn try_squeeze(
    setup: &SqueezeSetup,
    theta: f64,
    alpha: f64,
    params: &SqueezeParams,
) -> Result<SqueezeResult, SqueezeError> {
    let part = NormalizedPart::new(setup)?;
    if !theta.is_finite() || !alpha.is_finite() {
        return Err(SqueezeError::NonFinite);
    }
    if !params.is_valid() {
        return Err(SqueezeError::InvalidParams);
    }
    let mut sim = Simulation::new(&part, setup.friction, theta - alpha, params)?;
    Ok(sim.run(&part, theta, params))
}

/// The hull relative to the centre of mass, divided by the part radius.
struct NormalizedPart {
    /// Vertices relative to the centre of mass, in units of `radius_mm`.
    vertices: Vec<[f64; 2]>,
    /// Largest distance of a hull vertex from the centre of mass (mm).
    radius_mm: f64,
    /// Polar moment of inertia per unit mass about the centre of mass (`R`^2).
    unit_inertia: f64,
}

impl NormalizedPart {
    fn new(setup: &SqueezeSetup) -> Result<Self, SqueezeError> {
        if setup.hull.len() < 3 {
            return Err(SqueezeError::TooFewVertices);
        }
        let [cx, cy] = setup.center_of_mass;
        let all_finite = setup.hull.iter().flatten().all(|c| c.is_finite())
            && cx.is_finite()
            && cy.is_finite()
            && setup.friction.is_finite();
        if !all_finite {
            return Err(SqueezeError::NonFinite);
        }
        if setup.friction < 0.0 {
            return Err(SqueezeError::NegativeFriction);
        }
        let relative: Vec<[f64; 2]> = setup.hull.iter().map(|v| [v[0] - cx, v[1] - cy]).collect();
        let radius_mm = relative
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max);
        if radius_mm <= 0.0 || !radius_mm.is_finite() {
            return Err(SqueezeError::Degenerate);
        }
        let scaled: Vec<[f64; 2]> = relative
            .iter()
            .map(|p| [p[0] / radius_mm, p[1] / radius_mm])
            .collect();
        // Re-take the hull ourselves: any vertex order, interior or repeated points are fine.
        let vertices = convex_hull(scaled);
        if vertices.len() < 3 {
            return Err(SqueezeError::Degenerate);
        }
        // Signed area and polar moment about the origin (the centre of mass) of the polygon.
        let mut twice_area = 0.0;
        let mut twelve_polar = 0.0;
        for (p, q) in vertices.iter().zip(vertices.iter().cycle().skip(1)) {
            let cross = p[0] * q[1] - p[1] * q[0];
            twice_area += cross;
            twelve_polar += cross
                * (p[0] * p[0]
                    + p[1] * p[1]
                    + p[0] * q[0]
                    + p[1] * q[1]
                    + q[0] * q[0]
                    + q[1] * q[1]);
        }
        if twice_area.abs() < 1.0e-9 {
            return Err(SqueezeError::Degenerate);
        }
        // J / A = (twelve_polar / 12) / (twice_area / 2).
        let unit_inertia = (twelve_polar / (6.0 * twice_area)).abs();
        let unit_inertia = if unit_inertia.is_finite() && unit_inertia > 1.0e-6 {
            unit_inertia
        } else {
            0.5
        };
        Ok(NormalizedPart {
            vertices,
            radius_mm,
            unit_inertia,
        })
    }

    /// Extreme projections onto the jaw axis (+x) of the hull placed at `x` (translation along
    /// the axis) and rotated by `angle`: (min, max) in units of `R`.
    fn support(&self, x: f64, angle: f64) -> (f64, f64) {
        let (s, c) = angle.sin_cos();
        self.vertices
            .iter()
            .map(|p| x + c * p[0] - s * p[1])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// The rapier world for one squeeze.
struct Simulation {
    gravity: Vector,
    integration: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    part: RigidBodyHandle,
    part_collider: ColliderHandle,
    /// The jaw whose face looks toward +x (it sits on the -x side of the part).
    jaw_low: RigidBodyHandle,
    jaw_low_collider: ColliderHandle,
    /// The jaw whose face looks toward -x (on the +x side).
    jaw_high: RigidBodyHandle,
    jaw_high_collider: ColliderHandle,
}

impl Simulation {
    fn new(
        part: &NormalizedPart,
        friction: f64,
        start_angle: f64,
        params: &SqueezeParams,
    ) -> Result<Self, SqueezeError> {
        let friction = friction as Real;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();

        let points: Vec<Vector> = part
            .vertices
            .iter()
            .map(|p| Vector::new(p[0] as Real, p[1] as Real))
            .collect();
        let mass = MassProperties::new(Vector::ZERO, 1.0, part.unit_inertia as Real);
        // The vertices already form a counter-clockwise convex polygon. The `unmodified`
        // constructor keeps every vertex, so the collider is exactly the hull whose
        // projections drive the jaws.
        let polygon = ConvexPolygon::from_convex_polyline_unmodified(points)
            .ok_or(SqueezeError::Degenerate)?;
        let part_collider = ColliderBuilder::new(SharedShape::new(polygon))
            .mass_properties(mass)
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(CoefficientCombineRule::Min);
        let part_body = RigidBodyBuilder::dynamic()
            .translation(Vector::ZERO)
            .rotation(start_angle as Real)
            .linear_damping(params.linear_damping as Real)
            .angular_damping(params.angular_damping as Real)
            .can_sleep(false)
            .ccd_enabled(false);
        let part_handle = bodies.insert(part_body);
        let part_collider = colliders.insert_with_parent(part_collider, part_handle, &mut bodies);

        // Jaws: half-planes (infinitely broad and thick) whose boundary is the jaw face. Their
        // contact with the part is a plain support-point test; with long boxes, rapier's
        // convex-convex contact search sometimes reported a corner pressed into the jaw as
        // separated.
        let start = 1.0 + params.start_clearance;
        let mut jaw = |face: f64, outward_normal: f64| {
            let body = RigidBodyBuilder::kinematic_position_based()
                .translation(Vector::new(face as Real, 0.0))
                .can_sleep(false);
            let handle = bodies.insert(body);
            let normal = Vector::new(outward_normal as Real, 0.0);
            let collider = ColliderBuilder::new(SharedShape::halfspace(normal))
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .restitution_combine_rule(CoefficientCombineRule::Min);
            let collider = colliders.insert_with_parent(collider, handle, &mut bodies);
            (handle, collider)
        };
        let (jaw_low, jaw_low_collider) = jaw(-start, 1.0);
        let (jaw_high, jaw_high_collider) = jaw(start, -1.0);

        let integration = IntegrationParameters {
            dt: params.dt as Real,
            num_solver_iterations: params.solver_iterations.max(1),
            // Recycled contacts may lag the slowly turning part; always recompute them.
            contact_recycling: false,
            // Apply friction while pushing penetrations out too; otherwise that correction
            // slides a jammed part by a few tenths of a degree.
            friction_in_bias_pass: true,
            length_unit: 1.0,
            ..IntegrationParameters::default()
        };

        Ok(Simulation {
            gravity: Vector::ZERO,
            integration,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::default(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            part: part_handle,
            part_collider,
            jaw_low,
            jaw_low_collider,
            jaw_high,
            jaw_high_collider,
        })
    }

    /// Part pose along the jaw axis: (x translation, rotation angle). Sliding along the jaws
    /// is left out: it doesn't change the squeeze. `None` if the body vanished or the pose is
    /// not finite.
    fn part_pose(&self) -> Option<(f64, f64)> {
        let body = self.bodies.get(self.part)?;
        let rot = body.rotation();
        let angle = f64::from(rot.sin()).atan2(f64::from(rot.cos()));
        let x = f64::from(body.translation().x);
        (x.is_finite() && angle.is_finite()).then_some((x, angle))
    }

    /// True if the jaw pushes on the part: a contact with a positive impulse in the last step.
    fn pressing(&self, jaw_collider: ColliderHandle) -> bool {
        self.narrow_phase
            .contact_pair(self.part_collider, jaw_collider)
            .is_some_and(|pair| {
                pair.has_any_active_contact() && pair.total_impulse_magnitude() > 0.0
            })
    }

    fn set_jaw_face(&mut self, jaw: RigidBodyHandle, face: f64) {
        if let Some(body) = self.bodies.get_mut(jaw) {
            body.set_next_kinematic_translation(Vector::new(face as Real, 0.0));
        }
    }

    fn step(&mut self) {
        self.pipeline.step(
            self.gravity,
            &self.integration,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    fn run(&mut self, part: &NormalizedPart, theta: f64, params: &SqueezeParams) -> SqueezeResult {
        let dt = params.dt;
        let start = 1.0 + params.start_clearance;
        let mut low = -start;
        let mut high = start;
        let mut engaged = false;
        let engage_gap = params.hold_gap * 1.5 + 1.0e-9;
        let mut calm_steps = 0usize;
        let window = params.settle_steps as f64 * dt;
        let mut window_start = (0.0, 0.0);
        let mut settled = false;
        let mut steps = 0usize;
        let mut total_rotation = 0.0;

        let Some((mut x, mut angle)) = self.part_pose() else {
            return failed(theta, steps);
        };
        for _ in 0..params.max_steps {
            let (support_low, support_high) = part.support(x, angle);
            let gap_low = support_low - low;
            let gap_high = high - support_high;
            if !engaged && gap_low <= engage_gap && gap_high <= engage_gap {
                engaged = true;
            }
            let (limit_low, limit_high) = if engaged {
                // Each jaw may go `max_penetration` past its supporting line, and both together
                // no more than twice that: if the part was pushed into one jaw, the other waits.
                let depth = params.max_penetration;
                let pen_low = (low - support_low).max(0.0);
                let pen_high = (support_high - high).max(0.0);
                (
                    support_low + depth.min(2.0 * depth - pen_high),
                    support_high - depth.min(2.0 * depth - pen_low),
                )
            } else {
                (
                    support_low - params.hold_gap,
                    support_high + params.hold_gap,
                )
            };
            let speed = |gap: f64| {
                if gap > params.slow_zone {
                    params.approach_speed
                } else {
                    params.squeeze_speed
                }
            };
            // How far each jaw may close this step (jaws never open).
            let advance_low = (low + speed(gap_low) * dt).min(limit_low) - low;
            let advance_high = high - (high - speed(gap_high) * dt).max(limit_high);
            let (advance_low, advance_high) = (advance_low.max(0.0), advance_high.max(0.0));
            let held = advance_low < speed(gap_low) * dt || advance_high < speed(gap_high) * dt;
            if engaged {
                // Squeeze: the jaws move as one symmetric mechanism, by the same amount; if
                // one is held back by its limit, both wait.
                let advance = advance_low.min(advance_high);
                low += advance;
                high -= advance;
            } else {
                low += advance_low;
                high -= advance_high;
            }
            self.set_jaw_face(self.jaw_low, low);
            self.set_jaw_face(self.jaw_high, high);

            self.step();
            steps += 1;

            let Some((new_x, new_angle)) = self.part_pose() else {
                return failed(theta + total_rotation, steps);
            };
            total_rotation += wrap_angle(new_angle - angle);
            x = new_x;
            angle = new_angle;

            // At rest: the jaws are held back and both press on the part, and since the start
            // of the current window the part has turned and moved along `u` less than the
            // tolerances allow over a whole window. Brief contact jitter that doesn't move the
            // part on balance doesn't restart the window.
            let squeezed = engaged
                && held
                && self.pressing(self.jaw_low_collider)
                && self.pressing(self.jaw_high_collider);
            if squeezed {
                if calm_steps == 0 {
                    window_start = (total_rotation, x);
                }
                calm_steps += 1;
                let turned = (total_rotation - window_start.0).abs();
                let moved = (x - window_start.1).abs();
                if turned > params.angular_speed_tolerance * window
                    || moved > params.linear_speed_tolerance * window
                {
                    window_start = (total_rotation, x);
                    calm_steps = 1;
                }
            } else {
                calm_steps = 0;
            }
            if calm_steps >= params.settle_steps {
                settled = true;
                break;
            }
        }

        let (support_low, support_high) = part.support(x, angle);
        SqueezeResult {
            orientation: theta + total_rotation,
            separation_mm: (high - low) * part.radius_mm,
            settled,
            steps,
            width_mm: (support_high - support_low) * part.radius_mm,
        }
    }
}

fn failed(orientation: f64, steps: usize) -> SqueezeResult {
    SqueezeResult {
        orientation,
        separation_mm: f64::NAN,
        settled: false,
        steps,
        width_mm: f64::NAN,
    }
}

/// Convex hull, counter-clockwise, without collinear or repeated points (monotone chain).
fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    // Twice the signed area of (o, a, b); positive for a left turn. Points closer to a line than
    // about 1e-9 R count as on it.
    let turn = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let chain = |iter: &mut dyn Iterator<Item = [f64; 2]>| {
        let mut chain: Vec<[f64; 2]> = Vec::new();
        for p in iter {
            while let [.., o, a] = chain[..] {
                if turn(o, a, p) <= 1.0e-9 * (a[0] - o[0]).hypot(a[1] - o[1]) {
                    chain.pop();
                } else {
                    break;
                }
            }
            chain.push(p);
        }
        // The last point of each chain is the first of the other.
        chain.pop();
        chain
    };
    let mut hull = chain(&mut points.iter().copied());
    hull.extend(chain(&mut points.iter().rev().copied()));
    hull
}

/// Wraps an angle difference into (-pi, pi].
fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rectangle(friction: f64) -> SqueezeSetup {
        SqueezeSetup {
            hull: vec![[-20.0, -10.0], [20.0, -10.0], [20.0, 10.0], [-20.0, 10.0]],
            center_of_mass: [0.0, 0.0],
            friction,
        }
    }

    #[test]
    fn frictionless_rectangle_aligns_with_jaws() {
        let result = squeeze(&rectangle(0.0), 0.3, 0.0);
        assert!(result.settled, "{result:?}");
        assert!(
            result.orientation.abs() < 1.0_f64.to_radians(),
            "{result:?}"
        );
        assert!((result.width_mm - 40.0).abs() < 0.05, "{result:?}");
        assert!(
            (result.separation_mm - result.width_mm).abs() < 0.2,
            "{result:?}"
        );
    }

    #[test]
    fn rectangle_with_friction_stays_cocked_on_its_diagonal() {
        let diagonal = 0.5_f64.atan();
        let result = squeeze(&rectangle(0.5), -diagonal, 0.0);
        assert!(result.settled, "{result:?}");
        assert!(
            (result.orientation + diagonal).abs() < 1.0_f64.to_radians(),
            "{result:?}"
        );
        assert!(
            (result.separation_mm - 40.0_f64.hypot(20.0)).abs() < 0.2,
            "{result:?}"
        );
    }

    #[test]
    fn invalid_input_is_reported_not_panicked() {
        let mut setup = rectangle(0.0);
        setup.hull.truncate(2);
        let result = squeeze(&setup, 0.0, 0.0);
        assert!(!result.settled && result.steps == 0 && result.separation_mm.is_nan());
        let params = SqueezeParams::default();
        assert_eq!(
            try_squeeze(&setup, 0.0, 0.0, &params),
            Err(SqueezeError::TooFewVertices)
        );
        let collinear = SqueezeSetup {
            hull: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
            center_of_mass: [1.0, 0.0],
            friction: 0.0,
        };
        assert_eq!(
            try_squeeze(&collinear, 0.0, 0.0, &params),
            Err(SqueezeError::Degenerate)
        );
        let coincident = SqueezeSetup {
            hull: vec![[5.0, 5.0]; 4],
            center_of_mass: [0.0, 0.0],
            friction: 0.0,
        };
        assert_eq!(
            try_squeeze(&coincident, 0.0, 0.0, &params),
            Err(SqueezeError::Degenerate)
        );
        let nan = SqueezeSetup {
            friction: f64::NAN,
            ..rectangle(0.0)
        };
        assert_eq!(
            try_squeeze(&nan, 0.0, 0.0, &params),
            Err(SqueezeError::NonFinite)
        );
        assert_eq!(
            try_squeeze(&rectangle(-0.1), 0.0, 0.0, &params),
            Err(SqueezeError::NegativeFriction)
        );
        let bad = SqueezeParams { dt: 0.0, ..params };
        assert_eq!(
            try_squeeze(&rectangle(0.0), 0.0, 0.0, &bad),
            Err(SqueezeError::InvalidParams)
        );
    }
}
