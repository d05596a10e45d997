//! What the checks report: `gwn verify`'s verdict, `gwn simulate`'s and
//! `gwn validate`'s reports. Their field names are a contract (`--json`).

use gwn_runtime::{Outcome, Plan};
use serde::Serialize;

/// The `--json` report of `gwn verify`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    pub ok: bool,
    /// Longest run over all initial states and natures.
    pub worst_case_steps: u32,
    pub stated_depth: u32,
    pub table_nodes: usize,
    /// (node, state) pairs followed.
    pub pairs_checked: usize,
    pub problems: Vec<String>,
    /// The probability that a run ends in the goal its end claims, from
    /// the table and the task's probabilities; null where the domain has
    /// none.
    pub success_probability: Option<f64>,
    /// The expected number of steps, likewise.
    pub expected_steps: Option<f64>,
    /// (leaf, state) pairs that end at a hopeful leaf: not failures, the
    /// plan's promise covers them.
    pub hopeful: usize,
    /// Of those, the pairs whose state is in the leaf's claimed goal
    /// (where the check knows the state; else 0).
    pub hopeful_right: usize,
    /// (leaf, state) pairs that end at a give-up leaf.
    pub gave_up: usize,
}

/// How the runs a check or a simulation followed ended at stochastic
/// leaves, counted apart from goals and faults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ends {
    pub hopeful: usize,
    pub hopeful_right: usize,
    pub gave_up: usize,
}

impl std::ops::AddAssign for Ends {
    fn add_assign(&mut self, o: Ends) {
        self.hopeful += o.hopeful;
        self.hopeful_right += o.hopeful_right;
        self.gave_up += o.gave_up;
    }
}

impl Verdict {
    /// The verdict on a check's runs: `pairs` (node, state) pairs followed,
    /// the longest run `worst` steps (held to the plan's stated depth), and
    /// the problems met on the way.
    pub fn of_runs(
        plan: &gwn_runtime::Plan<'_>,
        pairs: usize,
        worst: u32,
        mut problems: Vec<String>,
    ) -> Verdict {
        problems.extend(depth_problem(worst, plan.max_depth()));
        Verdict {
            ok: problems.is_empty(),
            worst_case_steps: worst,
            stated_depth: plan.max_depth(),
            table_nodes: usize::from(plan.node_count()),
            pairs_checked: pairs,
            problems,
            success_probability: None,
            expected_steps: None,
            hopeful: 0,
            hopeful_right: 0,
            gave_up: 0,
        }
    }

    /// Sets the counts of runs that ended at stochastic leaves.
    pub fn with_ends(mut self, e: Ends) -> Verdict {
        self.hopeful = e.hopeful;
        self.hopeful_right = e.hopeful_right;
        self.gave_up = e.gave_up;
        self
    }

    /// Adds problems found beside the runs (the rig section, say).
    pub fn add(&mut self, problems: impl IntoIterator<Item = String>) {
        for p in problems {
            self.problems.push(p);
            self.ok = false;
        }
    }
}

/// The stated depth must be the runs' worst case: a controller stops a run
/// that goes on longer, so a larger one (up to 2^32 - 1) would disable that
/// guard, and a smaller one stops runs that the plan still needs.
pub fn depth_problem(worst: u32, stated: u32) -> Option<String> {
    match worst.cmp(&stated) {
        std::cmp::Ordering::Equal => None,
        std::cmp::Ordering::Greater => Some(format!(
            "runs take up to {worst} steps, more than the stated depth {stated}"
        )),
        std::cmp::Ordering::Less => Some(format!(
            "the stated depth is {stated}, but runs take at most {worst} steps: a controller would let a run go on {} steps too long",
            stated - worst
        )),
    }
}

