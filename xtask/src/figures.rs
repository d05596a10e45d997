//! Regenerates the README's measured figures. Each job's output is
//! recorded as docs/figures/GROUP/NAME.json (see [`crate::record`]; `gwn`
//! in a command is the release build), and then the README's figure blocks
//! (`<!-- figures:GROUP -->` … `<!-- /figures -->`) are written from those
//! records by tests/tests/figures.rs, which CI runs to check that every
//! block still matches its records. Timing figures want a quiet machine;
//! the physics ones are seeded and repeat exactly.

mod jobs;

use crate::record;
use crate::run::{self, command, repo, target_dir, Result};
use jobs::{Job, Work, GROUPS};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Records every job of each of `groups` (all by default); `GROUP/NAME`
/// records that one job only.
pub fn run(groups: &[String]) -> Result {
    let groups: Vec<(&str, Option<&str>)> = if groups.is_empty() {
        GROUPS.iter().map(|g| (*g, None)).collect()
    } else {
        groups
            .iter()
            .map(|g| match g.split_once('/') {
                Some((g, name)) => (g, Some(name)),
                None => (g.as_str(), None),
            })
            .collect()
    };
    if let Some((g, _)) = groups.iter().find(|(g, _)| !GROUPS.contains(g)) {
        return Err(format!(
            "figures: no group {g} (groups: {})",
            GROUPS.join(" ")
        ));
    }
    let runner = Runner::new()?;
    for (g, only) in groups {
        let jobs = jobs::of(g)?;
        if let Some(name) = only.filter(|n| !jobs.iter().any(|j| j.name == *n)) {
            return Err(format!("figures: no job {name} in group {g}"));
        }
        for job in jobs.iter().filter(|j| only.is_none_or(|n| j.name == n)) {
            runner.record(job)?;
        }
    }
    say("records written; the README's figure blocks:");
    run::status(
        command(
            "cargo",
            &["test", "-q", "-p", "gwn-tests", "--test", "figures"],
        )
        .env("GWN_BLESS", "1")
        .stdout(to_stderr()),
    )?;
    say("done: review git diff docs/figures README.md");
    Ok(())
}

fn say(what: &str) {
    eprintln!("figures: {what}");
}

/// A child's standard output sent to our errors, as `>&2`.
fn to_stderr() -> Stdio {
    Stdio::from(std::io::stderr())
}

struct Runner {
    /// A copy of the release gwn, so that a rebuild while the figures run
    /// does not change them; beside the original, where `gwn emulate` finds
    /// the firmware and QEMU.
    gwn: PathBuf,
    /// Scratch files (the benchmarks' JSON), removed at the end.
    work: PathBuf,
}

impl Drop for Runner {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.work);
    }
}

impl Runner {
    fn new() -> Result<Runner> {
        run::status(&mut command(
            "cargo",
            &["build", "--release", "-q", "-p", "gwn-cli"],
        ))?;
        let release = target_dir().join("release");
        let gwn = release.join("gwn-figures");
        let tmp = release.join(format!("gwn-figures.{}", std::process::id()));
        let io = |e: std::io::Error| format!("{}: {e}", gwn.display());
        std::fs::copy(release.join("gwn"), &tmp).map_err(io)?;
        std::fs::rename(&tmp, &gwn).map_err(io)?;
        let work = target_dir().join(format!("tmp/figures.{}", std::process::id()));
        std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
        Ok(Runner { gwn, work })
    }

    /// Runs `job` and writes its record.
    fn record(&self, job: &Job) -> Result {
        let (group, name) = (job.group.as_str(), job.name.as_str());
        let dir = repo().join("docs/figures").join(group);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        say(&format!("{group}/{name}: {}", job.shown));
        let start = Instant::now();
        let text = self.output(&job.work)?;
        let result = record::result(job.kind, &text).map_err(|e| format!("{group}/{name}: {e}"))?;
        if record::empty(&result) {
            return Err(format!(
                "{group}/{name}: nothing to record from {:?}",
                job.shown
            ));
        }
        let r = record::record(group, name, &job.shown, &job.tasks.join(" "), result);
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, crate::json::to_string(&r) + "\n")
            .map_err(|e| format!("{}: {e}", path.display()))?;
        say(&format!("{group}/{name}: {} s", start.elapsed().as_secs()));
        Ok(())
    }

    /// What the job's work prints.
    fn output(&self, work: &Work) -> Result<String> {
        match work {
            Work::Gwn(args) => {
                let mut c = Command::new(&self.gwn);
                run::stdout(c.args(args).current_dir(repo()))
            }
            Work::Script(program, args) => run::stdout(&mut command(program, args)),
            Work::Bench(bench) => {
                let file = self.work.join("bench.json");
                run::status(
                    command(
                        "cargo",
                        &["bench", "-q", "-p", "gwn-domains", "--bench", bench],
                    )
                    .env("GWN_BENCH_JSON", &file)
                    .stdout(to_stderr()),
                )?;
                std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))
            }
            Work::Sizes => sizes_of(),
            Work::Vcan => vcan_times(),
            Work::Fuzz => fuzz_all(),
        }
    }
}

/// The firmware builds' and the runtime rlib's sizes, as "KEY VALUE" lines.
fn sizes_of() -> Result<String> {
    for board in ["mps2-an386", "stm32f407"] {
        run::status(command("scripts/firmware", &[board]).stdout(Stdio::null()))?;
    }
    let fw = target_dir().join("firmware");
    let mut out = String::new();
    for board in ["mps2-an386", "stm32f407", "mps2-an386-bench"] {
        let path = fw.join(format!("gwn-{board}.sizes"));
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            // The benchmark firmware is there once scripts/firmware-bench ran.
            Err(_) if board.ends_with("-bench") => continue,
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        for line in text.lines() {
            out.push_str(&format!("{board} {line}\n"));
        }
    }
    let thumb = run::stdout(&mut command("scripts/build-thumb", &[]))?;
    let marker = "code size (text+rodata): ";
    for line in thumb.lines() {
        let Some(at) = line.find(marker) else {
            continue;
        };
        let n = line[at + marker.len()..].strip_suffix(" bytes");
        if let Some(n) = n.filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit())) {
            out.push_str(&format!("runtime-rlib {n}\n"));
        }
    }
    Ok(out)
}

/// Three boots of the VM with its suite, in seconds, after one that builds
/// what it needs.
fn vcan_times() -> Result<String> {
    let mut out = String::new();
    for i in 0..4 {
        let start = Instant::now();
        run::status(command("tests/vcan/run.sh", &[]).stdout(to_stderr()))?;
        if i > 0 {
            out.push_str(&format!("{}\n", start.elapsed().as_secs()));
        }
    }
    Ok(out)
}

/// scripts/fuzz's summary lines ("fuzz: TARGET: clean, ..." or "FAILED").
fn fuzz_all() -> Result<String> {
    let mut summary = String::new();
    let ok = run::tee(&mut command("scripts/fuzz", &["300"]), &mut |l| {
        let verdict = l.strip_prefix("fuzz: ").and_then(|r| r.split_once(": "));
        if verdict.is_some_and(|(_, v)| v.starts_with("clean") || v.starts_with("FAILED")) {
            summary.push_str(l);
            summary.push('\n');
        }
    })?;
    if ok {
        Ok(summary)
    } else {
        Err(format!("scripts/fuzz 300 failed:\n{summary}"))
    }
}
