//! `gwn bench`: squeeze planning over many random parts, timed as users
//! run it. Each part (a random star-shaped polygon, seeded) is written as a
//! task file, sensorless and with a sensor, and planned by a separate `gwn
//! plan` process, whose wall time is the figure; every plan is then
//! checked with `gwn verify`. The README's squeeze figures come from this
//! command.

use crate::io::{json, note, outln, Failure, Kind};
use gwn_domains::part::geometry::random_polygon;
use gwn_domains::part::Part;
use gwn_domains::source::TaskError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// Vertex counts of the random parts.
    #[arg(long, value_delimiter = ',', default_values_t = [10, 100, 1000, 3000, 10000])]
    sizes: Vec<usize>,
    /// Random parts per size.
    #[arg(long, default_value_t = 5, value_parser = crate::io::count(10_000))]
    parts: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Bins of the finger-separation sensor (tolerance 1 mm; 0: sensorless
    /// only).
    #[arg(long, default_value_t = 16)]
    bins: u8,
    /// Jaw friction of every task.
    #[arg(long, default_value_t = 0.0)]
    friction: f64,
    /// The wrist's error of every task, degrees (`[gripper]
    /// angle_error_deg`; 0: an exact wrist, the default).
    #[arg(long, default_value_t = 0.0, value_name = "DEG")]
    angle_error_deg: f64,
    /// Write each part's outline as NAME.csv beside its task (`[part]
    /// outline`), not as the task's `vertices`: the faster read.
    #[arg(long)]
    csv_outline: bool,
    /// A plan that takes longer is stopped and counted as timed out.
    #[arg(long, default_value_t = 60.0)]
    timeout_secs: f64,
    /// Where the task files, plans and bench.json go.
    #[arg(long, default_value = "target/bench/squeeze")]
    out: PathBuf,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

/// One `gwn plan` run.
#[derive(Serialize, Clone)]
struct Run {
    task: String,
    vertices: usize,
    hull: usize,
    sensing: bool,
    wall_ms: f64,
    timed_out: bool,
    /// `gwn plan` stopped at a limit (exit 4: e.g. a plan larger than
    /// the board's region).
    limited: bool,
    steps: Option<u64>,
    plan_ms: Option<f64>,
    method: Option<String>,
    proven_shortest: Option<bool>,
    verified: Option<bool>,
}

/// Figures over the parts of one size and mode.
#[derive(Serialize)]
struct Row {
    vertices: usize,
    sensing: bool,
    parts: usize,
    median_wall_ms: f64,
    worst_wall_ms: f64,
    median_steps: Option<f64>,
    worst_steps: Option<u64>,
    proven_shortest: usize,
    verified: usize,
    timed_out: usize,
    limited: usize,
}

#[derive(Serialize)]
struct BenchReport {
    seed: u64,
    bins: u8,
    friction: f64,
    angle_error_deg: f64,
    csv_outline: bool,
    rows: Vec<Row>,
    runs: Vec<Run>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// A valid random part of `n` vertices (draws again when one is not).
fn part(n: usize, rng: &mut ChaCha8Rng) -> Result<Part, Failure> {
    for _ in 0..100 {
        let points = random_polygon(n, 40.0, rng);
        let made = Part::new(points, None, None, |m| TaskError {
            file: "bench".into(),
            line: 0,
            column: 0,
            message: m,
        });
        if let Ok(p) = made {
            return Ok(p);
        }
    }
    Err(Failure::input(format!(
        "no valid random {n}-gon in 100 draws"
    )))
}

/// The task file of part `p`; with `csv`, the name of the outline file
/// beside it, which [`outline_csv`] writes.
fn task_text(name: &str, p: &Part, a: &Args, bins: Option<u8>) -> String {
    let mut s = format!("domain = \"squeeze\"\nname = \"{name}\"\n\n[part]\n");
    if a.csv_outline {
        let _ = writeln!(s, "outline = \"{name}.csv\"");
    } else {
        s.push_str("vertices = [");
        for (i, v) in p.vertices.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            let _ = write!(s, "{sep}[{:?}, {:?}]", v.x, v.y);
        }
        s.push_str("]\n");
    }
    let _ = write!(s, "\n[gripper]\nfriction = {:?}\n", a.friction);
    if a.angle_error_deg > 0.0 {
        let _ = writeln!(s, "angle_error_deg = {:?}", a.angle_error_deg);
    }
    if let Some(b) = bins {
        let _ = write!(
            s,
            "\n[sensor]\ntolerance_mm = 1.0\nbins = {b}\ncounts_per_mm = 1000\n"
        );
    }
    s.push_str("\n[goal]\nkind = \"orientation\"\n");
    s
}

/// Part `p`'s outline as CSV (`x,y` a line, mm), for `[part] outline`.
fn outline_csv(p: &Part) -> String {
    let mut s = String::new();
    for v in &p.vertices {
        let _ = writeln!(s, "{:?},{:?}", v.x, v.y);
    }
    s
}

/// How a `gwn` process ended.
#[derive(Clone, Copy, PartialEq)]
enum End {
    Exit(i32),
    TimedOut,
    /// Killed by a signal (a crash).
    Signal,
}

/// Runs `gwn ARGS`, killed after `limit`; its wall time, end and stdout.
fn gwn(args: &[&Path], limit: Duration) -> Result<(f64, End, Vec<u8>), Failure> {
    let exe = std::env::current_exe().map_err(|e| Failure::input(format!("gwn itself: {e}")))?;
    let start = Instant::now();
    let mut child = Command::new(exe)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| Failure::input(format!("cannot run gwn: {e}")))?;
    let status = loop {
        if let Some(s) = child
            .try_wait()
            .map_err(|e| Failure::input(format!("gwn: {e}")))?
        {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_micros(200));
    };
    let wall = start.elapsed().as_secs_f64() * 1e3;
    let out = child
        .wait_with_output()
        .map(|o| o.stdout)
        .unwrap_or_default();
    let end = match status {
        None => End::TimedOut,
        Some(s) => s.code().map_or(End::Signal, End::Exit),
    };
    Ok((wall, end, out))
}