/// Whether a table's rig section is the one the task's model writes.
pub fn rig_problem(plan: &gwn_runtime::Plan<'_>, expected: &[u8]) -> Option<String> {
    let got = plan.rig_config();
    (got != expected).then(|| {
        format!(
            "the rig section ({} bytes) is not the task's ({} bytes){}",
            got.len(),
            expected.len(),
            if got.len() == expected.len() {
                ": its settings differ"
            } else {
                ""
            }
        )
    })
}

/// What verification learnt about each table node.
pub struct Reach {
    /// Finite domain: the states that can be present at each node (sorted).
    pub states: Vec<Vec<usize>>,
    /// What can be present at each node, as text.
    pub labels: Vec<String>,
    /// Worst-case steps to go from each node over those states.
    pub steps_to_go: Vec<u32>,
}

/// The `--json` report of `gwn simulate`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct SimReport {
    pub nature: String,
    pub trials: usize,
    pub successes: usize,
    /// Runs the executor stopped with a fault.
    pub faults: usize,
    /// Runs that ended at `Done` with the true state outside that goal.
    pub wrong_goal: usize,
    /// Runs that ended at a hopeful leaf (neither successes nor failures
    /// unless the claimed goal held: then they are successes too).
    pub hopeful: usize,
    /// Hopeful ends whose claimed goal truly held.
    pub hopeful_right: usize,
    /// Runs that ended at a give-up leaf (not faults: the plan chose it).
    pub gave_up: usize,
    pub max_steps: u32,
    pub mean_steps: f64,
    pub stated_depth: u32,
    /// The first failing run, described.
    pub first_failure: Option<String>,
    /// The runs covered every initial state and every choice nature may
    /// make (nature `every`, within its run bound).
    pub exhaustive: bool,
    /// With nature `random` (drawn from the task's probabilities): the 95%
    /// interval (Wilson score) of the success rate `successes / trials`.
    pub success_interval: Option<[f64; 2]>,
    /// With nature `random`: the 95% interval of the mean steps (normal
    /// approximation, the sample's own spread).
    pub mean_steps_interval: Option<[f64; 2]>,
    /// Identification and calibration accuracy, for plans that name parts
    /// or calibrations.
    #[serde(flatten)]
    pub identified: Identified,
    #[serde(skip)]
    total_steps: u64,
    #[serde(skip)]
    total_squares: f64,
}

impl SimReport {
    /// A report of up to `trials` runs.
    pub fn new(nature: String, trials: usize, stated_depth: u32) -> SimReport {
        SimReport {
            nature,
            trials,
            successes: 0,
            faults: 0,
            wrong_goal: 0,
            hopeful: 0,
            hopeful_right: 0,
            gave_up: 0,
            max_steps: 0,
            mean_steps: 0.0,
            stated_depth,
            first_failure: None,
            exhaustive: false,
            success_interval: None,
            mean_steps_interval: None,
            identified: Identified::default(),
            total_steps: 0,
            total_squares: 0.0,
        }
    }

    /// Counts one run of `steps` steps; `failure` says why it failed, and
    /// `start` describes where it began, for the first failure.
    pub fn record(&mut self, trial: usize, steps: u32, start: &str, failure: Option<String>) {
        self.max_steps = self.max_steps.max(steps);
        self.total_steps += u64::from(steps);
        self.total_squares += f64::from(steps) * f64::from(steps);
        match failure {
            None => self.successes += 1,
            Some(why) if self.first_failure.is_none() => {
                self.first_failure = Some(format!("trial {trial}, starting {start}: {why}"));
            }
            Some(_) => {}
        }
    }

    /// Counts one run of `steps` steps that neither succeeded nor failed: a
    /// give-up, or a hopeful end whose goal did not hold.
    pub fn record_unmet(&mut self, steps: u32) {
        self.max_steps = self.max_steps.max(steps);
        self.total_steps += u64::from(steps);
        self.total_squares += f64::from(steps) * f64::from(steps);
    }

