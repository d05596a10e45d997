//! Table format version 2: the promise section and the hopeful and give-up
//! leaves; and version 1, which every shipped table still is, unchanged.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use gwn_runtime::table::{
    self, crc32, LoadError, Node, Objective, Parts, Promise, Section, Sections, Wire, WriteError,
    VERSION_1, VERSION_2, VERSION_3,
};
use gwn_runtime::{Code, DomainKind, Plan};

/// `bytes` re-sealed (length and CRC) after `edit` changes its wire form,
/// so that the loader sees exactly the edit.
fn resealed<'a>(bytes: &'a [u8], edit: impl Fn(&mut Wire<'a>)) -> Vec<u8> {
    let body = &bytes[..bytes.len() - 4];
    let mut wire: Wire<'a> = postcard::from_bytes(body).unwrap();
    edit(&mut wire);
    let seal = |w: &Wire<'_>| {
        let mut b = postcard::to_allocvec(w).unwrap();
        b.extend(crc32(&b).to_le_bytes());
        b
    };
    for _ in 0..3 {
        wire.header.total_len = seal(&wire).len() as u32;
    }
    seal(&wire)
}

/// The stochastic table with its promise section replaced.
fn with_promise(promise: &[u8]) -> Vec<u8> {
    let base = common::stochastic();
    resealed(&base, |w| w.sections.promise = promise)
}

/// The stochastic table's promise section with bytes `at..` overwritten.
fn promise_edit(at: usize, bytes: &[u8]) -> Vec<u8> {
    let mut p = common::promise(&[0.95]);
    p[at..at + bytes.len()].copy_from_slice(bytes);
    p
}

/// Re-encodes a loaded table through the writer.
fn rewritten(bytes: &[u8]) -> Vec<u8> {
    let plan = Plan::parse(bytes).unwrap();
    let wire: Wire<'_> = postcard::from_bytes(&bytes[..bytes.len() - 4]).unwrap();
    let h = plan.header();
    common::write(&Parts {
        domain: plan.domain(),
        goals: h.goals,
        root: h.root,
        max_depth: h.max_depth,
        sections: wire.sections,
    })
}

/// Every shipped worst-case table (`X.gwn`, `X.blind.gwn`) is version 1,
/// or version 3 where it names parts or calibrations (without a promise),
/// and every stochastic one (`X.OBJ.gwn`) version 2 with its promise;
/// each rewrites byte for byte.
#[test]
fn every_shipped_table_is_of_its_version_and_rewrites_byte_for_byte() {
    let (mut v1, mut v2, mut v3) = (0, 0, 0);
    for entry in std::fs::read_dir(common::plans_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "gwn") {
            continue;
        }
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let stochastic = stem.split_once('.').is_some_and(|(_, o)| o != "blind");
        let bytes = std::fs::read(&path).unwrap();
        let parsed = Plan::parse(&bytes);
        if stochastic && !cfg!(feature = "hopeful") {
            // A controller built without stochastic leaves refuses them.
            let e = parsed
                .err()
                .unwrap_or_else(|| panic!("{} loads", path.display()));
            assert_eq!(e.code(), Code::UnsupportedLeaf, "{}", path.display());
            v2 += 1;
            continue;
        }
        let plan = parsed.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if stochastic {
            assert_eq!(plan.version(), VERSION_2, "{}", path.display());
            assert!(plan.promise().is_some());
            v2 += 1;
        } else if !plan.identity_section().is_empty() {
            assert_eq!(plan.version(), VERSION_3, "{}", path.display());
            assert_eq!(plan.promise(), None);
            assert!(plan.part_count() > 0 && plan.goal_info(0).is_some());
            v3 += 1;
        } else {
            assert_eq!(plan.version(), VERSION_1, "{}", path.display());
            assert_eq!(plan.promise(), None);
            assert_eq!(plan.leaf_count(), 0);
            assert_eq!(plan.leaf_probability(0), None);
            v1 += 1;
        }
        assert!(rewritten(&bytes) == bytes, "{}", path.display());
    }
    assert!(
        v1 >= 10 && v2 >= 1 && v3 >= 4,
        "only {v1}, {v2} and {v3} shipped tables"
    );
}

