//! What each group of figures runs: one job per record.

use crate::record::Kind;
use crate::run::Result;
use std::path::Path;

pub const GROUPS: [&str; 14] = [
    "planner",
    "executor",
    "firmware",
    "sizes",
    "squeeze-planning",
    "squeeze-physics",
    "tray-planning",
    "tray-physics",
    "tray-bottom",
    "tray-batch",
    "emulate",
    "vcan",
    "update",
    "fuzz",
];

/// The plans the executor benchmarks run, on the host and on the firmware.
const BENCH_PLANS: [&str; 4] = [
    "plans/short-tall.gwn",
    "plans/cam-dial.gwn",
    "plans/tray-triangle.gwn",
    "plans/squeeze-sensing.gwn",
];

/// One record: docs/figures/GROUP/NAME.json, from `work`, whose command
/// the record shows as `shown`.
pub struct Job {
    pub group: String,
    pub name: String,
    pub kind: Kind,
    pub tasks: Vec<String>,
    pub shown: String,
    pub work: Work,
}

pub enum Work {
    /// The release gwn with these arguments.
    Gwn(Vec<String>),
    /// A script of the repository with its arguments.
    Script(&'static str, Vec<&'static str>),
    /// A criterion bench of gwn-domains that writes `GWN_BENCH_JSON`.
    Bench(&'static str),
    /// The firmware builds' sizes.
    Sizes,
    /// The vcan suite's boot times.
    Vcan,
    /// The fuzzers' clean runs.
    Fuzz,
}

/// The jobs of `group`, in the order they run.
pub fn of(group: &str) -> Result<Vec<Job>> {
    let other = |name: &str, kind, shown: &str, work| Job {
        group: group.into(),
        name: name.into(),
        kind,
        tasks: vec![],
        shown: shown.into(),
        work,
    };
    let script = |name: &str, kind, program: &'static str, args: &[&'static str]| {
        let shown = std::iter::once(program).chain(args.iter().copied());
        let shown = shown.collect::<Vec<_>>().join(" ");
        other(name, kind, &shown, Work::Script(program, args.to_vec()))
    };
    let bench = |name: &str, bench: &'static str| {
        let shown = format!("GWN_BENCH_JSON=FILE cargo bench -p gwn-domains --bench {bench}");
        other(name, Kind::Json, &shown, Work::Bench(bench))
    };
    Ok(match group {
        "planner" => vec![bench("finite", "planner")],
        "executor" => vec![script(
            "x86-64",
            Kind::PerStep,
            "scripts/bench-executor",
            &BENCH_PLANS,
        )],
        "firmware" => vec![script(
            "cortex-m4",
            Kind::PerStep,
            "scripts/firmware-bench",
            &BENCH_PLANS,
        )],
        "sizes" => {
            let shown =
                "scripts/firmware mps2-an386; scripts/firmware stm32f407; scripts/build-thumb";
            vec![other("firmware", Kind::Sizes, shown, Work::Sizes)]
        }
        "squeeze-planning" => squeeze_planning(),
        "squeeze-physics" => squeeze_physics()?,
        "tray-planning" => vec![bench("four-beams", "tray")],
        "tray-bottom" => tray_bottom(),
        "tray-physics" => [tray_tables(), tray_triangle(), tray_shipped()?]
            .into_iter()
            .flatten()
            .collect(),
        "tray-batch" => vec![gwn(
            group,
            "random",
            None,
            "batch --random 100 --seed 1 --json",
        )],
        "emulate" => emulate()?,
        "vcan" => {
            let shown = "tests/vcan/run.sh (once, then three times timed)";
            vec![other("suite", Kind::Seconds, shown, Work::Vcan)]
        }
        "update" => vec![
            script("verifiers", Kind::Lines, "scripts/verifier-choice", &[]),
            script("verify", Kind::Lines, "scripts/verify-bench", &[]),
            script("upload", Kind::Lines, "scripts/upload-times", &[]),
            script("can", Kind::Lines, "scripts/can-upload-times", &[]),
        ],
        "fuzz" => vec![other(
            "clean-runs",
            Kind::Fuzz,
            "scripts/fuzz 300",
            Work::Fuzz,
        )],
        _ => return Err(format!("figures: no group {group}")),
    })
}

