//! Planning time for each objective against `worst` on the same tasks
//! (the paper's section 7): the shipped finite and tray tasks, random
//! generated tasks, and the identification tasks of 64 to 1,024 states.
//! Prints the median and worst `plan_ms` (the whole compile: the
//! worst-case search, then the expectimax, encoding and figures) over
//! several runs, and the ratio of medians; a search stopped by the time
//! limit prints `limit`.
//!
//! `cargo bench -p gwn-domains --bench objectives`

use gwn_domains::finite::generate::{identify, task, Shape};
use gwn_domains::task::Task;
use gwn_planner::limits::Deadline;
use gwn_planner::objective::Objective;
use gwn_planner::search::Options;
use std::time::Instant;

/// Seconds a plan may take here.
const LIMIT_SECS: f64 = 30.0;

/// Median and worst `plan_ms` of `runs` plans, or `None` past the limit
/// (or without a plan where one was expected).
fn time(t: &dyn Task, objective: Objective, runs: usize) -> Option<(f64, f64)> {
    let mut ms = Vec::new();
    for _ in 0..runs {
        let options = Options {
            objective,
            time_limit: Some(Deadline::after(Instant::now(), LIMIT_SECS)),
            ..Options::default()
        };
        ms.push(t.compile(&options, &mut |_| {}).ok()?.summary.plan_ms);
    }
    ms.sort_by(f64::total_cmp);
    Some((ms[ms.len() / 2], ms[ms.len() - 1]))
}

fn shipped(name: &str) -> Box<dyn Task> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans");
    gwn_domains::registry::load(&dir.join(name)).expect("a shipped task")
}

fn main() {
    let mut tasks: Vec<(String, Box<dyn Task>)> = Vec::new();
    for name in [
        "short-tall.toml",
        "cam-dial.toml",
        "tray-triangle.toml",
        "tray-rectangle.toml",
    ] {
        tasks.push((name.trim_end_matches(".toml").into(), shipped(name)));
    }
    for states in [16, 64] {
        let shape = Shape {
            states,
            actions: 3,
            sensors: 2,
            nondeterminism: 0.1,
            noise: 0.05,
        };
        tasks.push((format!("random-{states}"), Box::new(task(shape, 1))));
    }
    for bits in [6, 8, 10] {
        tasks.push((format!("identify-{}", 1 << bits), Box::new(identify(bits))));
    }
    let objectives = [
        Objective::Expected,
        Objective::Within(2),
        Objective::Chance(0.9),
    ];
    println!("task            worst_ms (worst)   objective    median_ms (worst)   x worst");
    for (name, t) in &tasks {
        let runs = 5;
        let Some((w, ww)) = time(&**t, Objective::Worst, runs) else {
            println!("{name:<15} limit");
            continue;
        };
        for o in objectives {
            let cell = match time(&**t, o, runs) {
                Some((m, mw)) => format!("{m:>9.2} ({mw:>8.2})   {:>7.1}", m / w.max(1e-3)),
                None => "    limit".into(),
            };
            println!(
                "{name:<15} {w:>8.2} ({ww:>8.2})   {:<12} {cell}",
                o.to_string()
            );
        }
    }
}
