//! The tray domain end to end: random polygons planned with and without
//! beams, every table checked by `verify` (which recomputes each tilt from
//! its azimuth) and run by the executor against an adversarial nature.

mod common;

use common::compile;
use gwn_domains::part::Part;
use gwn_domains::report::{Settings, Validation};
use gwn_domains::simulate::Nature;
use gwn_domains::task::Task;
use gwn_domains::tray::mechanics::Wall;
use gwn_domains::tray::{Beam, GoalKind, TrayTask};
use gwn_planner::search::Options;
use gwn_runtime::tray::{TrayConfig, DEFAULT_SERVO};
use gwn_runtime::Plan;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn random_task(n: usize, seed: u64, friction: f64) -> Option<TrayTask> {
    let part = Part::random(n, 20.0, &mut ChaCha8Rng::seed_from_u64(seed))?;
    let beam = |wall| Beam {
        wall,
        near: 14.0,
        far: 18.0,
    };
    Some(TrayTask {
        name: format!("random-{n}-{seed}"),
        part,
        width: 250.0,
        height: 200.0,
        wall_friction: friction,
        tilt_deg: 10.0,
        bottom_friction: 0.0,
        tilt_given: true,
        beams: vec![
            beam(Wall::South),
            beam(Wall::East),
            beam(Wall::North),
            beam(Wall::West),
        ],
        start: vec![Wall::North, Wall::East, Wall::South, Wall::West],
        goal: GoalKind::Pose,
        rig: TrayConfig::new(10.0, 500, DEFAULT_SERVO),
    })
}

fn sensorless() -> Options {
    Options {
        sensing: false,
        ..Options::default()
    }
}

fn check_table(task: &dyn Task, bytes: &[u8], depth: u32) {
    let plan = Plan::parse(bytes).unwrap();
    let (verdict, _) = task.verify(&plan);
    assert!(verdict.ok, "{}: {:?}", task.name(), verdict.problems);
    assert_eq!(verdict.worst_case_steps, depth, "{}", task.name());
    let report = task.simulate(&plan, &Nature::Adversarial, 5, 1).unwrap();
    assert_eq!(
        report.successes,
        5,
        "{}: {:?}",
        task.name(),
        report.first_failure
    );
}

#[test]
fn random_polygons_plan_verify_and_run() {
    let (mut cases, mut orientable, mut blind_orientable, mut shorter) = (0, 0, 0, 0);
    for seed in 0..24u64 {
        let n = 3 + (seed as usize % 8);
        let friction = [0.0, 0.3, 0.6][seed as usize % 3];
        let Some(t) = random_task(n, seed, friction) else {
            continue;
        };
        let task = t;
        cases += 1;
        let sensing = compile(&task, &Options::default());
        let blind = compile(&task, &sensorless());
        if let Some(bytes) = &sensing.table {
            orientable += 1;
            check_table(&task, bytes, sensing.summary.worst_case_steps.unwrap());
        }
        if let Some(bytes) = &blind.table {
            blind_orientable += 1;
            check_table(&task, bytes, blind.summary.worst_case_steps.unwrap());
            // Sensing never makes a plan longer.
            let (s, b) = (
                sensing.summary.worst_case_steps,
                blind.summary.worst_case_steps,
            );
            assert!(s.is_some() && s <= b, "{}: {s:?} > {b:?}", task.name());
            shorter += usize::from(s < b);
        }
    }
    eprintln!("{cases} parts: {orientable} orientable with beams, {blind_orientable} blind, {shorter} shorter with beams");
    assert!(cases >= 20);
    assert!(orientable > cases / 2, "{orientable} of {cases}");
    assert!(blind_orientable > 0);
}

#[test]
fn verify_recomputes_tilts_and_catches_a_foreign_plan() {
    let table = common::table("tray-triangle.toml");
    let plan = Plan::parse(&table).unwrap();
    let own = common::load("tray-triangle.toml");
    assert!(own.verify(&plan).0.ok);
    let other = common::load("tray-trapezoid.toml");
    let (verdict, _) = other.verify(&plan);
    assert!(!verdict.ok);
    assert!(!verdict.problems.is_empty());
}

