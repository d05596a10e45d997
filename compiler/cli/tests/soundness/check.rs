//! One task through `gwn plan`, `verify`, `simulate --nature every` and
//! (on a sample) `emulate --host --nature every`, each a bounded child
//! process, and the rule that says whether they agree.

use serde_json::Value;
use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How one task ended.
#[derive(Debug)]
pub enum Verdict {
    /// A plan that every check accepted.
    Planned { emulated: bool, partial: bool },
    /// Exit 2: no winning strategy.
    NoPlan,
    /// Exit 4: a resource limit.
    Limit,
    /// The commands disagree: a short class, and what was seen.
    Disagree { class: String, detail: String },
}

/// What a child process did.
pub struct Run {
    pub line: String,
    /// `None`: killed at its deadline, or ended by a signal.
    pub code: Option<i32>,
    pub timed_out: bool,
    pub stdout: String,
    pub stderr: String,
}

pub struct Limits {
    /// `gwn plan --time-limit`.
    pub plan_secs: f64,
    /// Any other command's wall time.
    pub check_secs: f64,
    /// Runs of `simulate` and `emulate`, at most.
    pub runs: usize,
}

/// Runs `gwn ARGS` in `dir`, its output in `dir/STEP.stdout|stderr`,
/// killed after `secs`.
fn gwn(bin: &Path, dir: &Path, step: &str, args: &[&str], secs: f64) -> Run {
    let line = format!("gwn {}", args.join(" "));
    let out = File::create(dir.join(format!("{step}.stdout"))).unwrap();
    let err = File::create(dir.join(format!("{step}.stderr"))).unwrap();
    let mut child = Command::new(bin)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap_or_else(|e| panic!("starting {}: {e}", bin.display()));
    let start = Instant::now();
    let mut nap = Duration::from_millis(1);
    let (status, timed_out) = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break (Some(s), false);
        }
        if start.elapsed().as_secs_f64() > secs {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(nap);
        nap = (nap * 2).min(Duration::from_millis(20));
    };
    let read =
        |ext: &str| std::fs::read_to_string(dir.join(format!("{step}.{ext}"))).unwrap_or_default();
    Run {
        line,
        code: status.and_then(|s| s.code()),
        timed_out,
        stdout: read("stdout"),
        stderr: read("stderr"),
    }
}

fn disagree(class: &str, r: &Run, why: String) -> Verdict {
    let status = match (r.timed_out, r.code) {
        (true, _) => "killed at its deadline".to_string(),
        (false, Some(c)) => format!("exit {c}"),
        (false, None) => "ended by a signal".to_string(),
    };
    let said = r
        .stderr
        .lines()
        .chain(r.stdout.lines())
        .find(|l| !l.trim().is_empty());
    Verdict::Disagree {
        class: class.into(),
        detail: format!(
            "`{}`: {status}; {why}; {}",
            r.line,
            said.unwrap_or("(no output)")
        ),
    }
}

