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

/// Runs `args` (with a minute's guard) and expects exit 4 naming the flag.
fn limited_within(args: &[&str], needle: &str) {
    let a = gwn()
        .args(args)
        .timeout(std::time::Duration::from_secs(60))
        .assert()
        .code(4);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains(needle), "{args:?}: {err}");
}

/// The input limit bounds what is read, not what a file's size says: a
/// device or a pipe that never ends is refused after the limit is read.
#[test]
fn endless_inputs_stop_at_the_input_limit() {
    let shipped = |f: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../plans")
            .join(f)
            .display()
            .to_string()
    };
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("x.gwn");
    let o = o.to_str().unwrap();
    fn with<'a>(args: &[&'a str]) -> Vec<&'a str> {
        [args, &["--max-input-mib", "1"][..]].concat()
    }
    limited_within(&with(&["plan", "/dev/zero", "-o", o]), "--max-input-mib");
    let (plan, task) = (shipped("short-tall.gwn"), shipped("short-tall.toml"));
    limited_within(&with(&["verify", "/dev/zero", &task]), "--max-input-mib");
    limited_within(&with(&["explain", "/dev/zero"]), "--max-input-mib");
    for command in ["simulate", "emulate"] {
        let mut args = vec![command, &plan, &task, "--nature", "script:/dev/zero"];
        if command == "emulate" {
            args.push("--host");
        }
        limited_within(&with(&args), "--max-input-mib");
    }
    // An SVG the task names.
    let svg_task = dir.path().join("svg.toml");
    std::fs::write(
        &svg_task,
        "domain = \"squeeze\"\nname = \"p\"\n[part]\nsvg = \"/dev/zero\"\n",
    )
    .unwrap();
    limited_within(
        &with(&["plan", svg_task.to_str().unwrap(), "-o", o]),
        "--max-input-mib",
    );
    // A FIFO fed for ever.
    let fifo = dir.path().join("task.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let feed = fifo.clone();
    let feeder = std::thread::spawn(move || {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new().write(true).open(feed).unwrap();
        let line = b"# a comment that never ends\n".repeat(1000);
        // Until the reader stops reading and closes the pipe.
        while f.write_all(&line).is_ok() {}
    });
    limited_within(
        &with(&["plan", fifo.to_str().unwrap(), "-o", o]),
        "--max-input-mib",
    );
    feeder.join().unwrap();
    assert!(!Path::new(o).exists());
}

/// A regular polygon of `n` vertices, radius 50 mm, as a squeeze task.
fn regular(n: usize) -> String {
    let v: Vec<String> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            format!("[{:?}, {:?}]", 50.0 * a.cos(), 50.0 * a.sin())
        })
        .collect();
    format!(
        "domain = \"squeeze\"\nname = \"round\"\n[part]\nvertices = [{}]\n",
        v.join(", ")
    )
}

/// A comb of `teeth` teeth (four vertices each) on a spine: many vertices
/// share an `x`, which made the old duplicate check quadratic.
fn comb(teeth: usize) -> String {
    let mut v = Vec::new();
    for i in 0..teeth {
        let y = 2 * i;
        v.extend([(1, y), (10, y), (10, y + 1), (1, y + 1)]);
    }
    v.extend([(1, 2 * teeth), (0, 2 * teeth), (0, 0)]);
    let v: Vec<String> = v.iter().map(|(x, y)| format!("[{x}, {y}]")).collect();
    format!(
        "domain = \"squeeze\"\nname = \"comb\"\n[part]\nvertices = [{}]\n",
        v.join(", ")
    )
}

/// Large parts are checked in O(n log n), and --time-limit covers reading
/// and checking them: each ends within seconds, planned or stopped by the
/// limit while the part is read.
#[test]
fn large_parts_are_checked_within_the_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.gwn");
    let o = out.to_str().unwrap();
    for (name, text) in [("comb", comb(25_000)), ("round", regular(65_536))] {
        let task = dir.path().join(format!("{name}.toml"));
        std::fs::write(&task, text).unwrap();
        let t = task.to_str().unwrap();
        let start = std::time::Instant::now();
        let a = gwn()
            .args(["plan", t, "-o", o, "--time-limit", "3"])
            .timeout(std::time::Duration::from_secs(60))
            .assert();
        let code = a.get_output().status.code();
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        let secs = start.elapsed().as_secs_f64();
        assert!(
            code == Some(0) || (code == Some(4) && err.contains("--time-limit")),
            "{name}: {code:?} {err}"
        );
        assert!(secs < 10.0, "{name}: {secs:.1} s with --time-limit 3");
        // The limit is honoured while the part is read and checked.
        let a = gwn()
            .args(["plan", t, "-o", o, "--time-limit", "0.05"])
            .timeout(std::time::Duration::from_secs(60))
            .assert()
            .code(4);
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(
            err.contains("was reached while") && err.contains("--time-limit"),
            "{name}: {err}"
        );
    }
}

/// A frictionless regular 100,000-gon plans as a regular 65,536-gon does:
/// its vertices are not dropped as collinear.
#[test]
fn a_fine_regular_polygon_plans() {
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("round.toml");
    std::fs::write(&task, regular(100_000)).unwrap();
    let out = dir.path().join("x.gwn");
    gwn()
        .args(["plan", task.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .timeout(std::time::Duration::from_secs(120))
        .assert()
        .success();
}
