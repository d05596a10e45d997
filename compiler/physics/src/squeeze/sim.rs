//! The rapier2d simulation of one squeeze (see the module doc of
//! [`super`]): the part normalised to unit radius, the jaws and the steps.

use super::*;

/// The hull relative to the centre of mass, divided by the part radius.
pub(super) struct NormalizedPart {
    /// Vertices relative to the centre of mass, in units of `radius_mm`.
    vertices: Vec<[f64; 2]>,
    /// Largest distance of a hull vertex from the centre of mass (mm).
    radius_mm: f64,
    /// Polar moment of inertia per unit mass about the centre of mass (`R`^2).
    unit_inertia: f64,
}

impl NormalizedPart {
    pub(super) fn new(setup: &SqueezeSetup) -> Result<Self, SqueezeError> {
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
    pub(super) fn support(&self, x: f64, angle: f64) -> (f64, f64) {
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
pub(super) struct Simulation {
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
    pub(super) fn new(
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
    pub(super) fn part_pose(&self) -> Option<(f64, f64)> {
        let body = self.bodies.get(self.part)?;
        let rot = body.rotation();
        let angle = f64::from(rot.sin()).atan2(f64::from(rot.cos()));
        let x = f64::from(body.translation().x);
        (x.is_finite() && angle.is_finite()).then_some((x, angle))
    }

    /// True if the jaw pushes on the part: a contact with a positive impulse in the last step.
    pub(super) fn pressing(&self, jaw_collider: ColliderHandle) -> bool {
        self.narrow_phase
            .contact_pair(self.part_collider, jaw_collider)
            .is_some_and(|pair| {
                pair.has_any_active_contact() && pair.total_impulse_magnitude() > 0.0
            })
    }

    pub(super) fn set_jaw_face(&mut self, jaw: RigidBodyHandle, face: f64) {
        if let Some(body) = self.bodies.get_mut(jaw) {
            body.set_next_kinematic_translation(Vector::new(face as Real, 0.0));
        }
    }

    pub(super) fn step(&mut self) {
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

    pub(super) fn run(
        &mut self,
        part: &NormalizedPart,
        theta: f64,
        params: &SqueezeParams,
    ) -> SqueezeResult {
        let dt = params.dt;
        let start = 1.0 + params.start_clearance;
        let mut low = -start;
        let mut high = start;
        let mut engaged = false;
        let engage_gap = params.hold_gap * 1.5 + 1.0e-9;
        let mut calm = Calm {
            steps: 0,
            start: (0.0, 0.0),
        };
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
            let (limit_low, limit_high) =
                jaw_limits(engaged, (support_low, support_high), (low, high), params);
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
            calm.track(squeezed, (total_rotation, x), params);
            if calm.steps >= params.settle_steps {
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

/// How far each jaw may close this step: to `hold_gap` from the part
/// before the squeeze engages, then into it.
fn jaw_limits(
    engaged: bool,
    (support_low, support_high): (f64, f64),
    (low, high): (f64, f64),
    params: &SqueezeParams,
) -> (f64, f64) {
    if engaged {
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
    }
}

/// The rest window: how many steps the part has stayed squeezed within the
/// tolerances of its pose (rotation, x) at the window's start.
struct Calm {
    steps: usize,
    start: (f64, f64),
}

impl Calm {
    fn track(&mut self, squeezed: bool, (rotation, x): (f64, f64), params: &SqueezeParams) {
        if !squeezed {
            self.steps = 0;
            return;
        }
        let window = params.settle_steps as f64 * params.dt;
        if self.steps == 0 {
            self.start = (rotation, x);
        }
        self.steps += 1;
        let turned = (rotation - self.start.0).abs();
        let moved = (x - self.start.1).abs();
        if turned > params.angular_speed_tolerance * window
            || moved > params.linear_speed_tolerance * window
        {
            self.start = (rotation, x);
            self.steps = 1;
        }
    }
}

pub(super) fn failed(orientation: f64, steps: usize) -> SqueezeResult {
    SqueezeResult {
        orientation,
        separation_mm: f64::NAN,
        settled: false,
        steps,
        width_mm: f64::NAN,
    }
}

/// Convex hull, counter-clockwise, without collinear or repeated points (monotone chain).
pub(super) fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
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
pub(super) fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}
