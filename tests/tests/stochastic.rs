//! Stochastic plans (table version 2) through the host's checks: `verify`
//! and `simulate` count hopeful ends and give-ups apart from failures, and
//! `explain` prints the promise.

mod common;

use gwn_domains::render::{self, Labels};
use gwn_domains::simulate::Nature;
use gwn_runtime::table::{Node, Objective, Parts, Promise, Sections};
use gwn_runtime::{DomainKind, Plan, Sensor};

/// Short-tall's BEAM, then: reading 0 (TALL) to node `tall`, reading 1
/// (SHORT) to node `short`; node 1 gives up, node 2 hopes for SHORT. The
/// promise states `success` and the hopeful leaf's probability `leaf`.
fn table(tall: u16, short: u16, success: f64, leaf: f64) -> Vec<u8> {
    let nodes: Vec<u8> = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::GiveUp,
        Node::Hopeful { goal: 0, leaf: 0 },
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let edges: Vec<u8> = [tall, short].iter().flat_map(|e| e.to_le_bytes()).collect();
    let sensor = Sensor::Finite {
        index: 0,
        readings: 2,
    }
    .encode();
    let promise = Promise {
        objective: Objective::Chance { at_least: 0.5 },
        success,
        expected_steps: 1.0,
    };
    let mut section = vec![0; Promise::encoded_len(1)];
    promise.encode_into(&[leaf], &mut section).unwrap();
    common::write(&Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: Sections {
            sensors: &sensor,
            nodes: &nodes,
            edges: &edges,
            promise: &section,
            ..Default::default()
        },
    })
}

#[test]
fn verify_counts_hopeful_ends_and_give_ups_apart() {
    let task = common::load("short-tall.toml");
    // SHORT hopes for SHORT (right), TALL gives up: success 1/2, and the
    // leaf's goal holds for certain.
    let right = table(1, 2, 0.5, 1.0);
    let v = task.verify(&Plan::parse(&right).unwrap()).0;
    assert!(v.ok, "{:?}", v.problems);
    assert_eq!((v.hopeful, v.hopeful_right, v.gave_up), (1, 1, 1));
    assert_eq!(
        (v.success_probability, v.expected_steps),
        (Some(0.5), Some(1.0))
    );
    // TALL hopes for SHORT (wrong, yet no failure), SHORT gives up.
    let wrong = table(2, 1, 0.0, 0.0);
    let v = task.verify(&Plan::parse(&wrong).unwrap()).0;
    assert!(v.ok, "{:?}", v.problems);
    assert_eq!((v.hopeful, v.hopeful_right, v.gave_up), (1, 0, 1));
}

/// A promise the table does not keep fails `verify`: its success
/// probability, and a hopeful leaf's probability, each checked.
#[test]
fn verify_refuses_a_promise_the_table_does_not_keep() {
    let task = common::load("short-tall.toml");
    for (success, leaf, what) in [
        (0.475, 1.0, "success probability"),
        (0.5, 0.95, "goal probability"),
    ] {
        let v = task
            .verify(&Plan::parse(&table(1, 2, success, leaf)).unwrap())
            .0;
        assert!(!v.ok);
        assert!(
            v.problems.iter().any(|p| p.contains(what)),
            "{:?}",
            v.problems
        );
    }
}

#[test]
fn simulate_counts_hopeful_ends_and_give_ups_apart() {
    let task = common::load("short-tall.toml");
    let right = table(1, 2, 0.5, 1.0);
    let r = task
        .simulate(&Plan::parse(&right).unwrap(), &Nature::Every, 100, 0)
        .unwrap();
    assert_eq!(r.trials, 2);
    assert!(r.exhaustive);
    assert_eq!((r.hopeful, r.hopeful_right, r.gave_up), (1, 1, 1));
    assert_eq!((r.successes, r.faults, r.wrong_goal), (1, 0, 0));
    assert_eq!(r.first_failure, None);
    let wrong = table(2, 1, 0.0, 0.0);
    let r = task
        .simulate(&Plan::parse(&wrong).unwrap(), &Nature::Every, 100, 0)
        .unwrap();
    assert_eq!((r.hopeful, r.hopeful_right, r.gave_up), (1, 0, 1));
    assert_eq!((r.successes, r.faults, r.wrong_goal), (0, 0, 0));
    assert_eq!(r.first_failure, None);
}

#[test]
fn explain_prints_the_promise_and_the_leaves() {
    let bytes = table(1, 2, 0.475, 0.95);
    let plan = Plan::parse(&bytes).unwrap();
    let text = render::explain(&plan, &Labels::of_plan(&plan));
    for line in [
        "promise: objective chance:0.5; success probability 0.4750; expected steps 1.00; 1 hopeful leaves",
        "  leaf 0: p 0.9500",
        "    GIVE UP",
        "    HOPE goal 0 (p 0.9500, leaf 0)",
    ] {
        assert!(text.lines().any(|l| l == line), "no {line:?} in\n{text}");
    }
    // A version-1 table has no promise line.
    let v1 = common::table("short-tall.toml");
    let plan = Plan::parse(&v1).unwrap();
    assert!(!render::explain(&plan, &Labels::of_plan(&plan)).contains("promise"));
}
