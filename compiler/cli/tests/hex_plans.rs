//! Every command that reads a plan reads the Intel HEX image `gwn plan
//! --format hex` writes as it reads the table, and says what is wrong with
//! a damaged one (file, line, record).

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

/// `gwn plan TASK --format hex [EXTRA]` into `dir`; the image's path.
fn hex(dir: &Path, task: &str, extra: &[&str]) -> String {
    let out = dir.join("plan.hex");
    gwn()
        .args(["plan", &shipped(task), "--format", "hex", "-o"])
        .arg(&out)
        .args(extra)
        .assert()
        .success();
    out.display().to_string()
}

fn stdout(args: &[&str]) -> String {
    let a = gwn().args(args).assert().success();
    String::from_utf8_lossy(&a.get_output().stdout).into_owned()
}

#[test]
fn commands_read_a_hex_plan_as_its_table() {
    let dir = tempfile::tempdir().unwrap();
    for task in ["cam-dial.toml", "squeeze-sensing.toml"] {
        let h = hex(dir.path(), task, &[]);
        let bin = shipped(&task.replace(".toml", ".gwn"));
        let t = shipped(task);
        for args in [
            vec!["explain", "PLAN"],
            vec!["explain", "PLAN", "--task", &t],
            vec!["verify", "PLAN", &t, "--json"],
            vec!["simulate", "PLAN", &t, "--nature", "every", "--json"],
            vec!["dot", "PLAN", "--task", &t],
        ] {
            let with = |p: &str| -> String {
                let a: Vec<&str> = args
                    .iter()
                    .map(|a| if *a == "PLAN" { p } else { *a })
                    .collect();
                stdout(&a)
            };
            assert_eq!(with(&h), with(&bin), "{task}: {args:?}");
        }
        let a = gwn()
            .args(["emulate", &h, &t, "--host", "--json"])
            .assert()
            .success();
        let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
        assert_eq!(v["successes"], v["runs"], "{task}: {v}");
        assert_eq!(v["exhaustive"], true, "{task}: {v}");
    }
}

/// `gwn emulate` runs mps2-an386: an image for another board's address is
/// refused, naming both addresses and the flag.
#[test]
fn emulate_refuses_a_hex_image_for_another_board() {
    let dir = tempfile::tempdir().unwrap();
    let h = hex(dir.path(), "cam-dial.toml", &["--base", "stm32f407"]);
    let a = gwn()
        .args(["emulate", &h, &shipped("cam-dial.toml"), "--host"])
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains(&h) && err.contains("0x00030000") && err.contains("--base mps2-an386"),
        "{err}"
    );
}

/// Damaged images: each refused with exit 1, the file, the line and what is
/// wrong.
#[test]
fn damaged_hex_images_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(hex(dir.path(), "cam-dial.toml", &[])).unwrap();
    let lines: Vec<&str> = good.lines().filter(|l| !l.is_empty()).collect();
    assert!(lines.len() > 4, "{good}");
    // A digit changed in line 3: its checksum no longer matches.
    let mut flipped: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let l = &mut flipped[2];
    let c = if &l[12..13] == "0" { "1" } else { "0" };
    l.replace_range(12..13, c);
    let cases = [
        ("checksum.hex", flipped.join("\n"), 3, "checksum"),
        (
            "no-eof.hex",
            lines[..lines.len() - 1].join("\n"),
            lines.len() - 1,
            "end-of-file",
        ),
        (
            "gap.hex",
            [&lines[..2], &lines[3..]].concat().join("\n"),
            3,
            "one run of bytes",
        ),
        (
            "after-eof.hex",
            format!("{good}{}\n", lines[1]),
            good.lines().count() + 1,
            "after the end-of-file",
        ),
        (
            "garbage.hex",
            format!("{}\n:zz\n", lines[0]),
            2,
            "record `:zz`",
        ),
    ];
    for (name, text, line, what) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let p = p.display().to_string();
        let a = gwn()
            .args(["verify", &p, &shipped("cam-dial.toml"), "--json"])
            .assert()
            .code(1);
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(
            err.contains(&format!("{p}:{line}:1: Intel HEX: ")),
            "{name}: {err}"
        );
        assert!(err.contains(what), "{name}: {err}");
        let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
        assert_eq!(v["error"]["line"], line, "{name}: {v}");
        assert_eq!(v["error"]["file"].as_str(), Some(p.as_str()), "{name}: {v}");
    }
}
