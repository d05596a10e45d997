//! `gwn validate --physics`: the task's mechanics model and its compiled
//! plan against the physics engine.

use crate::io::{json, note, outln, Failure, Input};
use gwn_domains::report::{Settings, Validation};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    task: PathBuf,
    /// Use the physics engine (the only check there is; required).
    #[arg(long)]
    physics: bool,
    /// Random (orientation, squeeze angle) or (pose, tilt) cases.
    #[arg(long, default_value_t = 500, value_parser = crate::io::count(10_000_000))]
    cases: usize,
    /// Draw a random polygon (3 to 10 vertices) for every case instead of
    /// the task's part; the task's friction (and tray) is kept.
    #[arg(long)]
    random_parts: bool,
    /// Runs of the compiled plan in the physics engine.
    #[arg(long, default_value_t = 100, value_parser = crate::io::count(1_000_000))]
    plan_trials: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Tray tasks: run the engine without its speed governor (which caps
    /// speeds so that motions stay quasi-static, as the model assumes).
    #[arg(long)]
    no_governor: bool,
    /// Tray tasks: draw each case's tilt anywhere in its class, its ends
    /// included (a tenth of the time each), not only at its middle.
    #[arg(long)]
    whole_class: bool,
    /// Tray tasks: plan runs tilt off each commanded azimuth by up to this
    /// many degrees (uniform; the planner allows 1).
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    tilt_noise_deg: f64,
    /// Tray tasks: plan runs tilt by the task's tilt_deg plus or minus up
    /// to this many degrees (uniform).
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    tilt_magnitude_noise_deg: f64,
    /// Tray tasks: each servo's speed in plan runs, degrees per second; the
    /// two move on their own, and the tray levels between tilts as the rig
    /// does (0: the servos jump to their angles).
    #[arg(long, value_name = "DEG_PER_S", default_value_t = Settings::default().servo_deg_per_s)]
    servo_deg_per_s: f64,
    // Issue 23 (tray fidelity): servo acceleration and backlash.
    /// Tray tasks: each servo's acceleration and braking in plan runs,
    /// degrees per second squared (0: no limit; default: reaching 300°/s
    /// within one 20 ms PWM period, an assumption: datasheets do not say).
    #[arg(long, value_name = "DEG_PER_S2", default_value_t = Settings::default().servo_accel_deg_per_s2)]
    servo_accel: f64,
    /// Tray tasks: each servo's backlash in plan runs, degrees: the tray
    /// lags the servo by up to half of it either way (default: the
    /// TowerPro MG996R datasheet's 5 µs dead band, at 500 µs per 45°).
    #[arg(long, value_name = "DEG", default_value_t = Settings::default().servo_backlash_deg)]
    servo_backlash_deg: f64,
    /// Squeeze tasks: plan runs squeeze off each commanded angle by up to
    /// this, degrees, uniform (default: the task's gripper.angle_error_deg).
    #[arg(long, value_name = "DEG")]
    angle_noise_deg: Option<f64>,
    /// Minimum agreement; below it the command exits 3.
    #[arg(long, default_value_t = 0.0)]
    min_agreement: f64,
    /// Least share of plan runs that must end as promised; below it the
    /// command exits 3 (default: every run).
    #[arg(long, value_name = "FRACTION", default_value_t = 1.0)]
    min_plan_success: f64,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    check_args(&a)?;
    let t = input.task(&a.task)?;
    let settings = Settings {
        cases: a.cases,
        random_parts: a.random_parts,
        plan_trials: a.plan_trials,
        seed: a.seed,
        governor: !a.no_governor,
        whole_class: a.whole_class,
        tilt_noise_deg: a.tilt_noise_deg,
        tilt_magnitude_noise_deg: a.tilt_magnitude_noise_deg,
        servo_deg_per_s: a.servo_deg_per_s,
        servo_accel_deg_per_s2: a.servo_accel,
        servo_backlash_deg: a.servo_backlash_deg,
        angle_noise_deg: a.angle_noise_deg,
    };
    let mut report = |what: &str, done: usize, total: usize| {
        note!("gwn: validate: {done}/{total} {what}");
    };
    let (v, what) = t
        .validate(&settings, &mut report)
        .map_err(|e| Failure::input(format!("{}: {e}", a.task.display())))?;
    if a.json {
        json(&v)?;
    } else {
        print(t.name(), &v, what)?;
    }
    judge(&a, &v)
}

fn check_args(a: &Args) -> Result<(), Failure> {
    if !a.physics {
        return Err(Failure::input(
            "validate needs --physics (the only validation there is)".into(),
        ));
    }
    if !(0.0..=1.0).contains(&a.min_agreement) {
        return Err(Failure::input(format!(
            "--min-agreement {}: use 0 to 1",
            a.min_agreement
        )));
    }
    if !(0.0..=1.0).contains(&a.min_plan_success) {
        return Err(Failure::input(format!(
            "--min-plan-success {}: use 0 to 1",
            a.min_plan_success
        )));
    }
    if !(0.0..=10.0).contains(&a.tilt_noise_deg) {
        return Err(Failure::input(format!(
            "--tilt-noise-deg {}: use 0 to 10",
            a.tilt_noise_deg
        )));
    }
    if !(0.0..=5.0).contains(&a.tilt_magnitude_noise_deg) {
        return Err(Failure::input(format!(
            "--tilt-magnitude-noise-deg {}: use 0 to 5",
            a.tilt_magnitude_noise_deg
        )));
    }
    if !(0.0..=1e6).contains(&a.servo_deg_per_s) {
        return Err(Failure::input(format!(
            "--servo-deg-per-s {}: use 0 (servos that jump) to 1e6",
            a.servo_deg_per_s
        )));
    }
    check_servo(a)
}

