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

mod sim;
#[cfg(test)]
mod tests;

use rapier2d::prelude::*;
use sim::{NormalizedPart, Simulation};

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
