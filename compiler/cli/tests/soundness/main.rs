//! The standing differential campaign: random tasks of every domain, over
//! the space users can write (`gen`), each planned, verified, simulated
//! against every choice of nature and, on a sample, run on the controller
//! compiled for the host; they must agree (`check`). Deterministic by
//! seed: task `i` of a domain depends only on the seed, the domain and `i`.
//!
//! `smoke` is the short run CI makes; `campaign` (ignored) is the long one
//! `scripts/soundness` starts, set by environment variables:
//! `GWN_SOUNDNESS_COUNT` (tasks per domain, default 1000),
//! `GWN_SOUNDNESS_SEED` (default 1), `GWN_SOUNDNESS_DOMAIN` (finite,
//! squeeze or tray; default all), `GWN_SOUNDNESS_SECS` (stop starting tasks
//! after this long), `GWN_SOUNDNESS_JOBS` (processes at once, default 2),
//! `GWN_SOUNDNESS_EMULATE` (emulate every K-th task, default 5),
//! `GWN_SOUNDNESS_FRICTION_SENSING` (0: no squeeze task has both friction
//! and a sensor; default 1),
//! `GWN_SOUNDNESS_OUT` (default target/soundness: `failures/` holds each
//! disagreement's task, plan, outputs and commands; `summary.json` the
//! counts).

mod check;
mod gen;
mod several;

use check::{Limits, Verdict};
use rand::SeedableRng;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const DOMAINS: [&str; 3] = ["finite", "squeeze", "tray"];

struct Config {
    seed: u64,
    count: usize,
    domains: Vec<&'static str>,
    jobs: usize,
    budget: Option<Duration>,
    emulate_every: usize,
    /// Squeeze tasks with friction may have a sensor.
    friction_sensing: bool,
    out: PathBuf,
    limits: Limits,
}

#[derive(Default, Clone, serde::Serialize)]
struct Tally {
    tasks: usize,
    planned: usize,
    no_plan: usize,
    limits: usize,
    disagreements: usize,
    /// Planned tasks also run under `emulate --host`.
    emulated: usize,
    /// Planned tasks whose runs did not cover every choice of nature.
    partial: usize,
}

/// Task `i` of `domain`: its seed mixes the campaign's seed, the domain
/// and `i` (splitmix64), so any task is made again on its own.
fn task_seed(seed: u64, domain: &str, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for b in domain.bytes() {
        z = z.rotate_left(8) ^ u64::from(b);
    }
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A task file, and for small finite tasks the optimum an independent
/// value iteration finds (`Some(None)`: no winning strategy).
fn generate(cfg: &Config, domain: &str, seed: u64, title: &str) -> (String, Option<Option<u32>>) {
    let mut rng = gen::Rng8::seed_from_u64(seed);
    match domain {
        "finite" => {
            let task = gen::finite(&mut rng);
            (task.toml(&mut rng, title), task.optimum())
        }
        "squeeze" => (gen::squeeze(&mut rng, title, cfg.friction_sensing), None),
        "tray" => (gen::tray(&mut rng, title), None),
        other => panic!("the campaign has no generator for the {other} domain"),
    }
}

/// Runs the campaign; returns the tallies per domain and one line per
/// disagreement.
fn run(cfg: &Config) -> (BTreeMap<&'static str, Tally>, Vec<String>) {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_gwn"));
    let work = cfg.out.join("work");
    let failures = cfg.out.join("failures");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let start = Instant::now();
    // Domains interleaved, so a time budget covers each alike.
    let total = cfg.count * cfg.domains.len();
    let next = AtomicUsize::new(0);
    let tallies: Mutex<BTreeMap<&str, Tally>> =
        Mutex::new(cfg.domains.iter().map(|d| (*d, Tally::default())).collect());
    let lines = Mutex::new(Vec::new());
    let shown = Mutex::new(Instant::now());
    eprintln!(
        "soundness: seed {}, {} tasks per domain ({}), {} jobs, binary {}",
        cfg.seed,
        cfg.count,
        cfg.domains.join(", "),
        cfg.jobs,
        bin.display()
    );
    std::thread::scope(|s| {
        for _ in 0..cfg.jobs {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= total || cfg.budget.is_some_and(|b| start.elapsed() > b) {
                    break;
                }
                let domain = cfg.domains[k % cfg.domains.len()];
                let i = k / cfg.domains.len();
                let seed = task_seed(cfg.seed, domain, i);
                let id = format!("{domain}-{}-{i}", cfg.seed);
                let dir = work.join(&id);
                std::fs::create_dir_all(&dir).unwrap();
                let (text, optimum) = generate(cfg, domain, seed, &format!("soundness {id}"));
                std::fs::write(dir.join("task.toml"), &text).unwrap();
                let mut log = format!("cd {}\n", dir.display());
                // Emulation on a sample of tasks, chosen by index.
                let emulate = cfg.emulate_every > 0 && i.is_multiple_of(cfg.emulate_every);
                let v = check::check(&bin, &dir, emulate, optimum, &cfg.limits, &mut log);
                let mut t = tallies.lock().unwrap();
                t.get_mut(domain).unwrap().add(&v);
                if let Verdict::Disagree { class, detail } = &v {
                    let kept = check::keep(&dir, &failures, &log, &v);
                    let line = format!("DISAGREE {id}: {class} -- {detail} -> {}", kept.display());
                    eprintln!("{line}");
                    lines.lock().unwrap().push(line);
                } else {
                    let _ = std::fs::remove_dir_all(&dir);
                }
                let mut last = shown.lock().unwrap();
                if last.elapsed() >= Duration::from_secs(10) {
                    *last = Instant::now();
                    progress(&t, start);
                }
            });
        }
    });
    let tallies = tallies.into_inner().unwrap();
    let lines = lines.into_inner().unwrap();
    summary(cfg, start, &tallies, &lines);
    (tallies, lines)
}

