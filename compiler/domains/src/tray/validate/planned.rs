//! A tray task's compiled plan run on the physics engine, and how a run
//! went wrong.

use super::{describe, matches, place, rig, setup, PLAN_TOLERANCE_DEG};
use crate::report::Settings;
use crate::simulate::RigFailure;
use crate::task::Task;
use crate::tray::mechanics::Pose;
use crate::tray::servos::{Drive, Servos};
use crate::tray::{TrayModel, TrayTask};
use gwn_physics::tray::TiltParams;
use gwn_planner::search::Options;
use gwn_runtime::{Execution, Plan, Step};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A task with its compiled plan.
pub(super) struct Planned {
    /// Per part the tray may hold (one for a task of one part), the task
    /// with that part: the physics tilts it.
    pub(super) tasks: Vec<TrayTask>,
    pub(super) model: TrayModel,
    pub(super) bytes: Vec<u8>,
    /// The plan's figures under the model's probabilities.
    pub(super) success_probability: f64,
    pub(super) expected_steps: f64,
}

impl Planned {
    pub(super) fn new(t: &TrayTask) -> Option<Planned> {
        let c = t.compile(&Options::default(), &mut |_| {}).ok()?;
        let bytes = c.table?;
        // At the tilt size the planner chose.
        let t = t.for_plan(&Plan::parse(&bytes).ok()?).into_owned();
        Some(Planned {
            model: TrayModel::new(&t, true),
            tasks: vec![t],
            bytes,
            success_probability: c.summary.success_probability?,
            expected_steps: c.summary.expected_steps?,
        })
    }

    /// Part `v`'s start state and the beams' true distances of one run.
    /// A calibrated beam's true place is drawn first: the part starts in
    /// the copy of the states of its class.
    fn start(&self, v: usize, rng: &mut ChaCha8Rng) -> Result<(usize, Vec<f64>), PlanRunError> {
        let (t, model) = (&self.tasks[v], &self.model);
        let mut starts: Vec<usize> = model
            .finite
            .initial
            .iter()
            .copied()
            .filter(|x| model.member_of[*x] == v)
            .collect();
        let calibrated = model.placement.as_ref().filter(|p| p.calibrates());
        let draw_beams = |rng: &mut ChaCha8Rng| -> Vec<f64> {
            t.beams
                .iter()
                .map(|b| rng.random_range(b.near..=b.far))
                .collect()
        };
        Ok(match calibrated {
            None => {
                let first = starts[rng.random_range(0..starts.len())];
                (first, draw_beams(rng))
            }
            Some(p) => {
                let beams = draw_beams(rng);
                let d = beams[p.beam];
                let per = model.poses.len() / p.copies();
                let class = p.places.iter().position(|[a, b]| d >= *a && d <= *b);
                starts.retain(|x| Some(x / per) == class);
                if starts.is_empty() {
                    return Err(PlanRunError::Uncovered { distance: d });
                }
                (starts[rng.random_range(0..starts.len())], beams)
            }
        })
    }

    /// One run from a random start with random beam distances: the steps
    /// it took (tilts and beam reads, up to a fault), how it ended, and,
    /// where its goal names a part, whether the true one.
    /// With several parts the true part is drawn first, uniformly.
    pub(super) fn run(
        &self,
        rng: &mut ChaCha8Rng,
        params: TiltParams,
        s: &Settings,
    ) -> (usize, Result<(), PlanRunError>, Option<bool>) {
        let plan = match Plan::parse(&self.bytes) {
            Ok(p) => p,
            Err(e) => return (0, Err(e.into()), None),
        };
        let v = if self.tasks.len() > 1 {
            rng.random_range(0..self.tasks.len())
        } else {
            0
        };
        let (t, model) = (&self.tasks[v], &self.model);
        let tray = &model.members[v].tray;
        let (first, beams) = match self.start(v, rng) {
            Ok(s) => s,
            Err(e) => return (0, Err(e), None),
        };
        let first_state = first;
        let first = model.poses[first];
        let moved = model.placement.as_ref().map(|p| (p, rng.random::<f64>()));
        let pose = place(tray, &first, rng);
        // Each tilt's errors in azimuth and magnitude, drawn ahead (a run
        // tilts far fewer times).
        let mut error = |deg: f64| {
            let e = deg.to_radians();
            if e > 0.0 {
                rng.random_range(-e..=e)
            } else {
                0.0
            }
        };
        let offsets = (0..256)
            .map(|_| [error(s.tilt_noise_deg), error(s.tilt_magnitude_noise_deg)])
            .collect();
        let tilt = f64::from(t.rig.tilt_deg).to_radians();
        let mut rig = rig::PhysicsRig {
            setup: setup(t, tray),
            params,
            offsets,
            servos: Servos::new(drive(s), t.rig.settle_ms, tilt, t.rig.period_us),
            task: t,
            tray,
            beams,
            moved,
            pose,
            at: Some(first),
            touching: [false; 4],
            unsettled: false,
            tilts: 0,
            diverged: None,
        };
        let mut exec = Execution::new(&plan);
        let mut steps = 0;
        let outcome = loop {
            match exec.step(&mut rig) {
                Ok(Step::Finished(o)) => break Ok(o),
                Ok(_) => steps += 1,
                Err(e) => break Err(e),
            }
        };
        // Whether the goal the run ended in names the true part, where it
        // names one.
        let named = outcome.as_ref().ok().and_then(|o| {
            let part = self
                .model
                .goal_parts
                .get(usize::from(o.goal))
                .copied()
                .flatten()?;
            Some(part == self.model.members[v].identity)
        });
        let result = outcome
            .map_err(|fault| PlanRunError::Fault {
                from: describe(&first),
                fault,
            })
            .and_then(|o| {
                self.judge(&rig, (v, &first), usize::from(o.goal))?;
                self.calibrated(&rig, usize::from(o.goal), first_state)
            });
        (steps, result, named)
    }

