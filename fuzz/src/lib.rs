//! What the fuzz targets share: a scratch folder for the files a task or a
//! part names, and the task parsers behind their `domain` line.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The SVG file of the seed `squeeze-t-bar.toml`, which names it.
const T_BAR_SVG: &str = include_str!("../../plans/t-bar.svg");

/// A folder of this process's holding `t-bar.svg`, in `$TMPDIR`: never
/// removed (libFuzzer ends the process with exit), so scripts/fuzz points
/// TMPDIR at a folder of its own in /dev/shm, and removes it. (The svg
/// target writes a file per input: some 25 times faster there than on this
/// machine's /tmp.)
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::Builder::new()
            .prefix("gwn-fuzz-")
            .tempdir()
            .expect("a scratch folder")
            .keep();
        std::fs::write(dir.join("t-bar.svg"), T_BAR_SVG).expect("t-bar.svg");
        dir
    })
    .as_path()
}

/// Where a task's file is said to be: relative SVG paths resolve beside it.
pub fn task_path() -> PathBuf {
    scratch().join("task.toml")
}

/// Parses `data`, as UTF-8, after `domain = "<domain>"`, as a task file;
/// every error is fine, a panic is the bug.
pub fn task(domain: &str, data: &[u8]) {
    let Ok(body) = std::str::from_utf8(data) else {
        return;
    };
    // A part may name any file as its SVG: keep to files that end, so that
    // reading one cannot hang or exhaust memory (/dev/zero, /proc/kmsg).
    if ["/dev/", "/proc/", "/sys/"]
        .iter()
        .any(|p| body.contains(p))
    {
        return;
    }
    let text = format!("domain = \"{domain}\"\n{body}");
    if let Ok(task) = gwn_domains::registry::parse(&task_path(), &text) {
        // What every command asks of a parsed task first.
        let _ = task.name();
    }
}