/// A job of `gwn ARGS` (words, with `{t}` the task) recording its `--json` report.
fn gwn(group: &str, name: &str, task: Option<&str>, args: &str) -> Job {
    let args: Vec<String> = args
        .split_whitespace()
        .map(|a| a.replace("{t}", task.unwrap_or_default()))
        .collect();
    Job {
        group: group.into(),
        name: name.into(),
        kind: Kind::Json,
        tasks: task.map(String::from).into_iter().collect(),
        shown: format!("gwn {}", args.join(" ")),
        work: Work::Gwn(args),
    }
}

fn squeeze_planning() -> Vec<Job> {
    let g = "squeeze-planning";
    vec![
        gwn(g, "frictionless", None, "bench --parts 7 --out target/bench/squeeze --json"),
        gwn(
            g,
            "friction-0.03",
            None,
            "bench --parts 7 --friction 0.03 --timeout-secs 30 --out target/bench/squeeze-friction --json",
        ),
        gwn(
            g,
            "friction-0.1",
            None,
            "bench --parts 7 --friction 0.1 --timeout-secs 30 --out target/bench/squeeze-friction-0.1 --json",
        ),
        gwn(
            g,
            "csv-outline",
            None,
            "bench --parts 7 --bins 0 --csv-outline --out target/bench/squeeze-csv --json",
        ),
        gwn(
            g,
            "wrist-0.1",
            None,
            "bench --parts 7 --angle-error-deg 0.1 --out target/bench/squeeze-wrist --json",
        ),
        gwn(
            g,
            "wrist-0.1-friction-0.03",
            None,
            "bench --parts 7 --friction 0.03 --angle-error-deg 0.1 --timeout-secs 30 --out target/bench/squeeze-wrist-friction --json",
        ),
        gwn(
            g,
            "wrist-0.1-friction-0.1",
            None,
            "bench --parts 7 --friction 0.1 --angle-error-deg 0.1 --timeout-secs 30 --out target/bench/squeeze-wrist-friction-0.1 --json",
        ),
    ]
}

fn squeeze_physics() -> Result<Vec<Job>> {
    let g = "squeeze-physics";
    let random = "validate {t} --physics --random-parts --cases 1000 --seed 7 --json";
    let mut jobs: Vec<Job> = [
        "plans/squeeze-rectangle.toml",
        "plans/figures/squeeze-friction-0.2.toml",
        "plans/figures/squeeze-friction-0.5.toml",
    ]
    .into_iter()
    .map(|t| gwn(g, &format!("random-{}", stem(t)), Some(t), random))
    .collect();
    let shipped = "validate {t} --physics --cases 100 --plan-trials 50 --seed 7 --json";
    for t in tasks_named("squeeze-")? {
        jobs.push(gwn(g, &stem(&t), Some(&t), shipped));
    }
    // A wrist that errs: plan runs squeeze off each command by up to the
    // task's angle_error_deg.
    let t = "plans/figures/squeeze-wrist-0.25.toml";
    jobs.push(gwn(g, &stem(t), Some(t), shipped));
    Ok(jobs)
}

/// The table over random parts, for each friction and beam layout.
fn tray_tables() -> Vec<Job> {
    let g = "tray-physics";
    let table = "validate {t} --physics --random-parts --cases 500 --plan-trials 200 --seed 7";
    let mut jobs: Vec<Job> = [
        "plans/figures/tray-one-beam-0.toml",
        "plans/tray-triangle.toml",
        "plans/figures/tray-one-beam-0.6.toml",
        "plans/figures/tray-four-beams-0.toml",
        "plans/figures/tray-four-beams-0.3.toml",
        "plans/figures/tray-four-beams-0.6.toml",
    ]
    .into_iter()
    .map(|t| {
        let args = format!("{table} --min-plan-success 0 --json");
        gwn(g, &format!("table-{}", stem(t)), Some(t), &args)
    })
    .collect();
    // The same runs with servos that jump, where the transit costs most.
    let args = format!("{table} --servo-deg-per-s 0 --min-plan-success 0 --json");
    let t = "plans/figures/tray-four-beams-0.3.toml";
    jobs.push(gwn(
        g,
        "table-tray-four-beams-0.3-servos-jump",
        Some(t),
        &args,
    ));
    jobs
}