    /// Whether the goal a run ended in names the range its calibrated
    /// beam truly lies in (the run started in state `from`).
    fn calibrated(
        &self,
        rig: &rig::PhysicsRig,
        goal: usize,
        from: usize,
    ) -> Result<(), PlanRunError> {
        let Some(p) = self.model.placement.as_ref().filter(|p| p.calibrates()) else {
            return Ok(());
        };
        let d = rig.beams[p.beam];
        match self.model.goal_calibrations.get(goal).copied().flatten() {
            Some(gwn_runtime::table::Calibration::Beam { lo_mm, hi_mm, .. })
                if d >= f64::from(lo_mm) - 1e-6 && d <= f64::from(hi_mm) + 1e-6 =>
            {
                Ok(())
            }
            other => Err(PlanRunError::Miscalibrated {
                from: self.model.finite.states[from].clone(),
                distance: d,
                named: format!("{other:?}"),
            }),
        }
    }

    /// Whether the run of part `v` from `first` that `rig` followed ended
    /// in `goal`, and the goal names that part.
    fn judge(
        &self,
        rig: &rig::PhysicsRig,
        (v, first): (usize, &Pose),
        goal: usize,
    ) -> Result<(), PlanRunError> {
        let model = &self.model;
        let tray = &model.members[v].tray;
        let identity = model.members[v].identity;
        if let Some(Some(named)) = model.goal_parts.get(goal) {
            if *named != identity {
                let name = |i: usize| model.part_names.get(i).cloned().unwrap_or_default();
                return Err(PlanRunError::WrongPart {
                    from: describe(first),
                    named: name(*named),
                    truly: name(identity),
                    diverged: rig
                        .diverged
                        .as_ref()
                        .map(|d| format!("; first off the model at {d}"))
                        .unwrap_or_default(),
                });
            }
        }
        let goal = model.finite.goals.get(goal);
        let own = |i: &&usize| model.member_of[**i] == v;
        let hit = goal.is_some_and(|g| {
            g.iter().filter(own).any(|i| {
                matches(
                    tray,
                    rig.touching,
                    &rig.pose,
                    &model.poses[*i],
                    PLAN_TOLERANCE_DEG,
                )
            })
        });
        if hit {
            return Ok(());
        }
        // A goal over several beam places holds each pose once per place.
        let mut promised: Vec<String> = goal
            .map(|g| {
                g.iter()
                    .filter(own)
                    .map(|i| describe(&model.poses[*i]))
                    .collect()
            })
            .unwrap_or_default();
        let mut seen = std::collections::HashSet::new();
        promised.retain(|p| seen.insert(p.clone()));
        Err(PlanRunError::Missed {
            from: describe(first),
            theta_deg: rig.pose.theta.rem_euclid(tray.period).to_degrees(),
            x: rig.pose.center[0],
            y: rig.pose.center[1],
            unsettled: if rig.unsettled {
                " (a tilt did not settle)"
            } else {
                ""
            },
            promised: promised.join(", "),
            diverged: rig
                .diverged
                .as_ref()
                .map(|d| format!("; first off the model at {d}"))
                .unwrap_or_default(),
        })
    }
}

/// How a plan run went wrong.
#[derive(Debug, thiserror::Error)]
pub(super) enum PlanRunError {
    #[error("the table does not load: {0}")]
    Load(#[from] gwn_runtime::LoadError),
    /// The goal the run ended in names another part than the true one.
    #[error("part \"{truly}\" from {from}: the plan ended naming part \"{named}\"{diverged}")]
    WrongPart {
        from: String,
        named: String,
        truly: String,
        diverged: String,
    },
    #[error("the calibrated beam at {distance:.3} mm lies in no class of the model")]
    Uncovered { distance: f64 },
    #[error(
        "from {from}: the calibrated beam lies at {distance:.3} mm, the plan ended naming {named}"
    )]
    Miscalibrated {
        from: String,
        distance: f64,
        named: String,
    },
    #[error("from {from}: fault {fault:?}")]
    Fault {
        from: String,
        fault: gwn_runtime::Fault<RigFailure>,
    },
    /// The run ended elsewhere than promised; `unsettled` and `diverged`
    /// are notes, empty or led by their separator.
    #[error("from {from}: ended at {theta_deg:.2}° near ({x:.1}, {y:.1}){unsettled}, the plan promised {{{promised}}}{diverged}")]
    Missed {
        from: String,
        theta_deg: f64,
        x: f64,
        y: f64,
        unsettled: &'static str,
        promised: String,
        diverged: String,
    },
}

/// The servos' drive `gwn validate`'s settings give.
fn drive(s: &Settings) -> Drive {
    Drive::new(
        s.servo_deg_per_s,
        s.servo_accel_deg_per_s2,
        s.servo_backlash_deg,
    )
}
