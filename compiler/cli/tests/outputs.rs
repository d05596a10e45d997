//! Where `gwn` writes: `-o -`, devices, links, never over an input; usage
//! errors; closed or full stdout and stderr.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name)
}

/// A copy of a shipped file in `dir`.
fn copy(dir: &Path, name: &str) -> PathBuf {
    let to = dir.join(name);
    std::fs::copy(shipped(name), &to).unwrap();
    to
}

fn stderr(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stderr).into_owned()
}

#[test]
fn usage_errors_exit_1_and_help_exits_0() {
    let a = gwn().assert().code(1);
    assert!(stderr(&a).contains("Usage"), "{}", stderr(&a));
    gwn()
        .args(["plan", shipped("short-tall.toml").to_str().unwrap()])
        .assert()
        .code(1);
    gwn()
        .args(["plan", "t.toml", "-o", "x", "--max-nodes", "12x"])
        .assert()
        .code(1);
    gwn().arg("--help").assert().code(0);
    gwn().arg("--version").assert().code(0);
}

#[test]
fn an_input_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let task = copy(dir.path(), "short-tall.toml");
    let plan = copy(dir.path(), "short-tall.gwn");
    let before = std::fs::read(&task).unwrap();
    let t = task.to_str().unwrap();
    let a = gwn().args(["plan", t, "-o", t]).assert().code(1);
    assert!(
        stderr(&a).contains("refusing to overwrite"),
        "{}",
        stderr(&a)
    );
    // Through a link to it, too.
    let link = dir.path().join("link.toml");
    std::os::unix::fs::symlink(&task, &link).unwrap();
    gwn()
        .args(["plan", link.to_str().unwrap(), "-o", t])
        .assert()
        .code(1);
    assert_eq!(std::fs::read(&task).unwrap(), before);
    let p = plan.to_str().unwrap();
    let plan_before = std::fs::read(&plan).unwrap();
    gwn().args(["dot", p, "-o", p]).assert().code(1);
    gwn()
        .args(["dot", p, "--task", t, "-o", t])
        .assert()
        .code(1);
    assert_eq!(std::fs::read(&plan).unwrap(), plan_before);
    assert_eq!(std::fs::read(&task).unwrap(), before);
}

#[test]
fn dash_is_stdout_and_the_summary_moves_to_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("st.gwn");
    let t = shipped("short-tall.toml");
    let t = t.to_str().unwrap();
    gwn()
        .args(["plan", t, "-o", file.to_str().unwrap()])
        .assert()
        .success();
    let a = gwn().args(["plan", t, "-o", "-"]).assert().success();
    assert_eq!(a.get_output().stdout, std::fs::read(&file).unwrap());
    assert!(stderr(&a).contains("worst case 2 steps"), "{}", stderr(&a));
    gwn()
        .args(["plan", t, "-o", "-", "--json"])
        .assert()
        .code(1);
}

#[test]
fn a_pipe_and_links_are_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let t = shipped("short-tall.toml");
    let t = t.to_str().unwrap();
    let fifo = dir.path().join("fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    gwn()
        .args(["plan", t, "-o", fifo.to_str().unwrap()])
        .assert()
        .success();
    let got = reader.join().unwrap();
    assert_eq!(got, std::fs::read(shipped("short-tall.gwn")).unwrap());
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());

    // A link to a file keeps the link; a dangling one creates its target.
    for (target, existing) in [("old.gwn", true), ("new.gwn", false)] {
        let target = dir.path().join(target);
        if existing {
            std::fs::write(&target, b"old").unwrap();
        }
        let link = dir.path().join(format!("link-{existing}"));
        std::os::unix::fs::symlink(&target, &link).unwrap();
        gwn()
            .args(["plan", t, "-o", link.to_str().unwrap()])
            .assert()
            .success();
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(
            std::fs::read(&target).unwrap(),
            std::fs::read(shipped("short-tall.gwn")).unwrap()
        );
    }
}

#[test]
fn closed_or_full_outputs_end_without_a_panic() {
    let plan = shipped("tray-allen-wrench.gwn");
    let task = shipped("tray-allen-wrench.toml");
    let args = [
        "explain",
        plan.to_str().unwrap(),
        "--task",
        task.to_str().unwrap(),
    ];
    // A reader that has gone: quiet, exit 1.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(args)
        .stdout(writer)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A full disk: exit 1 with the reason.
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(args)
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("No space left"));
    // An error with stderr full: still exit 1.
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(["explain", "no-such.gwn"])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}
