//! A command exits 0 only when what it was asked to do happened, and with
//! `--json` every failure is one JSON object on stdout (README, "--json
//! fields"), the human message still on stderr.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn shipped(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name)
        .display()
        .to_string()
}

/// Runs `args`; its exit code, stdout as JSON and stderr.
fn run(args: &[&str]) -> (i32, serde_json::Value, String) {
    let out = gwn().args(args).output().unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: stdout is not one JSON value ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    });
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code().unwrap_or(-1), v, err)
}

/// `args` fails with `code`, one JSON error object on stdout naming
/// `file` (and `line`, if given) and the message on stderr too.
fn json_error(args: &[&str], code: i32, file: Option<&str>, line: Option<u64>) {
    let (exit, v, err) = run(args);
    assert_eq!(exit, code, "{args:?}: {v} {err}");
    let e = &v["error"];
    assert_eq!(e["exit_code"], code, "{args:?}: {v}");
    let message = e["message"].as_str().unwrap_or_else(|| panic!("{v}"));
    // Compared word by word: clap spreads a usage error over lines.
    let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        !message.is_empty() && words(&err).contains(&words(message)),
        "{args:?}: {v} / {err}"
    );
    match file {
        Some(f) => assert_eq!(e["file"].as_str(), Some(f), "{args:?}: {v}"),
        None => assert!(e["file"].is_null(), "{args:?}: {v}"),
    }
    match line {
        Some(l) => assert_eq!(e["line"].as_u64(), Some(l), "{args:?}: {v}"),
        None => assert!(e["line"].is_null(), "{args:?}: {v}"),
    }
    assert!(e.get("column").is_some(), "{v}");
}

#[test]
fn json_errors_for_bad_input_in_every_command_that_takes_json() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "domain = \"finite\"\nname = 3\n").unwrap();
    let bad = bad.to_str().unwrap();
    let missing = dir.path().join("missing.gwn");
    let missing = missing.to_str().unwrap();
    let (plan, task) = (shipped("short-tall.gwn"), shipped("short-tall.toml"));
    let out = dir.path().join("x.gwn");
    let out = out.to_str().unwrap();
    json_error(&["plan", bad, "-o", out, "--json"], 1, Some(bad), Some(2));
    json_error(&["verify", &plan, bad, "--json"], 1, Some(bad), Some(2));
    json_error(
        &["verify", missing, &task, "--json"],
        1,
        Some(missing),
        None,
    );
    json_error(&["simulate", &plan, bad, "--json"], 1, Some(bad), Some(2));
    json_error(
        &["emulate", missing, &task, "--host", "--json"],
        1,
        Some(missing),
        None,
    );
    json_error(
        &["validate", bad, "--physics", "--json"],
        1,
        Some(bad),
        Some(2),
    );
    json_error(
        &["batch", "--random", "1", "--task", bad, "--json"],
        1,
        Some(bad),
        Some(2),
    );
    json_error(&["bench", "--bins", "1", "--json"], 1, None, None);
    json_error(
        &["run", "--can", "vcan-none", missing, "--json"],
        1,
        Some(missing),
        None,
    );
    json_error(
        &["gripper-sim", "--can", "vcan-none", bad, "--json"],
        1,
        Some(bad),
        Some(2),
    );
    // A usage error, and a value clap refuses.
    json_error(&["verify", "--json"], 1, None, None);
    json_error(
        &["simulate", &plan, &task, "--trials", "0", "--json"],
        1,
        None,
        None,
    );
    // A plan for another task: verify's report, with the error in it.
    let (exit, v, _) = run(&["verify", &plan, &shipped("cam-dial.toml"), "--json"]);
    assert_eq!(exit, 3, "{v}");
    assert_eq!(v["ok"], false, "{v}");
    assert_eq!(v["error"]["exit_code"], 3, "{v}");
    // No winning strategy: plan's summary, with the error in it.
    let (exit, v, _) = run(&[
        "plan",
        &shipped("short-tall-noisy.toml"),
        "-o",
        out,
        "--json",
    ]);
    assert_eq!(exit, 2, "{v}");
    assert_eq!(v["solvable"], false, "{v}");
    assert_eq!(v["error"]["exit_code"], 2, "{v}");
    // Success prints the report alone.
    let (exit, v, _) = run(&["verify", &plan, &task, "--json"]);
    assert_eq!(exit, 0, "{v}");
    assert!(v.get("error").is_none(), "{v}");
}

