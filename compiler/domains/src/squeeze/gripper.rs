//! The squeeze model as a gripper with a part in it, for `gwn
//! gripper-sim` and tests: a true orientation, turned by each squeeze as
//! [`super::settle::settle`] says (where it allows two outcomes, one at
//! random), and a finger separation read with uniform noise within the
//! sensor's tolerance, in encoder counts.

use super::mechanics::{self, wrap};
use super::{SqueezeTask, DEFAULT_COUNTS_PER_MM};
use gwn_runtime::gripper::Mechanism;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub struct SimGripper<'t> {
    task: &'t SqueezeTask,
    /// The part's true orientation (radians, modulo its period).
    pub theta: f64,
    /// The jaws' angle while closed.
    pub jaw: Option<f64>,
    /// The jaws' angle at the last squeeze, kept after they open: how the
    /// part is (or was last) held.
    pub held: Option<f64>,
    /// Squeezes performed (a repeated command must not add one).
    pub squeezes: usize,
    rng: ChaCha8Rng,
}

impl<'t> SimGripper<'t> {
    pub fn new(task: &'t SqueezeTask, theta: f64, seed: u64) -> Self {
        SimGripper {
            task,
            theta: wrap(theta, task.period),
            jaw: None,
            held: None,
            squeezes: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The jaws' angle in the part's frame at the last squeeze (radians in
    /// `[0, period)`), as a plan's goal records it.
    pub fn grasp(&self) -> Option<f64> {
        self.held.map(|j| wrap(j - self.theta, self.task.period))
    }

    pub fn counts_per_mm(&self) -> f64 {
        self.task
            .sensor
            .as_ref()
            .map_or(DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm)
    }
}

impl Mechanism for SimGripper<'_> {
    fn squeeze(&mut self, radians: f32) -> bool {
        let a = f64::from(radians);
        let outs = super::settle::settle(&self.task.part.hull, self.task.friction, a - self.theta);
        let k = self.rng.random_range(0..outs.len().max(1));
        if let Some(phi) = outs.get(k) {
            self.theta = wrap(a - phi, self.task.period);
        }
        self.jaw = Some(a);
        self.held = Some(a);
        self.squeezes += 1;
        true
    }

    fn open(&mut self) {
        self.jaw = None;
    }

    fn separation(&mut self) -> Option<i32> {
        let jaw = self.jaw?;
        let w = mechanics::width(&self.task.part.hull, jaw - self.theta);
        let tol = self.task.sensor.as_ref().map_or(0.0, |s| s.tolerance_mm);
        let noise = if tol > 0.0 {
            self.rng.random_range(-tol..=tol)
        } else {
            0.0
        };
        Some(((w + noise) * self.counts_per_mm()).round() as i32)
    }
}
