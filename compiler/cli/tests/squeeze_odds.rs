//! `gwn plan` on squeeze tasks with probabilities: the figures of a
//! `worst` plan, a stochastic objective's plan, and friction refused.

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

fn plan_json(task: &str, extra: &[&str]) -> (serde_json::Value, Vec<u8>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.gwn");
    let a = gwn()
        .args([
            "plan",
            &plan_path(task),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ])
        .args(extra)
        .assert()
        .success();
    let v = serde_json::from_slice(&a.get_output().stdout).unwrap();
    (v, std::fs::read(&out).unwrap())
}

/// The T bar's certain plan (the interval method's, table as shipped)
/// states its figures under the default uniform prior.
#[test]
fn a_worst_plan_states_its_figures() {
    let (v, table) = plan_json("squeeze-t-bar.toml", &[]);
    assert_eq!(v["objective"], "worst");
    assert_eq!(v["method"], "intervals");
    assert_eq!(v["worst_case_steps"], 4);
    let e = v["expected_steps"].as_f64().unwrap();
    let p = v["success_probability"].as_f64().unwrap();
    assert!(
        (e - 4.0).abs() < 1e-12 && (p - 1.0).abs() < 1e-12,
        "{e} {p}"
    );
    assert_eq!(
        v["probability_defaults"],
        serde_json::json!(["orientation: uniform on the circle"])
    );
    let shipped = std::fs::read(plan_path("squeeze-t-bar.gwn")).unwrap();
    assert_eq!(table, shipped);
}

/// `--objective expected` plans by the expectimax, and its table passes
/// the independent check like any other.
#[test]
fn the_expected_objective_plans_a_checked_table() {
    let (v, _) = plan_json("squeeze-triangle.toml", &["--objective", "expected"]);
    assert_eq!(v["objective"], "expected");
    assert_eq!(v["method"], "expectimax");
    assert_eq!(v["checked"], true);
    assert_eq!(v["worst_case_steps"], 3);
    assert!((v["expected_steps"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    assert_eq!(v["depth_bound"], 5);
}

/// With friction the outcome probabilities are not computed: the other
/// objectives exit 1 and say why; `worst` still plans.
#[test]
fn friction_refuses_the_stochastic_objectives() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.gwn");
    let task = plan_path("figures/squeeze-friction-0.2.toml");
    for objective in ["expected", "within:2", "chance:0.9"] {
        let a = gwn()
            .args(["plan", &task, "-o", out.to_str().unwrap()])
            .args(["--objective", objective])
            .assert()
            .code(1);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(
            err.contains("with friction (gripper.friction = 0.2)"),
            "{err}"
        );
        assert!(!out.exists());
    }
    let (v, _) = plan_json("figures/squeeze-friction-0.2.toml", &[]);
    assert_eq!(v["expected_steps"], serde_json::Value::Null);
}