impl Tally {
    fn add(&mut self, v: &Verdict) {
        self.tasks += 1;
        match v {
            Verdict::Planned { emulated, partial } => {
                self.planned += 1;
                self.emulated += usize::from(*emulated);
                self.partial += usize::from(*partial);
            }
            Verdict::NoPlan => self.no_plan += 1,
            Verdict::Limit => self.limits += 1,
            Verdict::Disagree { .. } => self.disagreements += 1,
        }
    }
}

/// A line on the tallies so far.
fn progress(t: &BTreeMap<&str, Tally>, start: Instant) {
    let done: Vec<String> = t
        .iter()
        .map(|(d, x)| {
            format!(
                "{d} {} ({} planned, {} disagree)",
                x.tasks, x.planned, x.disagreements
            )
        })
        .collect();
    eprintln!(
        "soundness: {:.0} s: {}",
        start.elapsed().as_secs_f64(),
        done.join("; ")
    );
}

/// The tallies and the disagreements by class, on stderr and in
/// summary.json.
fn summary(cfg: &Config, start: Instant, tallies: &BTreeMap<&str, Tally>, lines: &[String]) {
    eprintln!(
        "soundness: seed {}, {:.0} s\n{:<8} {:>6} {:>7} {:>7} {:>6} {:>9} {:>8} {:>7}",
        cfg.seed,
        start.elapsed().as_secs_f64(),
        "domain",
        "tasks",
        "planned",
        "no-plan",
        "limits",
        "disagree",
        "emulated",
        "partial"
    );
    for (d, t) in tallies {
        eprintln!(
            "{d:<8} {:>6} {:>7} {:>7} {:>6} {:>9} {:>8} {:>7}",
            t.tasks, t.planned, t.no_plan, t.limits, t.disagreements, t.emulated, t.partial
        );
    }
    // Disagreements by class (the words before " -- ").
    let mut classes: BTreeMap<&str, usize> = BTreeMap::new();
    for l in lines {
        let class = l.split_once(": ").map_or("", |x| x.1);
        *classes
            .entry(class.split(" -- ").next().unwrap_or(""))
            .or_default() += 1;
    }
    for (c, n) in &classes {
        eprintln!("{n:>6} x {c}");
    }
    let record = serde_json::json!({
        "classes": classes,
        "seed": cfg.seed,
        "count": cfg.count,
        "seconds": start.elapsed().as_secs_f64(),
        "domains": tallies,
        "disagreements": lines,
    });
    std::fs::create_dir_all(&cfg.out).unwrap();
    std::fs::write(
        cfg.out.join("summary.json"),
        serde_json::to_string_pretty(&record).unwrap(),
    )
    .unwrap();
}

/// The target directory `gwn` was built in (`target/debug/gwn`).
fn target() -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_gwn"));
    bin.ancestors().nth(2).unwrap().to_path_buf()
}

fn env<T: std::str::FromStr>(key: &str, default: T) -> T {
    match std::env::var(key) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{key}={v}: not a number")),
        Err(_) => default,
    }
}