    /// Closes the report after `runs` runs.
    pub fn finish(&mut self, runs: usize, exhaustive: bool) {
        self.trials = runs;
        self.mean_steps = self.total_steps as f64 / runs.max(1) as f64;
        self.exhaustive = exhaustive;
        if self.nature == "random" && runs > 0 {
            self.success_interval = Some(wilson(self.successes, runs));
            self.mean_steps_interval = Some(mean_interval(
                runs,
                self.total_steps as f64,
                self.total_squares,
            ));
        }
    }
}

/// What a run truly had: the part (as the table's identity section
/// numbers the parts) and the calibrated quantity (the beam's distance
/// from its wall, or the encoder's zero offset, mm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Truth {
    pub part: Option<u8>,
    pub calibration: Option<f64>,
}

/// Of the runs that ended naming a part (or a calibration), how many
/// were right.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Accuracy {
    pub runs: usize,
    pub right: usize,
}

impl Accuracy {
    pub fn rate(&self) -> f64 {
        self.right as f64 / self.runs.max(1) as f64
    }
}

/// Identification and calibration accuracy over runs (`--json`:
/// `identification` and `calibration`, each `{runs, right}` or null).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Identified {
    pub identification: Option<Accuracy>,
    pub calibration: Option<Accuracy>,
}

impl Identified {
    /// Counts a run that ended with `o`, truly having `truth`: where the
    /// plan's identity section says what `o.goal` holds.
    pub fn count(&mut self, plan: &Plan<'_>, o: &Outcome, truth: &Truth) {
        let Some(info) = plan.goal_info(o.goal) else {
            return;
        };
        if let Some(p) = info.part {
            let a = self.identification.get_or_insert_with(Accuracy::default);
            a.runs += 1;
            a.right += usize::from(truth.part == Some(p));
        }
        if let Some(c) = info.calibration {
            use gwn_runtime::table::Calibration as C;
            let (lo, hi) = match c {
                C::Beam { lo_mm, hi_mm, .. } | C::Offset { lo_mm, hi_mm } => {
                    (f64::from(lo_mm), f64::from(hi_mm))
                }
            };
            // The range is stored as f32: allow its rounding.
            let slack = 1e-6 * lo.abs().max(hi.abs()).max(1.0);
            let a = self.calibration.get_or_insert_with(Accuracy::default);
            a.runs += 1;
            a.right += usize::from(
                truth
                    .calibration
                    .is_some_and(|x| x >= lo - slack && x <= hi + slack),
            );
        }
    }

    /// The lines `simulate` and `emulate` print.
    pub fn lines(&self) -> Vec<String> {
        let line = |what: &str, a: &Accuracy| {
            format!(
                "{what}: {} of {} runs right (accuracy {:.4})",
                a.right,
                a.runs,
                a.rate()
            )
        };
        let mut out = Vec::new();
        if let Some(a) = &self.identification {
            out.push(line("identification (the part the goal names)", a));
        }
        if let Some(a) = &self.calibration {
            out.push(line("calibration (the range the goal names)", a));
        }
        out
    }
}

/// The 95% interval of a mean over `runs` values of sum `total` and sum
/// of squares `squares` (normal approximation, the sample's own spread).
pub fn mean_interval(runs: usize, total: f64, squares: f64) -> [f64; 2] {
    let n = runs.max(1) as f64;
    let mean = total / n;
    let var = if runs > 1 {
        ((squares - n * mean * mean) / (n - 1.0)).max(0.0)
    } else {
        0.0
    };
    let half = 1.96 * (var / n).sqrt();
    [mean - half, mean + half]
}