/// The rectangle: lying or standing in a corner look alike to every tilt,
/// so only a beam makes it orientable (no sensorless plan exists).
#[test]
fn only_sensing_orients_the_rectangle() {
    let task = common::load("tray-rectangle.toml");
    let blind = compile(&*task, &sensorless());
    assert!(!blind.summary.solvable);
    let sensing = compile(&*task, &Options::default());
    assert_eq!(sensing.summary.worst_case_steps, Some(2));
    let trapezoid = common::load("tray-trapezoid.toml");
    let s = compile(&*trapezoid, &Options::default());
    let b = compile(&*trapezoid, &sensorless());
    assert!(s.summary.worst_case_steps < b.summary.worst_case_steps);
}

/// A small run of `gwn validate --physics` on a shipped task.
fn validate(file: &str, settings: Settings) -> Validation {
    let t = common::load(file);
    t.validate(&settings, &mut |_, _, _| {}).unwrap().0
}

/// The rapier2d engine agrees with the tilt model and runs the shipped plan
/// as promised.
#[test]
fn physics_agrees_on_a_small_sample() {
    let v = validate(
        "tray-rectangle.toml",
        Settings {
            cases: 40,
            random_parts: false,
            plan_trials: 5,
            seed: 3,
            ..Settings::default()
        },
    );
    assert_eq!(v.cases, 40);
    // The README's target: 95% of tilts agree.
    assert!(v.agreement >= 0.95, "{:?}", v.disagreements);
    assert!(v.agreement_interval[0] <= v.agreement && v.agreement <= v.agreement_interval[1]);
    assert!(v.mean_predicted >= 1.0);
    assert_eq!(v.plan_success, Some(1.0), "{:?}", v.plan_failures);
}

/// The same on random parts: each plan run plans a fresh orientable
/// polygon, and the engine runs it as promised.
#[test]
fn random_parts_run_as_planned_in_the_engine() {
    let v = validate(
        "tray-triangle.toml",
        Settings {
            cases: 20,
            random_parts: true,
            plan_trials: 10,
            seed: 5,
            ..Settings::default()
        },
    );
    assert!(v.agreement >= 0.95, "{:?}", v.disagreements);
    // Random parts: the model abstains on some drawn tilts, and says so.
    assert!(v.abstained > 0);
    // The README's target: 98% of plan runs as promised.
    assert!(
        v.plan_success.is_some_and(|s| s >= 0.98),
        "{:?} {:?}",
        v.plan_success,
        v.plan_failures
    );
}

/// Plan runs tilt as the rig does: from level, at the servos' speed, each
/// servo on its own. At a hobby servo's speed, with the tilts off by up to
/// 1° in azimuth and 2° in magnitude, the shipped plan runs as promised;
/// servos that crawl (0.3°/s) leave gravity pointing elsewhere for long
/// enough that it does not, so the transit is what the engine ran.
#[test]
fn plan_runs_take_in_the_servo_transit_and_tilt_errors() {
    let settings = Settings {
        cases: 1,
        plan_trials: 10,
        seed: 7,
        tilt_noise_deg: 1.0,
        tilt_magnitude_noise_deg: 2.0,
        servo_deg_per_s: 30.0,
        ..Settings::default()
    };
    let v = validate("tray-triangle.toml", settings);
    assert_eq!(v.plan_success, Some(1.0), "{:?}", v.plan_failures);
    let crawl = Settings {
        tilt_noise_deg: 0.0,
        tilt_magnitude_noise_deg: 0.0,
        servo_deg_per_s: 0.3,
        ..settings
    };
    let v = validate("tray-triangle.toml", crawl);
    assert!(v.plan_success.is_some_and(|s| s < 0.9), "{v:?}");
}
