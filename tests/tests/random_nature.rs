//! `gwn simulate --nature random` draws nature from the task's
//! probabilities: over enough runs, the 95% intervals it reports hold the
//! exact figures `verify` computes from the table, for plans of every
//! objective on the shipped tasks.

mod common;

use gwn_domains::simulate::Nature;
use gwn_planner::objective::Objective;
use gwn_planner::search::Options;
use gwn_runtime::Plan;

fn check(task: &str, objective: Objective) {
    let t = common::load(task);
    let options = Options {
        objective,
        ..Options::default()
    };
    let table = common::compile(&*t, &options)
        .table
        .unwrap_or_else(|| panic!("{task} {objective}: no plan"));
    let plan = Plan::parse(&table).unwrap();
    let v = t.verify(&plan).0;
    assert!(v.ok, "{task} {objective}: {:?}", v.problems);
    let (p, e) = (v.success_probability.unwrap(), v.expected_steps.unwrap());
    let r = t.simulate(&plan, &Nature::Random, 20_000, 1).unwrap();
    let [p0, p1] = r.success_interval.unwrap();
    let [m0, m1] = r.mean_steps_interval.unwrap();
    assert!(
        p0 <= p && p <= p1,
        "{task} {objective}: success {p} outside [{p0}, {p1}]"
    );
    assert!(
        m0 <= e && e <= m1 || (m1 - m0 < 1e-12 && (e - r.mean_steps).abs() < 1e-9),
        "{task} {objective}: expected steps {e} outside [{m0}, {m1}]"
    );
}

#[test]
fn random_runs_agree_with_the_exact_figures() {
    check("short-tall.toml", Objective::Worst);
    check("cam-dial.toml", Objective::Worst);
    check("cam-dial.toml", Objective::Expected);
    check("short-tall-noisy.toml", Objective::Chance(0.97));
    check("short-tall-noisy.toml", Objective::Within(2));
    check("tray-trapezoid.toml", Objective::Worst);
    check("tray-expected.toml", Objective::Expected);
    check("squeeze-triangle.toml", Objective::Worst);
    check("squeeze-sensing.toml", Objective::Expected);
}
