//! The squeeze domain's simulated rig, for `gwn simulate`: one true
//! orientation, squeezed by [`mechanics::settle`] and read with noise
//! within the sensor's tolerance.

use super::check::{circular_gap, goal_orientations, verify};
use super::mechanics::{self, wrap};
use super::SqueezeTask;
use crate::report::Report;
use gwn_runtime::{Action, Fault, Node, Plan, Rig, Sensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct SqueezeRig<'a> {
    task: &'a SqueezeTask,
    plan: &'a Plan<'a>,
    to_go: &'a [u32],
    adversarial: bool,
    rng: &'a mut ChaCha8Rng,
    theta: f64,
    jaw: Option<f64>,
    node: u16,
}

#[derive(Debug)]
pub struct RigError(pub String);

impl Rig for SqueezeRig<'_> {
    type Error = RigError;

    fn act(&mut self, action: Action) -> Result<(), RigError> {
        let angle = match action {
            Action::Squeeze { angle } => angle,
            Action::Open => {
                self.jaw = None;
                return Ok(());
            }
            _ => return Err(RigError(format!("{action:?} is not a squeeze"))),
        };
        let a = f64::from(angle);
        let outs = mechanics::settle(&self.task.part.hull, self.task.friction, a - self.theta);
        let phi = outs[self.rng.random_range(0..outs.len())];
        self.theta = wrap(a - phi, self.task.period);
        self.jaw = Some(a);
        Ok(())
    }

    fn sense(&mut self, sensor: Sensor) -> Result<i32, RigError> {
        let spec = self
            .task
            .sensor
            .as_ref()
            .ok_or_else(|| RigError("the task has no sensor".into()))?;
        let jaw = self
            .jaw
            .ok_or_else(|| RigError("sensing with the jaws open".into()))?;
        let w = mechanics::width(&self.task.part.hull, jaw - self.theta);
        let tol = spec.tolerance_mm;
        let r = if self.adversarial {
            // The reading whose branch has the most steps left (or none).
            let first = match self.plan.node(self.node) {
                Some(Node::Sense { first_edge, .. }) => first_edge,
                _ => 0,
            };
            let value = |r: f64| {
                let raw = (r * spec.counts_per_mm).round() as i32;
                match self
                    .plan
                    .branch(sensor, raw)
                    .and_then(|b| self.plan.child(first, b))
                {
                    Some(c) => self.to_go.get(usize::from(c)).copied().unwrap_or(0),
                    None => u32::MAX,
                }
            };
            [w - tol, w, w + tol]
                .into_iter()
                .max_by_key(|r| value(*r))
                .unwrap_or(w)
        } else {
            w + self.rng.random_range(-tol..=tol)
        };
        Ok((r * spec.counts_per_mm).round() as i32)
    }

    fn safe_state(&mut self) {
        self.jaw = None;
    }
}

/// Runs the executor on the squeeze host rig: `random` draws orientations
/// and sensor noise uniformly; `adversarial` starts from evenly spaced
/// orientations and reads at the tolerance's ends or centre, whichever
/// leaves the most steps.
pub fn simulate(
    t: &SqueezeTask,
    plan: &Plan<'_>,
    adversarial: bool,
    trials: usize,
    seed: u64,
) -> Result<Report, String> {
    let (_, reach) = verify(t, plan);
    let goals = goal_orientations(t, plan);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let name = if adversarial { "adversarial" } else { "random" };
    let mut report = Report::new(name.into(), trials, plan.max_depth());
    for trial in 0..trials {
        let start = if adversarial {
            (trial as f64 + 0.5) / trials as f64 * t.period
        } else {
            rng.random_range(0.0..t.period)
        };
        let mut rig = SqueezeRig {
            task: t,
            plan,
            to_go: &reach.steps_to_go,
            adversarial,
            rng: &mut rng,
            theta: start,
            jaw: None,
            node: plan.root(),
        };
        let (result, steps, end) =
            crate::simulate::run_telling_node(plan, &mut rig, |r, n| r.node = n);
        let failure = match result {
            Ok(_) => match goals.get(usize::from(end)).copied().flatten() {
                Some(g) if circular_gap(g, rig.theta, t.period) <= 1e-4 => None,
                g => {
                    report.wrong_goal += 1;
                    Some(format!(
                        "ended at {:.3}° instead of {:?}",
                        rig.theta.to_degrees(),
                        g.map(f64::to_degrees)
                    ))
                }
            },
            Err(Fault::Rig { error, .. }) => return Err(error.0),
            Err(f) => {
                report.faults += 1;
                Some(format!("fault {f:?}"))
            }
        };
        let from = format!("at {:.3}°", start.to_degrees());
        report.record(trial, steps, &from, failure);
    }
    Ok(report)
}
