//! `gwn plan`, `simulate` and `validate --physics` on squeeze tasks with
//! several parts (issue 21): the shipped three-part task, a part and its
//! mirror image, and the refusals.

use assert_cmd::Command;
use std::path::PathBuf;

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn plan_path(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name)
        .display()
        .to_string()
}

/// Writes `text` as a task file in `dir`.
fn task(dir: &tempfile::TempDir, text: &str) -> String {
    let p = dir.path().join("t.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// An L of two bars, asymmetric: its mirror image is another shape.
const L: &str = r#"
domain = "squeeze"
name = "l-or-j"

[part]
name = "L"
vertices = [[0, 0], [40, 0], [40, 8], [8, 8], [8, 25], [0, 25]]
mirror = true

[sensor]
tolerance_mm = 0.5
bins = 16
"#;

#[test]
fn the_shipped_three_parts_plan_names_its_parts_and_notes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.gwn");
    let a = gwn()
        .args(["plan", &plan_path("squeeze-identify-three.toml"), "-o"])
        .arg(&out)
        .arg("--json")
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(
        v["parts"],
        serde_json::json!(["triangle", "rectangle", "quadrilateral"])
    );
    assert_eq!(v["checked"], true);
    assert!(v["worst_case_steps"].as_u64().unwrap() <= 4);
    assert!(v["notes"][0].as_str().unwrap().contains("3 parts"));
    let s = gwn()
        .args(["simulate", out.to_str().unwrap()])
        .arg(plan_path("squeeze-identify-three.toml"))
        .args(["--nature", "random", "--trials", "300"])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&s.get_output().stdout).into_owned();
    assert!(text.contains("300 of 300 runs right"), "{text}");
}

/// A part that may come flipped: the plan tells the L from its mirror
/// image (the J) and `verify` passes it.
#[test]
fn a_part_and_its_mirror_image_are_told_apart() {
    let dir = tempfile::tempdir().unwrap();
    let t = task(&dir, L);
    let out = dir.path().join("p.gwn");
    let a = gwn()
        .args(["plan", &t, "-o"])
        .arg(&out)
        .arg("--json")
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(v["parts"], serde_json::json!(["L", "L-mirror"]));
    gwn()
        .args(["verify", out.to_str().unwrap(), &t])
        .assert()
        .success();
    gwn()
        .args([
            "validate",
            &t,
            "--physics",
            "--cases",
            "20",
            "--plan-trials",
            "10",
        ])
        .assert()
        .success();
}

/// A symmetric part is its own mirror image: no winning strategy (exit
/// 2), said in the part's name.
#[test]
fn a_symmetric_part_with_mirror_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let t = task(
        &dir,
        &L.replace(
            "[[0, 0], [40, 0], [40, 8], [8, 8], [8, 25], [0, 25]]",
            "[[0, 0], [40, 0], [40, 20], [0, 20]]",
        ),
    );
    let a = gwn()
        .args(["plan", &t, "-o"])
        .arg(dir.path().join("p.gwn"))
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("part \"L\" is its own mirror image"), "{err}");
}

/// Friction, a prior and an unknown goal kind with several parts are
/// refused as bad input (exit 1), each naming its key.
#[test]
fn unsupported_keys_with_several_parts_are_named() {
    let dir = tempfile::tempdir().unwrap();
    for (extra, key) in [
        ("\n[gripper]\nfriction = 0.2\n", "gripper.friction"),
        ("\n[goal]\nkind = \"pose\"\n", "goal.kind"),
    ] {
        let t = task(&dir, &format!("{L}{extra}"));
        let a = gwn()
            .args(["plan", &t, "-o"])
            .arg(dir.path().join("p.gwn"))
            .assert()
            .code(1);
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(err.contains(key) && err.contains("t.toml"), "{err}");
    }
    let t = task(
        &dir,
        &L.replace("mirror = true", "mirror = true\nprior = [[0, 90]]"),
    );
    let a = gwn()
        .args(["plan", &t, "-o"])
        .arg(dir.path().join("p.gwn"))
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("part.prior"), "{err}");
}

/// Without the sensor (`--no-sensing`) nothing tells the parts apart: no
/// winning strategy, and the reason says why.
#[test]
fn identification_without_sensing_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = gwn()
        .args(["plan", &plan_path("squeeze-identify-three.toml"), "-o"])
        .arg(dir.path().join("p.gwn"))
        .arg("--no-sensing")
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("--no-sensing") && err.contains("\"triangle\""),
        "{err}"
    );
}

/// Parts within a manufacturing tolerance, identified: planned for each
/// drawing and its tolerance sample, verified on held-out outlines too;
/// a tolerance with a goal that orients is refused, naming the key.
#[test]
fn parts_within_a_tolerance_are_identified() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(plan_path("squeeze-identify-three.toml"))
        .unwrap()
        .replace(
            "name = \"rectangle\"",
            "name = \"rectangle\"\ntolerance_mm = 0.2",
        )
        .replace(
            "name = \"triangle\"",
            "name = \"triangle\"\ntolerance_mm = 0.2",
        );
    let identify = text.replace("kind = \"identify+orientation\"", "kind = \"identify\"");
    let t = task(&dir, &identify);
    let out = dir.path().join("p.gwn");
    let a = gwn()
        .args(["plan", &t, "-o"])
        .arg(&out)
        .arg("--json")
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(v["checked"], true);
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("17 outlines") && notes.contains("16 held-out"),
        "{notes}"
    );
    gwn()
        .args(["verify", out.to_str().unwrap(), &t])
        .assert()
        .success();
    let t = task(&dir, &text);
    let a = gwn()
        .args(["plan", &t, "-o"])
        .arg(dir.path().join("q.gwn"))
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("part.tolerance_mm") && err.contains("\"identify\""),
        "{err}"
    );
}

/// Neither a plan nor a proof that none exists (the exact search passes
/// its limit, the greedy plan gets stuck) is a limit, exit 4, and says so;
/// the campaign found it as exit 1.
#[test]
fn a_task_neither_planned_nor_proven_impossible_is_a_limit() {
    let dir = tempfile::tempdir().unwrap();
    let t =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/cases/squeeze-several-stuck.toml");
    let a = gwn()
        .arg("plan")
        .arg(&t)
        .arg("-o")
        .arg(dir.path().join("p.gwn"))
        .assert()
        .code(4);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("none was proven impossible"), "{err}");
    assert!(!dir.path().join("p.gwn").exists());
}
