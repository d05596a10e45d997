//! Plans of the shipped tray tasks under each objective: probabilities
//! must not change a worst-case plan, and do shorten tray-expected's.

use super::super::TrayTask;
use crate::task::Task;
use gwn_planner::objective::Objective;
use gwn_planner::search::Options;
use std::path::{Path, PathBuf};

fn plans() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans")
}

fn load(name: &str) -> TrayTask {
    let path = plans().join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let src = crate::source::Source {
        file: &path,
        text: &text,
        limit: 1 << 20,
        deadline: None,
    };
    super::super::parse(&src).unwrap()
}

const SHIPPED: [&str; 5] = [
    "tray-triangle",
    "tray-rectangle",
    "tray-allen-wrench",
    "tray-trapezoid",
    "tray-expected",
];

/// Worst-case plans through the expectimax's compile are the shipped
/// tables byte for byte, and say their figures.
#[test]
fn worst_case_plans_are_the_shipped_tables() {
    for name in SHIPPED {
        let t = load(name);
        for (sensing, suffix) in [(true, ""), (false, ".blind")] {
            let options = Options {
                sensing,
                ..Options::default()
            };
            let c = t.compile(&options, &mut |_| {}).unwrap();
            let shipped = std::fs::read(plans().join(format!("{name}{suffix}.gwn"))).ok();
            assert_eq!(c.table, shipped, "{name}{suffix}");
            assert_eq!(c.summary.objective, "worst");
            if c.table.is_some() {
                let steps = c.summary.expected_steps.unwrap();
                let worst = f64::from(c.summary.worst_case_steps.unwrap());
                assert!(steps <= worst + 1e-9, "{name}{suffix}: {steps} > {worst}");
                let p = c.summary.success_probability.unwrap();
                assert!((p - 1.0).abs() < 1e-9, "{name}{suffix}: certain, not {p}");
                assert!(!c.summary.probability_defaults.is_empty());
            }
        }
    }
}

/// tray-expected's worst-case plan takes 7 steps on every run; the
/// expected objective trades a step at worst for fewer on average.
#[test]
fn the_expected_objective_shortens_tray_expected_on_average() {
    let t = load("tray-expected");
    let run = |objective| {
        let options = Options {
            objective,
            ..Options::default()
        };
        t.compile(&options, &mut |_| {}).unwrap().summary
    };
    let worst = run(Objective::Worst);
    let expected = run(Objective::Expected);
    assert_eq!(worst.worst_case_steps, Some(7));
    assert!((worst.expected_steps.unwrap() - 7.0).abs() < 1e-9);
    assert_eq!(expected.worst_case_steps, Some(8));
    let e = expected.expected_steps.unwrap();
    // 6.451317 before the grazing-slide rule (GRAZE, issue 23).
    assert!((e - 6.568455).abs() < 1e-6, "{e}");
    assert!((expected.success_probability.unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(expected.depth_bound, Some(9));
    assert_eq!(expected.method, "expectimax");
}