#[cfg(feature = "hopeful")]
#[test]
fn a_version_2_table_round_trips() {
    let bytes = common::stochastic();
    assert_eq!(bytes[4], VERSION_2 as u8);
    let plan = Plan::parse(&bytes).unwrap();
    assert_eq!(plan.version(), VERSION_2);
    assert_eq!(plan.promise(), Some(common::PROMISE));
    assert_eq!(plan.leaf_count(), 1);
    assert_eq!(plan.leaf_probability(0), Some(0.95));
    assert_eq!(plan.leaf_probability(1), None);
    assert_eq!(plan.node(1), Some(Node::Hopeful { goal: 0, leaf: 0 }));
    assert_eq!(plan.node(2), Some(Node::GiveUp));
    assert_eq!(rewritten(&bytes), bytes);
}

#[test]
fn leaf_records_round_trip() {
    for node in [Node::Hopeful { goal: 7, leaf: 3 }, Node::GiveUp] {
        assert_eq!(Node::decode(node.encode()), Some(node));
        assert!(node.is_leaf());
    }
    assert_eq!(Node::GiveUp.encode(), [0xFF, 0xFF, 0xFF, 0xFF]);
    // A give-up's link is 0xFFFF and nothing else.
    let mut bad = Node::GiveUp.encode();
    bad[2] = 0;
    assert_eq!(Node::decode(bad), None);
}

#[test]
fn every_objective_round_trips() {
    for objective in [
        Objective::Worst,
        Objective::Expected,
        Objective::Within { steps: 12 },
        Objective::Chance { at_least: 0.5 },
    ] {
        let p = Promise {
            objective,
            success: 0.25,
            expected_steps: 3.5,
        };
        let mut out = [0u8; 48];
        assert_eq!(p.encode_into(&[0.5, 1.0], &mut out), Ok(48));
        assert_eq!(out[0], objective.code());
        assert_eq!(Promise::decode(&out), Some((p, 2)));
    }
    let p = common::PROMISE;
    assert_eq!(
        p.encode_into(&[0.5], &mut [0u8; 39]),
        Err(WriteError::BufferTooSmall)
    );
    assert_eq!(
        p.encode_into(&[1.5], &mut [0u8; 40]),
        Err(WriteError::BadPromise)
    );
}

/// A v2 table whose leaves are all certain loads in any controller.
#[test]
fn a_version_2_table_of_done_nodes_loads_everywhere() {
    let nodes = Node::Done { goal: 0 }.encode();
    let promise = common::promise(&[]);
    let bytes = common::write(&Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 0,
        sections: Sections {
            nodes: &nodes,
            promise: &promise,
            ..Default::default()
        },
    });
    let plan = Plan::parse(&bytes).unwrap();
    assert_eq!(plan.version(), VERSION_2);
    assert_eq!(plan.leaf_count(), 0);
}

#[test]
fn the_writer_refuses_a_bad_promise() {
    let nodes = Node::Done { goal: 0 }.encode();
    let parts = Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 0,
        sections: Sections {
            nodes: &nodes,
            promise: &[0; 31],
            ..Default::default()
        },
    };
    let mut out = [0u8; 256];
    assert_eq!(table::write(&parts, &mut out), Err(WriteError::BadPromise));
}

fn refused(bytes: &[u8]) -> LoadError {
    let e = Plan::parse(bytes).unwrap_err();
    assert_eq!(e.code(), Code::BadPromise, "{e}");
    e
}

#[test]
fn every_bad_promise_is_refused() {
    let f = |x: f64| x.to_le_bytes();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", vec![]),
        ("shorter than 32 bytes", common::promise(&[])[..31].to_vec()),
        ("not 32 + 8k bytes", common::promise(&[0.95])[..36].to_vec()),
        ("unknown objective", promise_edit(0, &[4])),
        ("reserved byte 1", promise_edit(1, &[1])),
        ("reserved byte 3", promise_edit(3, &[0x80])),
        ("steps outside within", promise_edit(4, &[1])),
        ("at_least above 1", promise_edit(8, &f(1.5))),
        ("at_least negative", promise_edit(8, &f(-0.5))),
        ("at_least NaN", promise_edit(8, &f(f64::NAN))),
        ("success above 1", promise_edit(16, &f(1.0001))),
        ("success negative", promise_edit(16, &f(-0.1))),
        ("success NaN", promise_edit(16, &f(f64::NAN))),
        ("expected steps negative", promise_edit(24, &f(-1.0))),
        (
            "expected steps infinite",
            promise_edit(24, &f(f64::INFINITY)),
        ),
        ("leaf above 1", promise_edit(32, &f(2.0))),
        ("leaf negative", promise_edit(32, &f(-0.01))),
        ("leaf NaN", promise_edit(32, &f(f64::NAN))),
    ];
    for (rule, promise) in &cases {
        let e = refused(&with_promise(promise));
        assert_eq!(e, LoadError::BadPromise, "{rule}");
    }
    // An unused field must be zero: at_least of an objective other than chance.
    let mut within = common::promise(&[0.95]);
    within[0] = 2;
    within[8..16].copy_from_slice(&f(0.5));
    refused(&with_promise(&within));
    within[8..16].copy_from_slice(&f(0.0));
    within[4] = 9;
    let (promise, leaves) = Promise::decode(&within).unwrap();
    assert_eq!(promise.objective, Objective::Within { steps: 9 });
    assert_eq!(leaves, 1);
}