/// Random parts on a bottom with friction, for each wall friction and
/// beam layout, and the triangle's own plan on a bottom of 0.1.
fn tray_bottom() -> Vec<Job> {
    let g = "tray-bottom";
    let table =
        "validate {t} --physics --random-parts --cases 50 --seed 7 --min-plan-success 0 --json";
    let mut jobs = Vec::new();
    for beams in ["one-beam", "four-beams"] {
        for wall in ["0", "0.3", "0.6"] {
            // At 0.4 few parts can be planned: fewer runs (each run draws
            // up to 100 parts to find one).
            for (bottom, trials) in [("0.2", 25), ("0.4", 10)] {
                let t = format!("plans/figures/tray-{beams}-{wall}-bottom-{bottom}.toml");
                let args = format!("{table} --plan-trials {trials}");
                jobs.push(gwn(g, &stem(&t), Some(&t), &args));
            }
        }
    }
    let t = "plans/figures/tray-triangle-bottom-0.1.toml";
    let shipped =
        "validate {t} --physics --cases 300 --plan-trials 100 --seed 7 --min-plan-success 0 --json";
    jobs.push(gwn(g, &stem(t), Some(t), shipped));
    jobs
}

/// The triangle's table by seed and under each variation of the model.
fn tray_triangle() -> Vec<Job> {
    let g = "tray-physics";
    let t = Some("plans/tray-triangle.toml");
    let base = "validate {t} --physics --json --random-parts --cases 200";
    let seeded = format!("{base} --seed 7 --min-plan-success 0");
    let mut jobs = vec![gwn(g, "seed-7", t, &format!("{seeded} --plan-trials 20"))];
    for seed in ["1001", "1002"] {
        let args = format!("{base} --seed {seed} --plan-trials 20 --min-plan-success 0");
        jobs.push(gwn(g, &format!("seed-{seed}"), t, &args));
    }
    let noise = "--tilt-noise-deg 1 --tilt-magnitude-noise-deg 2";
    for (name, extra) in [
        ("whole-class", "--plan-trials 20 --whole-class".to_string()),
        ("no-governor", "--plan-trials 20 --no-governor".into()),
        ("servos-jump", "--plan-trials 50 --servo-deg-per-s 0".into()),
        ("tilt-errors", format!("--plan-trials 50 {noise}")),
        (
            "slow-servos",
            format!("--plan-trials 50 {noise} --servo-deg-per-s 30"),
        ),
    ] {
        jobs.push(gwn(g, name, t, &format!("{seeded} {extra}")));
    }
    jobs
}

/// Each shipped tray task's own plan.
fn tray_shipped() -> Result<Vec<Job>> {
    let args =
        "validate {t} --physics --cases 300 --plan-trials 100 --seed 7 --min-plan-success 0 --json";
    Ok(tasks_named("tray-")?
        .iter()
        .map(|t| gwn("tray-physics", &stem(t), Some(t), args))
        .collect())
}

/// Each shipped plan (and sensorless `.blind.gwn` plan) on the firmware.
fn emulate() -> Result<Vec<Job>> {
    let mut jobs = Vec::new();
    for t in tasks_named("")? {
        let stem = t.trim_end_matches(".toml");
        for plan in [format!("{stem}.gwn"), format!("{stem}.blind.gwn")] {
            if crate::run::repo().join(&plan).is_file() {
                let args = format!("emulate {plan} {{t}} --json");
                jobs.push(gwn("emulate", &self::stem(&plan), Some(&t), &args));
            }
        }
    }
    Ok(jobs)
}

/// A file name without its folder and its last extension.
fn stem(path: &str) -> String {
    Path::new(path)
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// `plans/PREFIX*.toml`, sorted.
fn tasks_named(prefix: &str) -> Result<Vec<String>> {
    Ok(crate::sizes::shipped_tasks()?
        .into_iter()
        .map(|t| t.to_string_lossy().into_owned())
        .filter(|t| {
            t.strip_prefix("plans/")
                .is_some_and(|n| n.starts_with(prefix))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// Every record in docs/figures has its job here, with the same task
    /// files, and every job has its record: the README's figures are what
    /// these jobs produce.
    #[test]
    fn every_record_has_its_job() {
        let dir = crate::run::repo().join("docs/figures");
        let mut records = BTreeSet::new();
        for g in GROUPS {
            for f in std::fs::read_dir(dir.join(g)).unwrap() {
                let f = f.unwrap().path();
                if f.extension().is_some_and(|e| e == "json") {
                    let r: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
                    let tasks: Vec<String> = serde_json::from_value(r["tasks"].clone()).unwrap();
                    records.insert((g.to_string(), stem(&f.to_string_lossy()), tasks));
                }
            }
        }
        let mut jobs = BTreeSet::new();
        for g in GROUPS {
            for j in of(g).unwrap() {
                assert!(!j.shown.contains("{t}"), "{}", j.shown);
                jobs.insert((g.to_string(), j.name, j.tasks));
            }
        }
        assert_eq!(records, jobs);
    }
}