pub fn run(a: Args) -> Result<(), Failure> {
    prepare(&a)?;
    let modes: Vec<Option<u8>> = if a.bins > 0 {
        vec![None, Some(a.bins)]
    } else {
        vec![None]
    };
    let total = a.sizes.len() * a.parts * modes.len();
    let runs = plan_all(&a, &modes, total)?;
    let report = BenchReport {
        seed: a.seed,
        bins: a.bins,
        friction: a.friction,
        angle_error_deg: a.angle_error_deg,
        csv_outline: a.csv_outline,
        rows: rows(&a, &modes, &runs.runs),
        runs: runs.runs,
    };
    let file = a.out.join("bench.json");
    let text = serde_json::to_string_pretty(&report).map_err(|e| Failure::input(e.to_string()))?;
    std::fs::write(&file, text).map_err(|e| Failure::input(format!("{}: {e}", file.display())))?;
    if a.json {
        json(&report)?;
    } else {
        print(&a, &report)?;
    }
    outcome(&runs.failed, runs.planned, total)
}

/// Checks the arguments and makes the output folder (in this order, as
/// the messages always came).
fn prepare(a: &Args) -> Result<(), Failure> {
    if a.parts == 0 || a.sizes.is_empty() {
        return Err(Failure::input(
            "--parts and --sizes must not be empty".into(),
        ));
    }
    if let Some(n) = a.sizes.iter().find(|n| **n < 3 || **n > 1_000_000) {
        return Err(Failure::input(format!(
            "--sizes {n}: a part has 3 to 1,000,000 vertices"
        )));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure::input(format!("{}: {e}", a.out.display())))?;
    if !(a.timeout_secs > 0.0 && a.timeout_secs <= 86_400.0) {
        return Err(Failure::input(format!(
            "--timeout-secs {}: use more than 0, at most 86400",
            a.timeout_secs
        )));
    }
    if !(0.0..=10.0).contains(&a.friction) {
        return Err(Failure::input(format!(
            "--friction {}: use 0 to 10",
            a.friction
        )));
    }
    if !(0.0..=1.0).contains(&a.angle_error_deg) {
        return Err(Failure::input(format!(
            "--angle-error-deg {}: use 0 to 1 (gripper.angle_error_deg's range)",
            a.angle_error_deg
        )));
    }
    if a.bins == 1 {
        return Err(Failure::input(
            "--bins 1: a sensor has 2 to 255 bins (0: sensorless only)".into(),
        ));
    }
    Ok(())
}