/// Issue 23: the servos' acceleration and backlash.
fn check_servo(a: &Args) -> Result<(), Failure> {
    if !(0.0..=1e7).contains(&a.servo_accel) {
        return Err(Failure::input(format!(
            "--servo-accel {}: use 0 (no limit) to 1e7 degrees per second squared",
            a.servo_accel
        )));
    }
    if a.angle_noise_deg.is_some_and(|e| !(0.0..=5.0).contains(&e)) {
        return Err(Failure::input(format!(
            "--angle-noise-deg {}: use 0 to 5",
            a.angle_noise_deg.unwrap_or_default()
        )));
    }
    if !(0.0..=5.0).contains(&a.servo_backlash_deg) {
        return Err(Failure::input(format!(
            "--servo-backlash-deg {}: use 0 to 5",
            a.servo_backlash_deg
        )));
    }
    Ok(())
}

/// The report as text; `what` names the cases ("squeezes", "tilts").
fn print(task: &str, v: &Validation, what: &str) -> Result<(), Failure> {
    let [lo, hi] = v.agreement_interval;
    outln!(
        "{}: {:.1}% (95%: {:.1}-{:.1}%) of {} {what} agree with the model within {}° (μ = {}, {} unsettled); {} more drawn the model calls confusing, not counted ({:.1}% abstained); {:.2} outcomes allowed per case on average; {:.1} s",
        task,
        v.agreement * 100.0,
        lo * 100.0,
        hi * 100.0,
        v.cases,
        v.tolerance_deg,
        v.friction,
        v.unsettled,
        v.abstained,
        100.0 * v.abstained as f64 / (v.cases + v.abstained).max(1) as f64,
        v.mean_predicted,
        v.seconds
    )?;
    for d in &v.disagreements {
        outln!("  disagrees: {d}")?;
    }
    match v.plan_success {
        Some(p) => {
            let [lo, hi] = v.plan_success_interval.unwrap_or([0.0, 1.0]);
            outln!(
                "plan: {:.1}% (95%: {:.1}-{:.1}%) of {} physical runs ended as promised",
                p * 100.0,
                lo * 100.0,
                hi * 100.0,
                v.plan_trials
            )?
        }
        None if v.random_parts => {
            outln!("plan: none (no random part drawn had a winning strategy)")?
        }
        None => outln!("plan: none (the task has no winning strategy)")?,
    }
    for f in &v.plan_failures {
        outln!("  failed: {f}")?;
    }
    if let Some(a) = &v.identification {
        outln!(
            "identification: {} of {} plan runs named the part truly there (accuracy {:.4})",
            a.right,
            a.runs,
            a.rate()
        )?;
    }
    if let (Some(p), Some(e), Some(m)) = (
        v.plan_success_probability,
        v.plan_expected_steps,
        v.plan_mean_steps,
    ) {
        outln!(
            "plan figures: the model gives success {:.3} in {e:.2} steps expected; the runs took {m:.2} on average",
            p
        )?;
    }
    print_calibration(v)
}

/// The model's probabilities beside the engine's frequencies.
fn print_calibration(v: &Validation) -> Result<(), Failure> {
    if v.calibration.is_empty() {
        return Ok(());
    }
    outln!("calibration (tilts the model gives several outcomes; azimuth uniform within the slack): model probability vs engine frequency")?;
    for c in &v.calibration {
        let cells: Vec<String> = c
            .outcomes
            .iter()
            .map(|o| format!("{} {:.3} vs {:.3}", o.pose, o.probability, o.frequency))
            .collect();
        outln!(
            "  from {} tilt {:.2}°, {} runs: {}; elsewhere {}",
            c.from,
            c.tilt_deg,
            c.runs,
            cells.join(", "),
            c.elsewhere
        )?;
    }
    Ok(())
}

/// Exit 3 below --min-agreement or --min-plan-success.
fn judge(a: &Args, v: &Validation) -> Result<(), Failure> {
    if v.agreement < a.min_agreement {
        return Err(Failure::failed(format!(
            "agreement {:.3} is below --min-agreement {}",
            v.agreement, a.min_agreement
        )));
    }
    if let Some(p) = v.plan_success.filter(|p| *p < a.min_plan_success) {
        let promised = (p * v.plan_trials as f64).round();
        return Err(Failure::failed(format!(
                "{promised} of {} plan runs in the physics engine ended as promised ({:.1}%), below --min-plan-success {}",
                v.plan_trials,
                p * 100.0,
                a.min_plan_success
            ),
        ));
    }
    Ok(())
}
