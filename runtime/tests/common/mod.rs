//! Shared helpers for the runtime's integration tests.
#![allow(dead_code, clippy::unwrap_used)]

pub mod can;

use gwn_runtime::table::{self, Parts};
use std::path::PathBuf;

pub fn plans_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../plans")
}

/// A shipped table (`plans/NAME`): what `gwn plan` writes today, as
/// gwn-cli's tests check.
pub fn shipped(name: &str) -> Vec<u8> {
    std::fs::read(plans_dir().join(name)).unwrap()
}

/// Encodes hand-made table parts.
pub fn write(parts: &Parts<'_>) -> Vec<u8> {
    let mut out = vec![0; table::encoded_len_bound(parts)];
    let len = table::write(parts, &mut out).unwrap();
    out.truncate(len);
    out
}

/// The promise of [`stochastic`]'s table.
pub const PROMISE: table::Promise = table::Promise {
    objective: table::Objective::Chance { at_least: 0.9 },
    success: 0.95,
    expected_steps: 1.0,
};

/// A version-2 promise section: [`PROMISE`] with these leaves.
pub fn promise(leaves: &[f64]) -> Vec<u8> {
    let mut out = vec![0; table::Promise::encoded_len(leaves.len())];
    let n = PROMISE.encode_into(leaves, &mut out).unwrap();
    assert_eq!(n, out.len());
    out
}

/// A finite stochastic plan: sense once; reading 0 ends hopeful (goal 0,
/// leaf 0 of probability 0.95), reading 1 gives up.
pub fn stochastic() -> Vec<u8> {
    use gwn_runtime::{Node, Sensor};
    let nodes: Vec<u8> = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::Hopeful { goal: 0, leaf: 0 },
        Node::GiveUp,
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let edges: Vec<u8> = [1u16, 2].iter().flat_map(|e| e.to_le_bytes()).collect();
    let sensor = Sensor::Finite {
        index: 0,
        readings: 2,
    }
    .encode();
    let promise = promise(&[0.95]);
    write(&Parts {
        domain: gwn_runtime::DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: table::Sections {
            sensors: &sensor,
            nodes: &nodes,
            edges: &edges,
            promise: &promise,
            ..Default::default()
        },
    })
}
