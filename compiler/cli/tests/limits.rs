//! Resource limits: a plan that would take too long or too much memory,
//! or a file too large to read, ends with exit 4 and names the flag that
//! raises the limit.

use assert_cmd::Command;
use std::path::Path;

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

/// A finite task of `n` states whose search runs for minutes: three
/// scrambling actions and two noisy sensors, one goal state.
fn big_task(path: &Path, n: usize) {
    let mut x: u64 = 1;
    let mut next = |m: usize| {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 33) as usize % m
    };
    let states: Vec<String> = (0..n).map(|i| format!("\"S{i}\"")).collect();
    let mut text = format!(
        "domain = \"finite\"\nname = \"big\"\n[finite]\nstates = [{s}]\ninitial = [{s}]\ngoals = [[\"S0\"]]\n",
        s = states.join(", ")
    );
    for a in 0..3 {
        let effect: Vec<String> = (0..n)
            .map(|i| format!("S{i} = [\"S{}\"]", next(n)))
            .collect();
        text += &format!(
            "[[finite.action]]\nname = \"A{a}\"\neffect = {{ {} }}\n",
            effect.join(", ")
        );
    }
    for s in 0..2 {
        let c: Vec<String> = (0..n)
            .map(|i| format!("S{i} = [\"{}\"]", next(2)))
            .collect();
        text += &format!(
            "[[finite.sensor]]\nname = \"D{s}\"\nreadings = [\"0\", \"1\"]\nconsistent = {{ {} }}\n",
            c.join(", ")
        );
    }
    std::fs::write(path, text).unwrap();
}

fn limited(args: &[&str], needle: &str) {
    let a = gwn().args(args).assert().code(4);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn limits_end_a_plan_with_exit_4() {
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("big.toml");
    big_task(&task, 3000);
    let t = task.to_str().unwrap();
    let out = dir.path().join("big.gwn");
    let o = out.to_str().unwrap();
    limited(&["plan", t, "-o", o, "--time-limit", "1"], "--time-limit");
    limited(
        &["plan", t, "-o", o, "--memory-limit", "1"],
        "--memory-limit",
    );
    limited(&["plan", t, "-o", o, "--max-nodes", "100"], "--max-nodes");
    limited(
        &["plan", t, "-o", o, "--max-input-mib", "0"],
        "--max-input-mib",
    );
    assert!(!out.exists(), "nothing is written when a limit is reached");
    // An SVG the task names, too.
    let svg = dir.path().join("part.svg");
    std::fs::write(
        &svg,
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><polygon points=\"0,0 30,0 0,20\"/>{}</svg>",
            " ".repeat(2 << 20)
        ),
    )
    .unwrap();
    let task = dir.path().join("svg.toml");
    std::fs::write(
        &task,
        "domain = \"squeeze\"\nname = \"p\"\n[part]\nsvg = \"part.svg\"\n",
    )
    .unwrap();
    let t = task.to_str().unwrap();
    limited(
        &["plan", t, "-o", o, "--max-input-mib", "1"],
        "--max-input-mib",
    );
    gwn().args(["plan", t, "-o", o]).assert().success();
}
