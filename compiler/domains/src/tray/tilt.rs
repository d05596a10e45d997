//! The size of the tilts. On a frictionless bottom it does not matter to
//! the model, so every plan uses the task's `tilt_deg`. With a bottom of
//! friction `μb` a tilt must exceed the bottom's friction angle to move the
//! part, and the larger the tilt the less the bottom resists against
//! gravity (`μb / tan θ`, see `mechanics::bottom`), so fewer outcomes are
//! undecided. Where the file leaves `tilt_deg` out, the planner plans at
//! each of [`TILT_CHOICES_DEG`] the servos reach and keeps the plan with
//! the fewest worst-case steps (the smaller tilt on a tie: it lands the
//! part more gently); the table's rig record carries the size chosen, and
//! `verify` checks the plan at that size.

use super::mechanics::BOTTOM_SLACK;
use super::TrayTask;
use gwn_planner::compile::{CompileError, Compiled};
use gwn_runtime::tray::TrayConfig;
use gwn_runtime::Plan;
use std::borrow::Cow;

/// The tilt sizes (degrees) the planner chooses among, up to the rig's
/// `servo_limit_deg` (30° by default).
pub const TILT_CHOICES_DEG: [f64; 8] = [10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0];

impl TrayTask {
    /// Whether the planner chooses the tilt's size.
    pub fn chooses_tilt(&self) -> bool {
        self.bottom_friction > 0.0 && !self.tilt_given
    }

    /// The tilt sizes to plan at: the task's, or the choices the servos
    /// reach at which the bottom lets the part move.
    pub fn tilt_choices(&self) -> Vec<f64> {
        if !self.chooses_tilt() {
            let moves = self.bottom_friction == 0.0 || self.moves_at(self.tilt_deg);
            return if moves {
                vec![self.tilt_deg]
            } else {
                Vec::new()
            };
        }
        let limit = f64::from(
            self.rig.servos[0]
                .limit_deg
                .min(self.rig.servos[1].limit_deg),
        );
        TILT_CHOICES_DEG
            .into_iter()
            .filter(|d| *d <= limit + 1e-9 && self.moves_at(*d))
            .collect()
    }

    /// Whether a tilt of `deg` surely beats the bottom's friction.
    pub fn moves_at(&self, deg: f64) -> bool {
        deg.to_radians().tan() > self.bottom_friction * (1.0 + BOTTOM_SLACK)
    }

    /// The task with every tilt of size `deg`.
    pub fn at_tilt(&self, deg: f64) -> TrayTask {
        let mut t = self.clone();
        t.tilt_deg = deg;
        t.rig.tilt_deg = deg as f32;
        t
    }

    /// The task as `plan` was made for it: at the tilt size its rig record
    /// gives, where the planner chose the size; else the task.
    pub fn for_plan(&self, plan: &Plan<'_>) -> Cow<'_, TrayTask> {
        match TrayConfig::decode(plan.rig_config()) {
            Some(c) if self.chooses_tilt() && c.tilt_deg > 0.0 => {
                Cow::Owned(self.at_tilt(f64::from(c.tilt_deg)))
            }
            _ => Cow::Borrowed(self),
        }
    }

    /// Why no tilt the servos reach can move the part, if so.
    pub fn held_everywhere(&self) -> Option<String> {
        if !self.tilt_choices().is_empty() {
            return None;
        }
        let angle = self.bottom_friction.atan().to_degrees();
        Some(format!(
            "the bottom's friction ({}, friction angle {angle:.1}°) holds the part at every tilt the servos reach ({}; tilts must exceed tan θ > μb × {})",
            self.bottom_friction,
            if self.chooses_tilt() {
                format!("tried {TILT_CHOICES_DEG:?}°")
            } else {
                format!("tray.tilt_deg = {}", self.tilt_deg)
            },
            1.0 + BOTTOM_SLACK
        ))
    }
}

/// Plans at each tilt size `t` may use, `compile` taking the size, and
/// keeps the best plan (see the module doc); notes the size where it was
/// chosen.
pub fn choose(
    t: &TrayTask,
    mut compile: impl FnMut(f64) -> Result<Compiled, CompileError>,
) -> Result<Compiled, CompileError> {
    let choices = t.tilt_choices();
    if !t.chooses_tilt() || choices.is_empty() {
        return compile(t.tilt_deg);
    }
    let mut best: Option<(f64, Compiled)> = None;
    let mut tried = Vec::new();
    for deg in choices {
        let c = compile(deg)?;
        tried.push(format!(
            "{deg}°: {}",
            c.summary
                .worst_case_steps
                .map_or("no plan".to_string(), |s| format!("{s} steps"))
        ));
        let better = match (&best, c.table.is_some()) {
            (None, _) => true,
            (Some((_, b)), true) => {
                b.table.is_none() || c.summary.worst_case_steps < b.summary.worst_case_steps
            }
            (Some(_), false) => false,
        };
        if better {
            best = Some((deg, c));
        }
    }
    let Some((deg, mut c)) = best else {
        return compile(t.tilt_deg);
    };
    if c.table.is_none() {
        let why = c.summary.reason.take().unwrap_or_default();
        c.summary.reason = Some(format!(
            "no tilt size the servos reach has a plan ({}); at {deg}°: {why}",
            tried.join(", ")
        ));
        return Ok(c);
    }
    c.summary.notes.push(format!(
        "tilt size chosen for the bottom's friction {}: {deg}° ({})",
        t.bottom_friction,
        tried.join(", ")
    ));
    Ok(c)
}