/// Every run, the runs that measured nothing (each task and why), and the
/// number of plans made.
#[derive(Default)]
struct Runs {
    runs: Vec<Run>,
    failed: Vec<String>,
    planned: usize,
}

/// Plans and verifies each part of each size in each mode.
fn plan_all(a: &Args, modes: &[Option<u8>], total: usize) -> Result<Runs, Failure> {
    let mut runs = Runs::default();
    for &n in &a.sizes {
        let mut rng =
            ChaCha8Rng::seed_from_u64(a.seed.wrapping_mul(1_000_003).wrapping_add(n as u64));
        for k in 0..a.parts {
            let p = part(n, &mut rng)?;
            for bins in modes {
                let name = match bins {
                    None => format!("n{n}-p{k}"),
                    Some(b) => format!("n{n}-p{k}-b{b}"),
                };
                plan_one(a, (n, name), &p, *bins, total, &mut runs)?;
            }
        }
    }
    Ok(runs)
}

/// Writes the task `name` (a part of `n` vertices), plans it with `gwn
/// plan` and verifies the plan with `gwn verify`; the run goes into `runs`,
/// the `total`'s.
fn plan_one(
    a: &Args,
    (n, name): (usize, String),
    p: &Part,
    bins: Option<u8>,
    total: usize,
    runs: &mut Runs,
) -> Result<(), Failure> {
    let limit = Duration::from_secs_f64(a.timeout_secs.max(0.001));
    let task = a.out.join(format!("{name}.toml"));
    let plan = a.out.join(format!("{name}.gwn"));
    std::fs::write(&task, task_text(&name, p, a, bins))
        .map_err(|e| Failure::input(format!("{}: {e}", task.display())))?;
    if a.csv_outline {
        let csv = a.out.join(format!("{name}.csv"));
        std::fs::write(&csv, outline_csv(p))
            .map_err(|e| Failure::input(format!("{}: {e}", csv.display())))?;
    }
    let _ = std::fs::remove_file(&plan);
    note!(
        "gwn bench: [{}/{total}] planning {name}",
        runs.runs.len() + 1
    );
    let args = [
        Path::new("plan"),
        &task,
        Path::new("-o"),
        &plan,
        Path::new("--json"),
    ];
    let (wall, end, out) = gwn(&args, limit)?;
    let summary: Option<serde_json::Value> = serde_json::from_slice(&out).ok();
    let field = |k: &str| summary.as_ref().map(|s| s[k].clone());
    let verified = if end == End::Exit(0) {
        let (_, v, _) = gwn(&[Path::new("verify"), &plan, &task], limit)?;
        Some(v == End::Exit(0))
    } else {
        None
    };
    // No winning strategy, a timeout and a limit are results; the rest are
    // failures.
    let limited = end == End::Exit(i32::from(Kind::Limit.code()));
    match (end, verified) {
        (End::Exit(0), Some(true)) => runs.planned += 1,
        (End::Exit(0), _) => runs
            .failed
            .push(format!("{name}: its plan fails gwn verify")),
        (End::TimedOut, _) => {}
        (End::Exit(_), _) if limited => {}
        (End::Exit(c), _) if c == i32::from(Kind::NoStrategy.code()) => {}
        (End::Exit(c), _) => runs.failed.push(format!("{name}: gwn plan exited {c}")),
        (End::Signal, _) => runs.failed.push(format!("{name}: gwn plan was killed")),
    }
    runs.runs.push(Run {
        task: name,
        vertices: n,
        hull: p.hull.len(),
        sensing: bins.is_some(),
        wall_ms: wall,
        timed_out: end == End::TimedOut,
        limited,
        steps: field("worst_case_steps").and_then(|v| v.as_u64()),
        plan_ms: field("plan_ms").and_then(|v| v.as_f64()),
        method: field("method").and_then(|v| v.as_str().map(String::from)),
        proven_shortest: field("proven_shortest").and_then(|v| v.as_bool()),
        verified,
    });
    Ok(())
}

