//! `gwn validate --physics`: the model against rapier2d.
//!
//! 1. **Agreement.** Random cases (orientation θ, squeeze angle α, and the
//!    task's part or a random polygon): the physical final orientation,
//!    reduced modulo the part's period, must lie within [`TOLERANCE_DEG`] of
//!    the outcome set the squeeze function predicts.
//! 2. **Plans.** The compiled table runs on the runtime's executor with a
//!    rig whose nature is the physics engine; the separation is read from
//!    the simulated jaw positions, plus uniform noise within the sensor's
//!    tolerance. A run succeeds if the part ends within
//!    [`PLAN_TOLERANCE_DEG`] of the orientation the plan promises.

use super::arcs::{self, Arcs, CircleArc};
use super::mechanics::{self, wrap};
use super::{check, SqueezeDomain, SqueezeTask};
use crate::part::Part;
use crate::report::{Settings, Tally, Validation};
use crate::simulate::RigFailure;
use crate::task::Task;
use gwn_physics::squeeze::{squeeze, SqueezeSetup};
use gwn_planner::search::Options;
use gwn_runtime::{Action, Execution, Plan, Rig, Sensor, Step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How close (degrees) a physical outcome must be to the predicted set.
pub const TOLERANCE_DEG: f64 = 1.0;
/// How close (degrees) a plan's physical end must be to its promise.
pub const PLAN_TOLERANCE_DEG: f64 = 2.0;

pub(super) fn setup(part: &Part, friction: f64) -> SqueezeSetup {
    SqueezeSetup {
        hull: part.hull.iter().map(|v| [v.x, v.y]).collect(),
        center_of_mass: [part.center_of_mass.x, part.center_of_mass.y],
        friction,
    }
}

fn random_task(
    rng: &mut ChaCha8Rng,
    friction: f64,
    contact: mechanics::Contact,
) -> Option<SqueezeTask> {
    let n = rng.random_range(3..=10);
    let part = Part::random(n, 40.0, rng)?;
    Some(SqueezeTask {
        name: "random".into(),
        period: mechanics::period(part.symmetry),
        part,
        friction,
        sensor: None,
        prior: Default::default(),
        release: false,
        contact,
    })
}

/// Runs the check; `progress(done, total)` is called now and then.
pub fn validate_squeeze(
    t: &SqueezeTask,
    s: &Settings,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Validation {
    let start = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut tally = Tally::default();
    let own = SqueezeDomain::with_sensing(t, false);
    while tally.done < s.cases {
        let random = if s.random_parts {
            random_task(&mut rng, t.friction, t.contact)
        } else {
            None
        };
        if s.random_parts && random.is_none() {
            continue;
        }
        let task = random.as_ref().unwrap_or(t);
        let fresh;
        let domain = if s.random_parts {
            fresh = SqueezeDomain::with_sensing(task, false);
            &fresh
        } else {
            &own
        };
        one_case(task, domain, &mut rng, &mut tally);
        tally.progress(s, progress);
    }
    let plans = plans(t, s, &mut rng, progress);
    // The squeeze model predicts every case: none abstained.
    tally.validation(s, (TOLERANCE_DEG, t.friction), plans, start)
}

/// Squeezes `task`'s part once from a random orientation at a random
/// angle, in the physics and in `domain`'s model.
pub(super) fn one_case(
    task: &SqueezeTask,
    domain: &SqueezeDomain,
    rng: &mut ChaCha8Rng,
    tally: &mut Tally,
) {
    let theta = rng.random_range(0.0..std::f64::consts::TAU);
    let alpha = rng.random_range(0.0..std::f64::consts::PI);
    let d = &domain.diameter;
    let x = Arcs::new(vec![CircleArc::point(d.tick(wrap(theta, task.period)))]);
    let predicted = domain.squeeze.apply(&x, d.tick(wrap(alpha, task.period)));
    tally.predictions += predicted.arcs().len();
    let r = squeeze(&setup(&task.part, task.friction), theta, alpha);
    let got = d.tick(wrap(r.orientation, task.period));
    let slack = (TOLERANCE_DEG.to_radians() / task.period * arcs::TICKS as f64) as u32;
    let ok = r.settled && predicted.arcs().iter().any(|a| a.contains(got, slack));
    tally.case(ok, r.settled, || {
        let names: Vec<String> = predicted
            .arcs()
            .iter()
            .map(|a| arc_degrees(domain, a))
            .collect();
        format!(
            "{}-gon, θ {:.3}°, α {:.3}°: physics ended at {:.3}° (mod {:.1}°){}, model predicts {{{}}}",
            task.part.hull.len(),
            theta.to_degrees(),
            alpha.to_degrees(),
            d.degrees_of(got),
            task.period.to_degrees(),
            if r.settled { "" } else { " without settling" },
            names.join(", ")
        )
    });
}

fn arc_degrees(domain: &SqueezeDomain, a: &CircleArc) -> String {
    if a.len <= arcs::SLACK {
        format!("{:.3}°", domain.degrees(a.start))
    } else {
        format!(
            "[{:.3}°, {:.3}°]",
            domain.degrees(a.start),
            domain.degrees(a.end())
        )
    }
}

/// Executes the task's plan on the physics rig.
fn plans(
    t: &SqueezeTask,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> (Option<f64>, Vec<String>) {
    let Ok(c) = t.compile(&Options::default(), &mut |_| {}) else {
        return (None, vec!["the plan could not be compiled".into()]);
    };
    let Some(bytes) = c.table else {
        return (None, Vec::new());
    };
    let Ok(plan) = Plan::parse(&bytes) else {
        return (None, vec!["the compiled table does not load".into()]);
    };
    let goals = check::goal_orientations(t, &plan);
    let mut ok = 0;
    let mut failures = Vec::new();
    for trial in 0..s.plan_trials {
        let theta0 = rng.random_range(0.0..std::f64::consts::TAU);
        let mut rig = PhysicsRig {
            setup: setup(&t.part, t.friction),
            task: t,
            rng: &mut *rng,
            theta: theta0,
            separation: None,
            noise: s
                .angle_noise_deg
                .map_or(t.contact.angle_error, f64::to_radians),
        };
        let mut exec = Execution::new(&plan);
        let outcome = loop {
            match exec.step(&mut rig) {
                Ok(Step::Finished(o)) => break Ok(o),
                Ok(_) => {}
                Err(e) => break Err(e),
            }
        };
        let why = match outcome {
            Ok(_) => match goals.get(usize::from(exec.node())).copied().flatten() {
                Some(g) => {
                    let off = wrap(rig.theta - g, t.period);
                    let off = off.min(t.period - off).to_degrees();
                    (off > PLAN_TOLERANCE_DEG).then(|| {
                        format!("ended {off:.2}° from the promised {:.2}°", g.to_degrees())
                    })
                }
                None => Some("ended at a goal the verifier cannot place".into()),
            },
            Err(f) => Some(format!("fault {f:?}")),
        };
        match why {
            None => ok += 1,
            Some(w) if failures.len() < 10 => failures.push(format!(
                "trial {trial} from {:.2}°: {w}",
                theta0.to_degrees()
            )),
            Some(_) => {}
        }
        if (trial + 1) % (s.plan_trials / 5).max(1) == 0 {
            progress("plan runs", trial + 1, s.plan_trials);
        }
    }
    (Some(ok as f64 / s.plan_trials.max(1) as f64), failures)
}

/// Nature is rapier2d: squeezes are simulated, the separation is the
/// simulated jaw distance plus sensor noise.
pub(super) struct PhysicsRig<'a> {
    pub setup: SqueezeSetup,
    pub task: &'a SqueezeTask,
    pub rng: &'a mut ChaCha8Rng,
    pub theta: f64,
    pub separation: Option<f64>,
    /// Each squeeze lands off its command by up to this (radians, uniform).
    pub noise: f64,
}

impl Rig for PhysicsRig<'_> {
    type Error = RigFailure;

    fn act(&mut self, action: Action) -> Result<(), RigFailure> {
        let angle = match action {
            Action::Squeeze { angle } => angle,
            Action::Open => {
                self.separation = None;
                return Ok(());
            }
            Action::Finite { .. } | Action::Tilt { .. } | Action::MoveBeam { .. } => {
                return Err(RigFailure(format!("{action:?} is not a squeeze")))
            }
        };
        let off = if self.noise > 0.0 {
            self.rng.random_range(-self.noise..=self.noise)
        } else {
            0.0
        };
        let r = squeeze(&self.setup, self.theta, f64::from(angle) + off);
        self.theta = r.orientation;
        self.separation = Some(r.separation_mm);
        Ok(())
    }

    fn sense(&mut self, sensor: Sensor) -> Result<i32, RigFailure> {
        let spec = self
            .task
            .sensor
            .as_ref()
            .ok_or_else(|| RigFailure("the task has no sensor".into()))?;
        let sep = self
            .separation
            .ok_or_else(|| RigFailure("sensing with the jaws open".into()))?;
        let _ = sensor;
        let noise = self
            .rng
            .random_range(-spec.tolerance_mm..=spec.tolerance_mm);
        Ok(((sep + noise) * spec.counts_per_mm).round() as i32)
    }

    fn safe_state(&mut self) -> Result<(), RigFailure> {
        self.separation = None;
        Ok(())
    }
}