/// The `--json` report of `gwn validate`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    pub cases: usize,
    /// Fraction of cases whose physical outcome lies in the predicted set.
    pub agreement: f64,
    /// Its 95% interval (Wilson score).
    pub agreement_interval: [f64; 2],
    /// Cases drawn that the model calls confusing, drawn again (plans never
    /// use them), so not among `cases`: the model abstained on
    /// `abstained / (cases + abstained)` of what was drawn.
    pub abstained: usize,
    /// The mean number of outcomes the model allowed per case (1: a point
    /// prediction; more where it cannot tell which).
    pub mean_predicted: f64,
    pub tolerance_deg: f64,
    pub friction: f64,
    pub random_parts: bool,
    /// Cases where the physics did not come to rest (counted as disagreeing).
    pub unsettled: usize,
    /// The first disagreeing cases, described.
    pub disagreements: Vec<String>,
    pub plan_trials: usize,
    /// Fraction of plan runs that ended as promised, if a plan exists.
    pub plan_success: Option<f64>,
    /// Its 95% interval (Wilson score).
    pub plan_success_interval: Option<[f64; 2]>,
    pub plan_failures: Vec<String>,
    pub seconds: f64,
    /// Tray tasks: for tilts the model gives several outcomes, its
    /// probability of each beside the engine's frequency (empty with
    /// random parts, whose models differ).
    pub calibration: Vec<Calibration>,
    /// The plans' own figures under the model's probabilities, averaged
    /// over the runs (each run's plan, with random parts), beside what the
    /// runs did: their mean steps, sensings included.
    pub plan_success_probability: Option<f64>,
    pub plan_expected_steps: Option<f64>,
    pub plan_mean_steps: Option<f64>,
    /// For plans that name parts: of the plan runs that ended at a goal
    /// naming one, how many named the part truly there (drawn per run).
    pub identification: Option<Accuracy>,
}

/// One start pose and tilt of the model with several outcomes, tilted
/// `runs` times in the engine with the azimuth uniform in the window the
/// model assumes.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    pub from: String,
    pub tilt_deg: f64,
    pub runs: usize,
    pub outcomes: Vec<Calibrated>,
    /// Runs that ended in none of the outcomes, or did not settle.
    pub elsewhere: usize,
}

/// An outcome's probability in the model and how many runs ended there.
#[derive(Clone, Debug, Serialize)]
pub struct Calibrated {
    pub pose: String,
    pub probability: f64,
    pub ended: usize,
    pub frequency: f64,
}

/// The agreement cases of `gwn validate --physics` as they are counted.
#[derive(Default)]
pub struct Tally {
    pub done: usize,
    pub agree: usize,
    pub unsettled: usize,
    pub abstained: usize,
    /// Outcomes the model allowed, over all cases.
    pub predictions: usize,
    pub disagreements: Vec<String>,
}

impl Tally {
    /// Counts a case that agreed (`ok`) or not; `describe` tells the first
    /// ten that did not.
    pub fn case(&mut self, ok: bool, settled: bool, describe: impl FnOnce() -> String) {
        if ok {
            self.agree += 1;
        } else {
            self.unsettled += usize::from(!settled);
            if self.disagreements.len() < 10 {
                self.disagreements.push(describe());
            }
        }
        self.done += 1;
    }

    /// Calls `progress` every tenth of the cases.
    pub fn progress(&self, s: &Settings, progress: &mut dyn FnMut(&str, usize, usize)) {
        if self.done.is_multiple_of((s.cases / 10).max(1)) {
            progress("cases", self.done, s.cases);
        }
    }

    /// The report, with the plan runs' success and failures.
    pub fn validation(
        self,
        s: &Settings,
        (tolerance_deg, friction): (f64, f64),
        (plan_success, plan_failures): (Option<f64>, Vec<String>),
        start: std::time::Instant,
    ) -> Validation {
        let done = self.done;
        Validation {
            cases: done,
            agreement: self.agree as f64 / done.max(1) as f64,
            agreement_interval: wilson(self.agree, done),
            abstained: self.abstained,
            mean_predicted: self.predictions as f64 / done.max(1) as f64,
            plan_success_interval: plan_success
                .map(|p| wilson((p * s.plan_trials as f64).round() as usize, s.plan_trials)),
            tolerance_deg,
            friction,
            random_parts: s.random_parts,
            unsettled: self.unsettled,
            disagreements: self.disagreements,
            plan_trials: if plan_success.is_some() {
                s.plan_trials
            } else {
                0
            },
            plan_success,
            plan_failures,
            seconds: start.elapsed().as_secs_f64(),
            calibration: Vec::new(),
            plan_success_probability: None,
            plan_expected_steps: None,
            plan_mean_steps: None,
            identification: None,
        }
    }
}