/// The figures of each size and mode.
fn rows(a: &Args, modes: &[Option<u8>], runs: &[Run]) -> Vec<Row> {
    let mut rows = Vec::new();
    for &n in &a.sizes {
        for bins in modes {
            let these: Vec<&Run> = runs
                .iter()
                .filter(|r| r.vertices == n && r.sensing == bins.is_some())
                .collect();
            let walls: Vec<f64> = these.iter().map(|r| r.wall_ms).collect();
            let steps: Vec<u64> = these.iter().filter_map(|r| r.steps).collect();
            rows.push(Row {
                vertices: n,
                sensing: bins.is_some(),
                parts: these.len(),
                median_wall_ms: median(walls.clone()).unwrap_or(0.0),
                worst_wall_ms: walls.iter().copied().fold(0.0, f64::max),
                median_steps: median(steps.iter().map(|s| *s as f64).collect()),
                worst_steps: steps.iter().copied().max(),
                proven_shortest: these
                    .iter()
                    .filter(|r| r.proven_shortest == Some(true))
                    .count(),
                verified: these.iter().filter(|r| r.verified == Some(true)).count(),
                timed_out: these.iter().filter(|r| r.timed_out).count(),
                limited: these.iter().filter(|r| r.limited).count(),
            });
        }
    }
    rows
}

/// The report as a table on stdout.
fn print(a: &Args, report: &BenchReport) -> Result<(), Failure> {
    outln!("vertices  sensing  parts  median ms  worst ms  steps (median/worst)  proven  verified  timed out")?;
    for r in &report.rows {
        outln!(
            "{:>8}  {:>7}  {:>5}  {:>9.1}  {:>8.1}  {:>20}  {:>6}  {:>8}  {:>9}",
            r.vertices,
            if r.sensing {
                format!("{} bins", a.bins)
            } else {
                "none".into()
            },
            r.parts,
            r.median_wall_ms,
            r.worst_wall_ms,
            format!(
                "{}/{}",
                r.median_steps.map_or("-".into(), |m| format!("{m}")),
                r.worst_steps.map_or("-".into(), |m| m.to_string())
            ),
            r.proven_shortest,
            r.verified,
            r.timed_out
        )?;
    }
    outln!(
        "(each figure the whole gwn plan process; tasks, plans and bench.json in {})",
        a.out.display()
    )
}

/// Exit 3 when a plan run failed, 2 when no part was planned at all.
fn outcome(failed: &[String], planned: usize, total: usize) -> Result<(), Failure> {
    if let Some(first) = failed.first() {
        return Err(Failure::failed(format!(
            "{} of {total} plan runs failed (the first, {first}; its task is beside bench.json)",
            failed.len()
        )));
    }
    if planned == 0 {
        return Err(Failure::no_strategy(format!(
            "none of the {total} tasks was planned: no winning strategy, or timed out"
        )));
    }
    Ok(())
}