/// The oracle on the paper's Figures 2 and 3 (`plans/short-tall*.toml`):
/// SENSE then ROTATE; no plan once the beam may read 0 on SHORT.
#[test]
fn the_oracle_solves_the_paper_s_examples() {
    let task = |short: Vec<usize>| gen::Finite {
        n: 2,
        initial: vec![0, 1],
        goals: vec![vec![0]],
        actions: vec![vec![Some(vec![1]), Some(vec![0])]],
        sensors: vec![(2, vec![short, vec![0]])],
    };
    assert_eq!(task(vec![1]).optimum(), Some(Some(2)));
    assert_eq!(task(vec![0, 1]).optimum(), Some(None));
}

/// The campaign covers every registered domain: a new one fails here until
/// it has its generator (`generate`) and its name in `DOMAINS`.
#[test]
fn every_registered_domain_is_generated() {
    let mut registered: Vec<&str> = gwn_domains::registry::DOMAINS
        .iter()
        .map(|d| d.name)
        .collect();
    registered.sort_unstable();
    let mut ours = DOMAINS.to_vec();
    ours.sort_unstable();
    assert_eq!(ours, registered);
}

/// Task `i` is made again from the seed alone, and seeds differ by task
/// and domain.
#[test]
fn tasks_repeat_by_seed() {
    let cfg = Config {
        seed: 5,
        count: 0,
        domains: DOMAINS.to_vec(),
        jobs: 1,
        budget: None,
        emulate_every: 0,
        friction_sensing: true,
        out: PathBuf::new(),
        limits: Limits {
            plan_secs: 1.0,
            check_secs: 1.0,
            runs: 1,
        },
    };
    for d in DOMAINS {
        let a = generate(&cfg, d, task_seed(5, d, 7), "t");
        assert_eq!(a, generate(&cfg, d, task_seed(5, d, 7), "t"));
        assert_ne!(a.0, generate(&cfg, d, task_seed(5, d, 8), "t").0);
    }
    assert_ne!(task_seed(5, "tray", 7), task_seed(5, "squeeze", 7));
}

/// The short run CI makes: a fixed seed, a few dozen tasks per domain,
/// about a minute.
#[test]
fn smoke() {
    let cfg = Config {
        seed: 18,
        count: 48,
        domains: DOMAINS.to_vec(),
        jobs: 2,
        budget: Some(Duration::from_secs(120)),
        emulate_every: 4,
        friction_sensing: true,
        out: target().join("soundness/smoke"),
        limits: Limits {
            plan_secs: 20.0,
            check_secs: 60.0,
            runs: 20_000,
        },
    };
    let (tallies, lines) = run(&cfg);
    assert!(
        lines.is_empty(),
        "{} disagreements:\n{}",
        lines.len(),
        lines.join("\n")
    );
    for (d, t) in &tallies {
        assert!(t.planned > 0, "{d}: no task planned: {:?}", t.tasks);
    }
}

/// The long run: `scripts/soundness`.
#[test]
#[ignore]
fn campaign() {
    let domains = match std::env::var("GWN_SOUNDNESS_DOMAIN") {
        Ok(d) if d != "all" => vec![*DOMAINS.iter().find(|x| **x == d).unwrap_or_else(|| {
            panic!("GWN_SOUNDNESS_DOMAIN={d}: expected finite, squeeze, tray or all")
        })],
        _ => DOMAINS.to_vec(),
    };
    let secs: f64 = env("GWN_SOUNDNESS_SECS", 0.0);
    let cfg = Config {
        seed: env("GWN_SOUNDNESS_SEED", 1),
        count: env("GWN_SOUNDNESS_COUNT", 1000),
        domains,
        jobs: env("GWN_SOUNDNESS_JOBS", 2usize).max(1),
        budget: (secs > 0.0).then(|| Duration::from_secs_f64(secs)),
        emulate_every: env("GWN_SOUNDNESS_EMULATE", 5),
        friction_sensing: env("GWN_SOUNDNESS_FRICTION_SENSING", 1) != 0,
        out: std::env::var_os("GWN_SOUNDNESS_OUT")
            .map_or_else(|| target().join("soundness"), PathBuf::from),
        limits: Limits {
            plan_secs: env("GWN_SOUNDNESS_PLAN_SECS", 10.0),
            check_secs: 120.0,
            runs: 100_000,
        },
    };
    let (_, lines) = run(&cfg);
    assert!(
        lines.is_empty(),
        "{} disagreements (above; reproducers under {})",
        lines.len(),
        cfg.out.join("failures").display()
    );
}