/// A message's words without its numbers: a class of disagreement.
fn kind(message: &str) -> String {
    let words: String = message
        .chars()
        .take_while(|c| *c != '{')
        .filter(|c| !c.is_ascii_digit())
        .take(70)
        .collect();
    words.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn json(r: &Run) -> Option<Value> {
    serde_json::from_str(&r.stdout).ok()
}

fn num(v: &Value, key: &str) -> Option<u64> {
    v.get(key).and_then(Value::as_u64)
}

/// Runs a `gwn` step, logging the command and its exit.
type Step<'a> = dyn FnMut(&str, &[&str], f64) -> Run + 'a;

/// Runs the checks on `dir/task.toml`; every command and its exit is
/// logged in `log` (the reproducer's `commands.txt`). `optimum`: the
/// fewest worst-case steps, where known (`Some(None)`: no plan exists).
pub fn check(
    bin: &Path,
    dir: &Path,
    emulate: bool,
    optimum: Option<Option<u32>>,
    lim: &Limits,
    log: &mut String,
) -> Verdict {
    let mut step = |name: &str, args: &[&str], secs: f64| {
        let r = gwn(bin, dir, name, args, secs);
        let _ = writeln!(
            log,
            "{}  # exit {:?}{}",
            r.line,
            r.code,
            if r.timed_out { ", killed" } else { "" }
        );
        r
    };
    match steps(&mut step, dir, emulate, optimum, lim) {
        Ok(v) | Err(v) => v,
    }
}

/// The checks in order; `Err` ends them early with the verdict.
fn steps(
    step: &mut Step<'_>,
    dir: &Path,
    emulate: bool,
    optimum: Option<Option<u32>>,
    lim: &Limits,
) -> Result<Verdict, Verdict> {
    let w = plan(step, dir, optimum, lim)?;
    verify(step, lim, w)?;
    let (sj, partial) = simulate(step, lim, w)?;
    if !emulate {
        return Ok(Verdict::Planned {
            emulated: false,
            partial,
        });
    }
    emulate_host(step, lim, w, &sj, partial)
}

/// `gwn plan`, against the oracle and its own exit; the worst case.
fn plan(
    step: &mut Step<'_>,
    dir: &Path,
    optimum: Option<Option<u32>>,
    lim: &Limits,
) -> Result<u64, Verdict> {
    let t = format!("{}", lim.plan_secs);
    let plan = step(
        "plan",
        &[
            "plan",
            "task.toml",
            "-o",
            "plan.gwn",
            "--json",
            "--time-limit",
            &t,
            "--memory-limit",
            "2048",
        ],
        // The limit covers the whole command: room for start-up and writing.
        2.0 * lim.plan_secs + 10.0,
    );
    let summary = json(&plan);
    let steps = summary.as_ref().and_then(|s| num(s, "worst_case_steps"));
    let written = dir.join("plan.gwn").exists();
    against_oracle(&plan, summary.as_ref(), steps, optimum)?;
    plan_exit(&plan, summary.as_ref(), written, lim)?;
    let (Some(w), true) = (steps, written) else {
        return Err(disagree(
            "plan: exit 0 without steps or table",
            &plan,
            "expected worst_case_steps and plan.gwn".into(),
        ));
    };
    Ok(w)
}

/// The plan's worst case against the oracle's optimum, where known.
fn against_oracle(
    plan: &Run,
    summary: Option<&Value>,
    steps: Option<u64>,
    optimum: Option<Option<u32>>,
) -> Result<(), Verdict> {
    match (plan.code, optimum.map(|o| o.map(u64::from))) {
        (Some(2), Some(Some(k))) => {
            return Err(disagree(
                "plan: no strategy, but the oracle finds one",
                plan,
                format!("{k} steps suffice"),
            ))
        }
        (Some(0), Some(None)) => {
            return Err(disagree(
                "plan: a plan where the oracle finds none",
                plan,
                format!("{steps:?} steps claimed"),
            ))
        }
        (Some(0), Some(Some(k)))
            if steps.is_some_and(|w| {
                w < k || (w > k && summary.is_some_and(|s| s["proven_shortest"] == true))
            }) =>
        {
            return Err(disagree(
                "plan: worst case differs from the oracle's optimum",
                plan,
                format!("plan {steps:?}, optimum {k}"),
            ))
        }
        _ => {}
    }
    Ok(())
}

/// What the plan's exit says: go on (0), or the verdict.
fn plan_exit(
    plan: &Run,
    summary: Option<&Value>,
    written: bool,
    lim: &Limits,
) -> Result<(), Verdict> {
    match plan.code {
        Some(0) => {}
        Some(2) if summary.and_then(|s| s["solvable"].as_bool()) == Some(false) && !written => {
            return Err(Verdict::NoPlan)
        }
        Some(2) => {
            return Err(disagree(
                "plan: exit 2 but solvable or a table written",
                plan,
                "expected solvable false and no table".into(),
            ))
        }
        Some(4) => return Err(Verdict::Limit),
        _ if plan.timed_out => {
            return Err(disagree(
                "plan: past its --time-limit",
                plan,
                format!("killed after {:.0} s", 2.0 * lim.plan_secs + 10.0),
            ))
        }
        Some(c) => {
            let said = plan.stderr.lines().next().unwrap_or("");
            let said = said
                .trim_start_matches("gwn: ")
                .trim_start_matches("task.toml: ");
            return Err(disagree(
                &format!("plan: exit {c}: {}", kind(said)),
                plan,
                "a valid task".into(),
            ));
        }
        None => return Err(disagree("plan: crashed", plan, "no exit code".into())),
    }
    Ok(())
}

/// `gwn verify`: the plan passes, at the depth `gwn plan` gave (`w`).
fn verify(step: &mut Step<'_>, lim: &Limits, w: u64) -> Result<(), Verdict> {
    let secs = lim.check_secs;
    let v = step(
        "verify",
        &["verify", "plan.gwn", "task.toml", "--json"],
        secs,
    );
    let vj = json(&v);
    match (&v.code, &vj) {
        (Some(0), Some(j)) if j["ok"] == true => {
            let (depth, worst) = (num(j, "stated_depth"), num(j, "worst_case_steps"));
            if depth != Some(w) || worst.is_none_or(|x| x > w) {
                return Err(disagree(
                    "verify: depth differs from plan's worst case",
                    &v,
                    format!("plan says {w}, verify stated {depth:?}, worst {worst:?}"),
                ));
            }
        }
        (Some(3), Some(j)) => {
            let first = j["problems"]
                .get(0)
                .and_then(Value::as_str)
                .unwrap_or("?")
                .to_string();
            // Name the class by the problem's words, not its numbers.
            let kind: String = first
                .chars()
                .filter(|c| !c.is_ascii_digit())
                .take(60)
                .collect();
            return Err(disagree(&format!("verify rejects: {kind}"), &v, first));
        }
        _ => {
            return Err(disagree(
                "verify: no verdict",
                &v,
                "expected exit 0 or 3 with JSON".into(),
            ))
        }
    }
    Ok(())
}

/// `gwn simulate --nature every`: its report, and whether it was partial.
fn simulate(step: &mut Step<'_>, lim: &Limits, w: u64) -> Result<(Value, bool), Verdict> {
    let runs = lim.runs.to_string();
    let s = step(
        "simulate",
        &[
            "simulate",
            "plan.gwn",
            "task.toml",
            "--nature",
            "every",
            "--trials",
            &runs,
            "--json",
        ],
        lim.check_secs,
    );
    let Some(sj) = json(&s) else {
        return Err(disagree("simulate: no report", &s, "expected JSON".into()));
    };
    let failed = sj["first_failure"].as_str().unwrap_or("").to_string();
    if s.code != Some(0)
        || num(&sj, "successes") != num(&sj, "trials")
        || num(&sj, "faults") != Some(0)
        || num(&sj, "wrong_goal") != Some(0)
    {
        let kind = if num(&sj, "wrong_goal").is_some_and(|x| x > 0) {
            "wrong goal"
        } else {
            "fault"
        };
        return Err(disagree(
            &format!("simulate every: runs fail ({kind})"),
            &s,
            format!(
                "{} of {} runs succeeded; {failed}",
                sj["successes"], sj["trials"]
            ),
        ));
    }
    // A goal that names a part or a calibration names the true one.
    for what in ["identification", "calibration"] {
        let a = &sj[what];
        if a.is_object() && num(a, "right") != num(a, "runs") {
            return Err(disagree(
                &format!("simulate every: wrong {what}"),
                &s,
                format!("{} of {} runs right", a["right"], a["runs"]),
            ));
        }
    }
    if num(&sj, "max_steps").is_none_or(|x| x > w) {
        return Err(disagree(
            "simulate every: longer than the worst case",
            &s,
            format!("max_steps {} > {w}", sj["max_steps"]),
        ));
    }
    let partial = sj["exhaustive"] != true;
    Ok((sj, partial))
}

/// Runs of `emulate --host` at most.
const EMULATED_RUNS: usize = 2_000;

/// `gwn emulate --host --nature every`, which must cover the same runs as
/// simulate's (`sj`, `partial`).
fn emulate_host(
    step: &mut Step<'_>,
    lim: &Limits,
    w: u64,
    sj: &Value,
    partial: bool,
) -> Result<Verdict, Verdict> {
    // The emulated link takes about 5 ms a run (a round trip a step): a
    // sample of a large plan's runs, not all of them.
    let runs = lim.runs.min(EMULATED_RUNS).to_string();
    let e = step(
        "emulate",
        &[
            "emulate",
            "plan.gwn",
            "task.toml",
            "--host",
            "--nature",
            "every",
            "--runs",
            &runs,
            "--json",
        ],
        lim.check_secs,
    );
    let Some(ej) = json(&e) else {
        return Err(disagree(
            "emulate --host: no report",
            &e,
            "expected JSON".into(),
        ));
    };
    if e.code != Some(0)
        || !ej["refused"].is_null()
        || num(&ej, "successes") != num(&ej, "runs")
        || ej["faults"].as_object().is_some_and(|f| !f.is_empty())
    {
        let failed = ej["first_failure"].as_str().unwrap_or("").to_string();
        return Err(disagree(
            "emulate --host: runs fail or refused",
            &e,
            format!(
                "{} of {} runs succeeded, refused {}, faults {}; {failed}",
                ej["successes"], ej["runs"], ej["refused"], ej["faults"]
            ),
        ));
    }
    if num(&ej, "max_steps").is_none_or(|x| x > w) {
        return Err(disagree(
            "emulate --host: longer than the worst case",
            &e,
            format!("max_steps {} > {w}", ej["max_steps"]),
        ));
    }
    // Both cover every combination of nature's choices: the same runs.
    if ej["exhaustive"] == true
        && !partial
        && (ej["runs"] != sj["trials"] || ej["max_steps"] != sj["max_steps"])
    {
        return Err(disagree(
            "emulate and simulate cover different runs",
            &e,
            format!(
                "emulate {} runs, max {}; simulate {} runs, max {}",
                ej["runs"], ej["max_steps"], sj["trials"], sj["max_steps"]
            ),
        ));
    }
    Ok(Verdict::Planned {
        emulated: true,
        partial: partial || ej["exhaustive"] != true,
    })
}

/// Keeps a disagreement's folder (task, plan, every command's output and
/// `commands.txt`) under `failures`, returning where.
pub fn keep(dir: &Path, failures: &Path, log: &str, v: &Verdict) -> PathBuf {
    let to = failures.join(dir.file_name().unwrap());
    let _ = std::fs::remove_dir_all(&to);
    std::fs::create_dir_all(failures).unwrap();
    if let Verdict::Disagree { class, detail } = v {
        // The commands run again from where the folder is kept.
        let log = log.split_once('\n').map_or("", |x| x.1);
        let text = format!("# {class}\n# {detail}\ncd {}\n{log}", to.display());
        std::fs::write(dir.join("commands.txt"), text).unwrap();
    }
    std::fs::rename(dir, &to).unwrap();
    to
}
