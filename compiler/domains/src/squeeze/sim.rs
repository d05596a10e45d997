//! Nature for squeeze plans (see [`crate::simulate`]): one true
//! orientation, squeezed by [`super::settle::settle`] and read with noise
//! within the sensor's tolerance. `random` draws orientations and noise
//! uniformly; `adversarial` starts from orientations evenly spaced over
//! the runs and reads at the tolerance's ends or centre, whichever leaves
//! the most steps; `every` starts from each of [`EVERY_STARTS`] evenly
//! spaced orientations and takes every outcome a squeeze may have and each
//! of the three readings (either end of the tolerance, or the true width).

use super::check::{circular_gap, goal_orientations, verify};
use super::mechanics::{self, wrap};
use super::SqueezeTask;
use crate::simulate::{Choices, Nature, SimError, World};
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, Node, Outcome, Plan, Sensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Starting orientations of the `every` nature, evenly spaced over one
/// period.
pub const EVERY_STARTS: usize = 90;

/// Nature for a squeeze plan: the part's true orientation and the jaws.
pub struct SqueezeWorld<'a> {
    task: &'a SqueezeTask,
    plan: &'a Plan<'a>,
    nature: &'a Nature,
    /// Runs planned, for spacing the adversary's starts.
    trials: usize,
    /// Steps to go from each node, for the adversary.
    to_go: Vec<u32>,
    /// The orientation each goal node promises.
    goals: Vec<Option<f64>>,
    rng: ChaCha8Rng,
    choices: Choices,
    runs: usize,
    theta: f64,
    jaw: Option<f64>,
}

impl<'a> SqueezeWorld<'a> {
    /// Nature for up to `trials` runs of `plan` (random, adversarial or
    /// every; scripts are for finite and tray tasks).
    pub fn new(
        task: &'a SqueezeTask,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        trials: usize,
        seed: u64,
    ) -> Result<SqueezeWorld<'a>, SimError> {
        if let Nature::Script(_) = nature {
            return Err(SimError::Mismatch(
                "scripted nature is for finite and tray tasks; use random or adversarial".into(),
            ));
        }
        Ok(SqueezeWorld {
            task,
            plan,
            nature,
            trials,
            to_go: verify(task, plan).1.steps_to_go,
            goals: goal_orientations(task, plan),
            rng: ChaCha8Rng::seed_from_u64(seed),
            choices: Choices::default(),
            runs: 0,
            theta: 0.0,
            jaw: None,
        })
    }
}

fn mismatch(what: String) -> SimError {
    SimError::Mismatch(what)
}

impl World for SqueezeWorld<'_> {
    fn begin(&mut self) -> Result<Option<String>, SimError> {
        let (k, period) = (self.runs, self.task.period);
        self.runs += 1;
        self.jaw = None;
        self.theta = match self.nature {
            Nature::Adversarial => (k as f64 + 0.5) / self.trials.max(1) as f64 * period,
            Nature::Every => {
                if k > 0 {
                    self.choices.advance();
                }
                if !self.choices.begin() {
                    return Ok(None);
                }
                let i = self.choices.pick(EVERY_STARTS);
                (i as f64 + 0.5) / EVERY_STARTS as f64 * period
            }
            _ => self.rng.random_range(0.0..period),
        };
        Ok(Some(format!("at {:.3}°", self.theta.to_degrees())))
    }

    fn act(&mut self, _node: u16, action: Action) -> Result<(), SimError> {
        let angle = match action {
            Action::Squeeze { angle } => angle,
            Action::Open => {
                self.jaw = None;
                return Ok(());
            }
            Action::Finite { .. } | Action::Tilt { .. } | Action::MoveBeam { .. } => {
                return Err(mismatch(format!(
                    "{} is not a squeeze",
                    crate::render::action_name(action)
                )))
            }
        };
        let a = f64::from(angle);
        let outs = super::settle::settle(&self.task.part.hull, self.task.friction, a - self.theta);
        let k = match self.nature {
            Nature::Every => self.choices.pick(outs.len()),
            _ => self.rng.random_range(0..outs.len()),
        };
        self.theta = wrap(a - outs[k], self.task.period);
        self.jaw = Some(a);
        Ok(())
    }

    fn sense(&mut self, node: u16, sensor: Sensor) -> Result<Reading, SimError> {
        let spec = self
            .task
            .sensor
            .as_ref()
            .ok_or_else(|| mismatch("the task has no sensor".into()))?;
        let jaw = self
            .jaw
            .ok_or_else(|| mismatch("sensing with the jaws open".into()))?;
        let w = mechanics::width(&self.task.part.hull, jaw - self.theta);
        let tol = spec.tolerance_mm;
        let r = match self.nature {
            Nature::Adversarial => {
                // The reading whose branch has the most steps left (or none).
                let first = match self.plan.node(node) {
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
            }
            Nature::Every => [w - tol, w, w + tol][self.choices.pick(3)],
            _ => w + self.rng.random_range(-tol..=tol),
        };
        Ok((r * spec.counts_per_mm).round() as i32)
    }

    fn judge(&self, node: u16, _: &Outcome) -> Option<String> {
        match self.goals.get(usize::from(node)).copied().flatten() {
            Some(g) if circular_gap(g, self.theta, self.task.period) <= 1e-4 => None,
            Some(g) => Some(format!(
                "ended at {:.3}° instead of {:.3}°",
                self.theta.to_degrees(),
                g.to_degrees()
            )),
            None => Some(format!(
                "ended at {:.3}° at a goal the task does not have",
                self.theta.to_degrees()
            )),
        }
    }

    fn safe(&mut self) {
        self.jaw = None;
    }

    fn exhausted(&self) -> bool {
        matches!(self.nature, Nature::Every) && self.choices.at_last()
    }
}
