//! Squeeze tasks that random differential testing found unsound, kept as
//! they were found (`tests/soundness/`): each is planned by its first
//! method with no plan rejected (`*-fallback.toml`: by a later method,
//! with the first set aside), verifies, and every exhaustive simulated run
//! ends in the goal the table promises.

mod common;

use common::compile;
use gwn_domains::registry;
use gwn_domains::simulate::Nature;
use gwn_planner::search::Options;
use gwn_runtime::Plan;
use std::path::PathBuf;

fn cases() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("soundness");
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    out.sort();
    out
}

#[test]
fn found_cases_plan_soundly() {
    let cases = cases();
    assert!(cases.len() >= 10, "{} cases", cases.len());
    for path in cases {
        let t = registry::load(&path).unwrap();
        let c = compile(&*t, &Options::default());
        let name = path.display();
        assert!(c.summary.checked, "{name}: not checked");
        let fallback = path.to_string_lossy().ends_with("-fallback.toml");
        assert_eq!(
            c.summary.rejected.is_empty(),
            !fallback,
            "{name}: {:?}",
            c.summary.rejected
        );
        let bytes = c.table.expect("solvable");
        let plan = Plan::parse(&bytes).unwrap();
        let (v, _) = t.verify(&plan);
        assert!(v.ok, "{name}: {:?}", v.problems);
        let r = t.simulate(&plan, &Nature::Every, 50_000, 0).unwrap();
        assert!(r.exhaustive, "{name}: {} runs", r.trials);
        assert_eq!(
            r.successes, r.trials,
            "{name}: {} of {} runs: {:?}",
            r.successes, r.trials, r.first_failure
        );
    }
}
