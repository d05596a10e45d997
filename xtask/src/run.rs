//! Running the project's commands: from the repository root, with one
//! target directory, their output shown as it comes.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

pub type Result<T = ()> = std::result::Result<T, String>;

/// The repository root (this crate's parent).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from(".."), Path::to_path_buf)
}

/// The target directory every step shares: `CARGO_TARGET_DIR`, else the
/// repository's `target/`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| repo().join("target"), PathBuf::from)
}

/// Exports the target directory so that the scripts and cargo runs below
/// share it, and works from the repository root.
pub fn setup_env() {
    let target = target_dir();
    // Edition 2021: set_var is safe; nothing else runs yet.
    std::env::set_var("CARGO_TARGET_DIR", &target);
    if let Err(e) = std::env::set_current_dir(repo()) {
        eprintln!("xtask: cannot enter {}: {e}", repo().display());
    }
}

/// `program args...` as a command, run from the repository root.
pub fn command(program: &str, args: &[&str]) -> Command {
    let mut c = Command::new(program);
    c.args(args).current_dir(repo());
    c
}

/// How a command is shown in messages.
pub fn shown(c: &Command) -> String {
    std::iter::once(c.get_program())
        .chain(c.get_args())
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs `c` with its output shown; an error unless it exits 0.
pub fn status(c: &mut Command) -> Result {
    let s = c.status().map_err(|e| format!("{}: {e}", shown(c)))?;
    if s.success() {
        Ok(())
    } else {
        Err(format!("{} failed ({s})", shown(c)))
    }
}

/// Runs `c` and returns its standard output (its errors are shown); an
/// error unless it exits 0.
pub fn stdout(c: &mut Command) -> Result<String> {
    let out = c
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("{}: {e}", shown(c)))?;
    if !out.status.success() {
        return Err(format!("{} failed ({})", shown(c), out.status));
    }
    String::from_utf8(out.stdout).map_err(|e| format!("{}: output is not UTF-8: {e}", shown(c)))
}

/// Runs `c` with its standard output and errors merged and shown line by
/// line, carriage returns removed, each line also passed to `seen`. True
/// when it exits 0.
pub fn tee(c: &mut Command, seen: &mut dyn FnMut(&str)) -> Result<bool> {
    let (reader, writer) = std::io::pipe().map_err(|e| format!("a pipe: {e}"))?;
    let writer2 = writer.try_clone().map_err(|e| format!("a pipe: {e}"))?;
    let mut child = c
        .stdout(writer)
        .stderr(writer2)
        .spawn()
        .map_err(|e| format!("{}: {e}", shown(c)))?;
    // The command object still holds the pipe's write ends: drop them, so
    // that the read below ends when the child does.
    c.stdout(Stdio::inherit()).stderr(Stdio::inherit());
    for line in BufReader::new(reader).split(b'\n') {
        let line = line.map_err(|e| format!("{}: {e}", shown(c)))?;
        let line = String::from_utf8_lossy(&line).replace('\r', "");
        println!("{line}");
        seen(&line);
    }
    let s = child.wait().map_err(|e| format!("{}: {e}", shown(c)))?;
    Ok(s.success())
}