/// A bench whose plan runs fail exits 3, one whose sensor cannot exist 1,
/// one in which no part has a plan 2; each still writes its report.
#[test]
fn bench_fails_when_its_plan_runs_fail() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let code = |args: &[&str], out: &Path| {
        let o = gwn().args(args).arg("--out").arg(out).output().unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (c, err) = code(&["bench", "--bins", "1"], &out);
    assert_eq!(c, Some(1), "{err}");
    assert!(err.contains("--bins 1"), "{err}");
    // The plan's output is a folder: gwn plan fails with exit 1.
    std::fs::create_dir_all(out.join("n10-p0.gwn")).unwrap();
    let (c, err) = code(
        &["bench", "--sizes", "10", "--parts", "1", "--bins", "0"],
        &out,
    );
    assert_eq!(c, Some(3), "{err}");
    assert!(
        err.contains("1 of 1 plan runs failed") && err.contains("n10-p0"),
        "{err}"
    );
    assert!(out.join("bench.json").exists());
    // Friction 10: every orientation is in a friction cone, so no plan.
    let out = dir.path().join("c");
    let args = [
        "bench",
        "--sizes",
        "10",
        "--parts",
        "1",
        "--bins",
        "0",
        "--friction",
        "10",
    ];
    let (c, err) = code(&args, &out);
    assert_eq!(c, Some(2), "{err}");
    assert!(err.contains("none of the 1 tasks was planned"), "{err}");
}

/// 0 of 1 plan runs as promised (a random part, the engine ungoverned)
/// exits 3; --min-plan-success 0 accepts it.
#[test]
fn validate_fails_when_plan_runs_fall_short() {
    let task = shipped("tray-triangle.toml");
    let args = [
        "validate",
        &task,
        "--physics",
        "--cases",
        "1",
        "--plan-trials",
        "1",
        "--no-governor",
        "--random-parts",
        "--seed",
        "1",
        "--json",
    ];
    let (exit, v, err) = run(&args);
    assert_eq!(v["plan_success"], 0.0, "{v}");
    assert_eq!(exit, 3, "{err}");
    assert!(err.contains("0 of 1 plan runs"), "{err}");
    assert_eq!(v["error"]["exit_code"], 3, "{v}");
    let mut relaxed = args.to_vec();
    relaxed.extend(["--min-plan-success", "0"]);
    let (exit, v, err) = run(&relaxed);
    assert_eq!(exit, 0, "{v} {err}");
}

/// A fault asked for that the runs never reach is a failure (exit 1),
/// named; one injected makes its run fail (exit 3) as before.
#[test]
fn emulate_fails_when_the_fault_asked_for_is_never_injected() {
    let (plan, task) = (shipped("short-tall.gwn"), shipped("short-tall.toml"));
    for (fault, what) in [
        (
            "bad-reading=1000",
            "bad-reading=1000 was never injected (the runs made 2 sensings)",
        ),
        ("silent-after=50", "silent-after=50 was never injected"),
    ] {
        let (exit, v, err) = run(&[
            "emulate", &plan, &task, "--host", "--fault", fault, "--json",
        ]);
        assert_eq!(exit, 1, "{fault}: {err}");
        assert!(err.contains(what), "{fault}: {err}");
        assert_eq!(v["successes"], 2, "{v}");
        assert_eq!(v["error"]["exit_code"], 1, "{v}");
    }
    let (exit, v, _) = run(&[
        "emulate",
        &plan,
        &task,
        "--host",
        "--fault",
        "silent-after=1",
        "--json",
    ]);
    assert_eq!(exit, 3, "{v}");
}
