//! Command lines a careless user may give: each refused with exit 1 and a
//! message that names the file and the value.

use assert_cmd::Command;
use std::path::PathBuf;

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

/// Runs `args`, expects exit 1 and `needle` in stderr.
fn refused(args: &[&str], needle: &str) {
    let a = gwn().args(args).assert().code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn zero_and_huge_counts() {
    let (plan, task) = (shipped("short-tall.gwn"), shipped("short-tall.toml"));
    refused(&["simulate", &plan, &task, "--trials", "0"], "--trials");
    refused(&["validate", &task, "--physics", "--cases", "0"], "--cases");
    refused(&["batch", "--random", "0"], "--random");
    refused(
        &["batch", "--random", "3689348814741910324"],
        "3689348814741910324",
    );
    refused(&["emulate", &plan, &task, "--runs", "0"], "--runs");
    refused(&["bench", "--parts", "0"], "--parts");
    refused(&["bench", "--timeout-secs", "inf"], "--timeout-secs");
}

#[test]
fn a_plan_with_another_task() {
    let sq = shipped("squeeze-triangle.toml");
    let tray = shipped("tray-rectangle.gwn");
    refused(&["explain", &tray, "--task", &sq], "is a squeeze task");
    refused(&["dot", &tray, "--task", &sq], "is a squeeze task");
    refused(&["simulate", &tray, &sq], "is a squeeze task");
    // Same domain, another task: the plan does not verify against it.
    refused(
        &["explain", &tray, "--task", &shipped("tray-triangle.toml")],
        "is not a plan for",
    );
    refused(
        &[
            "explain",
            &shipped("short-tall.gwn"),
            "--task",
            &shipped("cam-dial.toml"),
        ],
        "is not a plan for",
    );
}

#[test]
fn scripts_that_do_not_fit_the_run() {
    let (plan, task) = (shipped("short-tall.gwn"), shipped("short-tall.toml"));
    refused(
        &["simulate", &plan, &task, "--nature", "script:"],
        "names no file",
    );
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("nature.txt");
    std::fs::write(&script, "state TALL\nreading 0\noutcome SHORT\nreading 1\n").unwrap();
    let arg = format!("script:{}", script.display());
    refused(
        &["simulate", &plan, &task, "--nature", &arg],
        "nature.txt:4:",
    );
}