/// Kind 3 does not exist in version 1: a v1 table holding one is refused
/// as a bad record whatever the controller.
#[test]
fn a_version_1_table_has_no_stochastic_leaves() {
    for leaf in [Node::Hopeful { goal: 0, leaf: 0 }, Node::GiveUp] {
        let bytes = resealed(&common::stochastic(), |w| {
            w.header.version = VERSION_1;
            w.sections.promise = &[];
        });
        let nodes: Vec<u8> = [
            Node::Sense {
                sensor: 0,
                first_edge: 0,
            },
            leaf,
            leaf,
        ]
        .iter()
        .flat_map(|n| n.encode())
        .collect();
        let bytes = resealed(&bytes, |w| w.sections.nodes = &nodes);
        assert_eq!(
            Plan::parse(&bytes).unwrap_err(),
            LoadError::BadRecord {
                section: Section::Nodes,
                index: 1
            },
            "{leaf:?}"
        );
    }
}

#[cfg(feature = "hopeful")]
#[test]
fn hopeful_leaves_point_into_their_tables() {
    let hopeful = |goal, leaf| {
        let nodes: Vec<u8> = [
            Node::Sense {
                sensor: 0,
                first_edge: 0,
            },
            Node::Hopeful { goal, leaf },
            Node::GiveUp,
        ]
        .iter()
        .flat_map(|n| n.encode())
        .collect();
        let base = common::stochastic();
        let bytes = resealed(&base, |w| w.sections.nodes = &nodes);
        Plan::parse(&bytes).map(|_| ())
    };
    assert_eq!(hopeful(0, 0), Ok(()));
    assert_eq!(
        hopeful(1, 0),
        Err(LoadError::IndexOutOfRange {
            node: 1,
            what: Section::Goals,
            index: 1,
            count: 1
        })
    );
    assert_eq!(
        hopeful(0, 1),
        Err(LoadError::IndexOutOfRange {
            node: 1,
            what: Section::Promise,
            index: 1,
            count: 1
        })
    );
}

#[cfg(not(feature = "hopeful"))]
#[test]
fn a_controller_without_hopeful_refuses_stochastic_leaves() {
    let e = Plan::parse(&common::stochastic()).unwrap_err();
    assert_eq!(e, LoadError::UnsupportedLeaf { node: 1 });
    assert_eq!(e.code(), Code::UnsupportedLeaf);
    assert_eq!(e.code().number(), 20);
    // A give-up alone is refused too.
    let nodes: Vec<u8> = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::Done { goal: 0 },
        Node::GiveUp,
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let base = common::stochastic();
    let bytes = resealed(&base, |w| w.sections.nodes = &nodes);
    assert_eq!(
        Plan::parse(&bytes).unwrap_err(),
        LoadError::UnsupportedLeaf { node: 2 }
    );
}

/// The controller's integer conversion rounds the stored probability to
/// the nearest step (within float error of the float product).
#[test]
fn probabilities_scale_without_floats() {
    use gwn_runtime::table::scaled;
    for scale in [10_000u32, 1_000_000] {
        for k in 0..=20_000u32 {
            let p = f64::from(k) / 20_000.0;
            let exact = p * f64::from(scale);
            let got = f64::from(scaled(p, scale));
            assert!((got - exact).abs() <= 0.5 + 1e-6, "{p} x {scale}: {got}");
        }
        for bad in [-0.5, 1.5, f64::NAN, f64::INFINITY, 1e-300] {
            assert_eq!(scaled(bad, scale), 0, "{bad}");
        }
        assert_eq!(scaled(-0.0, scale), 0);
        assert_eq!(scaled(1.0, scale), scale);
    }
    assert_eq!(scaled(0.95, 10_000), 9_500);
    assert_eq!(scaled(0.95, 1_000_000), 950_000);
    assert_eq!(scaled(0.123_456_7, 1_000_000), 123_457);
    assert_eq!(scaled(0.999_99, 10_000), 10_000);
    assert_eq!(scaled(0.000_05, 10_000), 1);
}