impl Validation {
    /// Where `ran` plan runs were made of the [`Settings::plan_trials`]
    /// asked (none: no plan), the counts and the interval say so.
    pub fn ran(&mut self, ran: usize) {
        if let Some(p) = self.plan_success.filter(|_| ran != self.plan_trials) {
            self.plan_trials = ran;
            self.plan_success_interval = Some(wilson((p * ran as f64).round() as usize, ran));
        }
    }
}

/// The 95% Wilson score interval of `k` successes in `n` trials.
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (n, p, z) = (n as f64, k as f64 / n as f64, 1.959964);
    let centre = p + z * z / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    let scale = 1.0 + z * z / n;
    [
        ((centre - half) / scale).max(0.0),
        ((centre + half) / scale).min(1.0),
    ]
}

/// What `gwn validate` runs; the default is the CLI's.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub cases: usize,
    /// A fresh random polygon (3 to 10 vertices) for every case.
    pub random_parts: bool,
    pub plan_trials: usize,
    pub seed: u64,
    /// The engine's speed governor on (the default; a modelling choice
    /// that keeps motions quasi-static), or off (`--no-governor`).
    pub governor: bool,
    /// Tray tasks: draw each case's tilt anywhere in its class, its ends
    /// included, rather than at the class's middle (where plans tilt).
    pub whole_class: bool,
    /// Tray tasks: plan runs tilt off each commanded azimuth by up to this
    /// (degrees, uniform), as a servo may.
    pub tilt_noise_deg: f64,
    /// Tray tasks: and off the tilt's magnitude by up to this (degrees).
    pub tilt_magnitude_noise_deg: f64,
    /// Tray tasks: each servo's speed in plan runs (degrees per second;
    /// 0: they jump to their angles).
    pub servo_deg_per_s: f64,
    // Issue 23 (tray fidelity): the servos' acceleration and backlash.
    /// Tray tasks: each servo's acceleration and braking in plan runs
    /// (degrees per second squared; 0: no limit).
    pub servo_accel_deg_per_s2: f64,
    /// Tray tasks: each servo's backlash in plan runs (degrees): the tray
    /// lags the servo by up to half of it either way.
    pub servo_backlash_deg: f64,
    /// Squeeze tasks: plan runs squeeze off each commanded angle by up to
    /// this (degrees, uniform); `None`: the task's `gripper.angle_error_deg`.
    pub angle_noise_deg: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            cases: 500,
            random_parts: false,
            plan_trials: 100,
            seed: 0,
            governor: true,
            whole_class: false,
            tilt_noise_deg: 0.0,
            tilt_magnitude_noise_deg: 0.0,
            // A hobby servo's 0.2 s per 60°.
            servo_deg_per_s: 300.0,
            // Issue 23: no hobby servo datasheet gives an acceleration;
            // taken as reaching the 300°/s within one 20 ms PWM period.
            servo_accel_deg_per_s2: 15_000.0,
            // Issue 23: the TowerPro MG996R datasheet's dead band width,
            // 5 µs, at the rig's default 500 µs per 45°.
            servo_backlash_deg: 0.45,
            angle_noise_deg: None,
        }
    }
}

/// The confusing-node kinds `gwn plan --json` always reports, in this
/// order (zero where a domain prunes none): the tray's `multi_wall`,
/// `no_contact` and `undecided`, and `empty`, which any domain may count.
pub const CONFUSING_KINDS: [&str; 4] = ["multi_wall", "no_contact", "empty", "undecided"];
