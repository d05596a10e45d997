//! Tray tasks with several parts and configurable beams (issue 21),
//! through the command line: the shipped J/L wrench and beam design, a
//! part that is its own mirror image refused with exit 2, and bad
//! task-file keys pointing at their line.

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

/// `gwn plan TEXT` for a task file written to a temporary folder: exit
/// code, stdout and stderr.
fn plan_text(text: &str, args: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("t.toml");
    std::fs::write(&task, text).unwrap();
    let table = dir.path().join("t.gwn");
    let out = gwn()
        .args([
            "plan",
            task.to_str().unwrap(),
            "-o",
            table.to_str().unwrap(),
        ])
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const TRAY: &str = r#"
[tray]
width_mm = 300
height_mm = 240
wall_friction = 0.3
[[tray.beam]]
wall = "south"
distance_mm = [22, 26]
"#;

#[test]
fn the_beam_design_plan_names_its_place_and_parts() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("t.gwn");
    let out = gwn()
        .args(["plan", &shipped("tray-beam-design.toml"), "--json", "-o"])
        .arg(&table)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["parts"], serde_json::json!(["L", "L-mirror"]));
    assert_eq!(
        json["notes"],
        serde_json::json!(["beam 0 (south) is placed at 22 to 26 mm before the first tilt"])
    );
}

#[test]
fn simulating_the_jl_wrench_reports_every_part_named_right() {
    let out = gwn()
        .args([
            "simulate",
            &shipped("tray-jl-wrench.gwn"),
            &shipped("tray-jl-wrench.toml"),
            "--nature",
            "random",
            "--trials",
            "200",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("identification (the part the goal names): 200 of 200 runs right"),
        "{text}"
    );
}

#[test]
fn a_part_that_is_its_own_mirror_image_cannot_be_identified() {
    let text = format!(
        "domain = \"tray\"\nname = \"bar\"\n[part]\nname = \"bar\"\nmirror = true\nvertices = [[0,0],[40,0],[40,10],[0,10]]\n{TRAY}[goal]\nkind = \"identify\"\n"
    );
    let (code, _, err) = plan_text(&text, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no winning strategy"), "{err}");
    assert!(err.contains("\"bar\" is its own mirror image"), "{err}");
}

#[test]
fn identify_needs_several_parts_and_places_need_configurable() {
    let one = format!(
        "domain = \"tray\"\nname = \"one\"\n[part]\nvertices = [[0,0],[40,0],[0,10]]\n{TRAY}[goal]\nkind = \"identify+pose\"\n"
    );
    let (code, _, err) = plan_text(&one, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("t.toml:14:"), "{err}");
    assert!(err.contains("needs several parts"), "{err}");
    let places = format!(
        "domain = \"tray\"\nname = \"one\"\n[part]\nvertices = [[0,0],[40,0],[0,10]]\n{}",
        TRAY.replace(
            "distance_mm = [22, 26]",
            "positions_mm = [[10, 14], [22, 26]]"
        )
    );
    let (code, _, err) = plan_text(&places, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("t.toml:12:") && err.contains("configurable"),
        "{err}"
    );
    let twice = places.replace(
        "positions_mm = [[10, 14], [22, 26]]",
        "positions_mm = [[10, 14], [10, 14]]\nconfigurable = \"any\"",
    );
    let (code, _, err) = plan_text(&twice, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("listed twice"), "{err}");
}
