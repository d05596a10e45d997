//! `Plan::parse` on untrusted bytes: every corruption is an `Err`, with its
//! own variant, and never a panic.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use gwn_runtime::table::{
    self, crc32, Header, LoadError, Node, Parts, Section, Sections, Wire, MAGIC, NO_BRANCH,
    VERSION_1,
};
use gwn_runtime::{Action, DomainKind, Plan, Sensor};
use proptest::prelude::*;

fn valid() -> Vec<u8> {
    common::shipped("cam-dial.gwn")
}

/// Encodes a wire with a correct CRC, whatever its contents.
fn forge(wire: &Wire<'_>) -> Vec<u8> {
    let mut body = postcard::to_allocvec(wire).unwrap();
    let crc = crc32(&body);
    body.extend(crc.to_le_bytes());
    body
}

fn header(nodes: u32, actions: u32, sensors: u32, edges: u32) -> Header {
    Header {
        magic: MAGIC,
        version: VERSION_1,
        domain: 0,
        total_len: 0,
        actions,
        sensors,
        nodes,
        edges,
        goals: 1,
        root: 0,
        max_depth: 4,
    }
}

/// Forges a table and fixes its total length.
fn forge_sized(mut wire: Wire<'_>) -> Vec<u8> {
    for _ in 0..3 {
        let len = forge(&wire).len() as u32;
        wire.header.total_len = len;
    }
    forge(&wire)
}

/// Writes nodes and edges with one finite action and one 2-reading sensor.
fn build(nodes: &[Node], edges: &[u16]) -> Result<Plan<'static>, LoadError> {
    let nodes: Vec<u8> = nodes.iter().flat_map(|n| n.encode()).collect();
    let edges: Vec<u8> = edges.iter().flat_map(|e| e.to_le_bytes()).collect();
    let parts = Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 8,
        sections: Sections {
            actions: &Action::Finite { index: 0 }.encode(),
            sensors: &Sensor::Finite {
                index: 0,
                readings: 2,
            }
            .encode(),
            nodes: &nodes,
            edges: &edges,
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    let out = common::write(&parts);
    Plan::parse(Box::leak(out.into_boxed_slice()))
}

#[test]
fn valid_tables_parse() {
    for name in ["short-tall.gwn", "cam-dial.gwn"] {
        let bytes = common::shipped(name);
        let plan = Plan::parse(&bytes).unwrap();
        assert_eq!(plan.header().total_len as usize, bytes.len());
        assert_eq!(plan.domain(), DomainKind::Finite);
    }
}

#[test]
fn every_truncation_is_rejected() {
    let bytes = valid();
    for k in 0..bytes.len() {
        match Plan::parse(&bytes[..k]) {
            Err(LoadError::Truncated { .. }) => {}
            other => panic!("truncated to {k} bytes: {other:?}"),
        }
    }
}

#[test]
fn every_bit_flip_is_rejected() {
    let bytes = valid();
    for i in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[i / 8] ^= 1 << (i % 8);
        assert!(Plan::parse(&b).is_err(), "bit {i} flipped was accepted");
    }
}

#[test]
fn wrong_magic() {
    let mut b = valid();
    b[0] = b'X';
    assert_eq!(Plan::parse(&b).unwrap_err(), LoadError::BadMagic);
}

#[test]
fn unsupported_version() {
    let mut b = valid();
    // The version varint follows the 4 magic bytes.
    assert_eq!(b[4], VERSION_1 as u8);
    b[4] = 4;
    let n = b.len() - 4;
    let crc = crc32(&b[..n]).to_le_bytes();
    b[n..].copy_from_slice(&crc);
    assert_eq!(
        Plan::parse(&b).unwrap_err(),
        LoadError::UnsupportedVersion(4)
    );
}

#[test]
fn crc_mismatch() {
    let mut b = valid();
    let n = b.len();
    b[n - 6] ^= 0x40;
    assert!(matches!(
        Plan::parse(&b),
        Err(LoadError::CrcMismatch { .. })
    ));
}

#[test]
fn trailing_bytes() {
    let mut b = valid();
    b.push(0);
    assert!(matches!(
        Plan::parse(&b),
        Err(LoadError::TrailingBytes { .. })
    ));
}

#[test]
fn oversize_counts() {
    let wire = Wire {
        header: header(100_000, 0, 0, 0),
        sections: Sections {
            actions: &[],
            sensors: &[],
            nodes: &[],
            edges: &[],
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    assert_eq!(
        Plan::parse(&forge_sized(wire)).unwrap_err(),
        LoadError::Oversize {
            section: Section::Nodes,
            count: 100_000,
            max: table::MAX_NODES
        }
    );
}

#[test]
fn counts_must_match_sections() {
    let nodes = Node::Done { goal: 0 }.encode();
    let wire = Wire {
        header: header(2, 0, 0, 0),
        sections: Sections {
            actions: &[],
            sensors: &[],
            nodes: &nodes,
            edges: &[],
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    assert!(matches!(
        Plan::parse(&forge_sized(wire)),
        Err(LoadError::SectionSize {
            section: Section::Nodes,
            ..
        })
    ));
}

#[test]
fn unknown_records() {
    let mut bad = Node::Done { goal: 0 }.encode();
    bad[1] |= 0xC0; // kind 3
    let wire = Wire {
        header: header(1, 0, 0, 0),
        sections: Sections {
            actions: &[],
            sensors: &[],
            nodes: &bad,
            edges: &[],
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    assert!(matches!(
        Plan::parse(&forge_sized(wire)),
        Err(LoadError::BadRecord {
            section: Section::Nodes,
            index: 0
        })
    ));
}

#[test]
fn indexes_out_of_range() {
    let act = Node::Act { action: 0, next: 5 };
    assert!(matches!(
        build(&[act, Node::Done { goal: 0 }], &[]),
        Err(LoadError::IndexOutOfRange {
            node: 0,
            what: Section::Nodes,
            ..
        })
    ));
    let act = Node::Act { action: 3, next: 1 };
    assert!(matches!(
        build(&[act, Node::Done { goal: 0 }], &[]),
        Err(LoadError::IndexOutOfRange {
            what: Section::Actions,
            ..
        })
    ));
    let sense = Node::Sense {
        sensor: 0,
        first_edge: 1,
    };
    assert!(matches!(
        build(&[sense, Node::Done { goal: 0 }], &[1, 1]),
        Err(LoadError::IndexOutOfRange {
            what: Section::Edges,
            ..
        })
    ));
    assert!(matches!(
        build(&[Node::Done { goal: 1 }], &[]),
        Err(LoadError::IndexOutOfRange {
            what: Section::Goals,
            ..
        })
    ));
}

#[test]
fn edges_must_point_forward() {
    let nodes = [
        Node::Act { action: 0, next: 1 },
        Node::Act { action: 0, next: 0 },
    ];
    assert_eq!(
        build(&nodes, &[]).unwrap_err(),
        LoadError::NonForwardEdge { from: 1, to: 0 }
    );
    let nodes = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::Done { goal: 0 },
    ];
    assert_eq!(
        build(&nodes, &[1, 0]).unwrap_err(),
        LoadError::NonForwardEdge { from: 0, to: 0 }
    );
    // A missing branch is fine.
    assert!(build(&nodes, &[1, NO_BRANCH]).is_ok());
}

proptest! {
    #[test]
    fn random_bytes_are_rejected(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        prop_assert!(Plan::parse(&bytes).is_err());
    }

    #[test]
    fn random_bytes_after_a_valid_prefix_are_rejected(cut in 5usize..60, tail in prop::collection::vec(any::<u8>(), 0..200)) {
        let mut b = valid();
        b.truncate(cut.min(b.len()));
        b.extend(tail);
        prop_assert!(Plan::parse(&b).is_err());
    }

    #[test]
    fn random_byte_edits_are_rejected(edits in prop::collection::vec((any::<usize>(), 1u8..=255), 1..6)) {
        let mut b = valid();
        let n = b.len();
        for (i, x) in edits {
            b[i % n] ^= x;
        }
        // Edits may cancel out; a table equal to the original is valid.
        if b != valid() {
            prop_assert!(Plan::parse(&b).is_err());
        }
    }
}

#[test]
fn tray_records_round_trip_and_reject_bad_values() {
    use gwn_runtime::{Action, Sensor};
    let tilt = Action::Tilt { azimuth: 5.5 };
    assert_eq!(Action::decode(tilt.encode()), Some(tilt));
    for bad in [-0.1f32, std::f32::consts::TAU, f32::NAN] {
        assert_eq!(Action::decode(Action::Tilt { azimuth: bad }.encode()), None);
    }
    let beam = Sensor::Beam { index: 3 };
    assert_eq!(Sensor::decode(beam.encode()), Some(beam));
    assert_eq!(beam.branches(), 2);
    let mut three = beam.encode();
    three[1] = 3;
    assert_eq!(Sensor::decode(three), None);
    let bytes = common::shipped("tray-rectangle.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    assert_eq!(plan.domain(), DomainKind::Tray);
    assert_eq!(plan.branch(beam, 1), Some(1));
    assert_eq!(plan.branch(beam, 2), None);
}

#[test]
fn open_record_round_trips() {
    use gwn_runtime::Action;
    assert_eq!(Action::decode(Action::Open.encode()), Some(Action::Open));
    let mut bad = Action::Open.encode();
    bad[5] = 1;
    assert_eq!(Action::decode(bad), None);
}

/// A plan in a flash region larger than it: the table's own length counts
/// and the erased rest is ignored; a blank region holds no plan.
#[test]
fn plans_load_from_a_region() {
    let table = valid();
    let id = Plan::parse(&table).unwrap().id();
    assert_eq!(
        id,
        u32::from_le_bytes(table[table.len() - 4..].try_into().unwrap())
    );
    for erased in [0xFFu8, 0x00] {
        let mut region = table.clone();
        region.resize(4096, erased);
        let plan = Plan::from_region(&region).unwrap();
        assert_eq!(plan.id(), id);
        assert_eq!(plan.node_count(), Plan::parse(&table).unwrap().node_count());
        // The exact-length entry still refuses the region.
        assert!(matches!(
            Plan::parse(&region),
            Err(LoadError::TrailingBytes { .. })
        ));
        assert_eq!(
            Plan::from_region(&vec![erased; 4096]).unwrap_err(),
            LoadError::NoPlan
        );
    }
    assert_eq!(Plan::from_region(&[]).unwrap_err(), LoadError::NoPlan);
    // A region shorter than the table it starts is truncated, not blank.
    assert!(matches!(
        Plan::from_region(&table[..table.len() - 1]),
        Err(LoadError::Truncated { .. })
    ));
    // So is a table cut short in flashing: its end is still erased.
    for erased in [0xFFu8, 0x00] {
        let mut region = table[..table.len() - 7].to_vec();
        region.resize(4096, erased);
        let cut = table.len() - 7;
        assert_eq!(
            Plan::from_region(&region).unwrap_err(),
            LoadError::Truncated {
                expected: Some(table.len() as u32),
                got: cut
                    - table[..cut]
                        .iter()
                        .rev()
                        .take_while(|b| **b == erased)
                        .count(),
            }
        );
    }
    let mut flipped = table.clone();
    flipped.resize(256, 0xFF);
    flipped[20] ^= 1;
    assert_eq!(
        Plan::from_region(&flipped).unwrap_err().code(),
        gwn_runtime::Code::CrcMismatch
    );
}

/// Every fault code's number and name, as `docs/firmware.md` lists them.
const CODES: &[(u8, &str)] = &[
    (2, "no-plan"),
    (3, "truncated"),
    (4, "bad-magic"),
    (5, "unsupported-version"),
    (6, "trailing-bytes"),
    (7, "crc-mismatch"),
    (8, "oversize"),
    (9, "unknown-domain"),
    (10, "malformed"),
    (11, "section-size"),
    (12, "bad-record"),
    (13, "index-out-of-range"),
    (14, "non-forward-edge"),
    (15, "foreign-record"),
    (16, "wrong-domain"),
    (17, "bad-rig-config"),
    (18, "wrong-calibration"),
    (19, "bad-promise"),
    (20, "unsupported-leaf"),
    (21, "bad-identity"),
    (22, "unsigned"),
    (23, "unknown-key"),
    (24, "wrong-board"),
    (25, "rollback"),
    (26, "bad-signature"),
    (27, "bad-envelope"),
    (28, "update-busy"),
    (29, "bad-chunk"),
    (30, "incomplete"),
    (31, "flash-failed"),
    (32, "unexpected-reading"),
    (33, "depth-exceeded"),
    (34, "corrupt"),
    (35, "halted"),
    (36, "aborted"),
    (37, "unsafe"),
    (38, "misused"),
    (48, "rig-failed"),
    (49, "timeout"),
    (50, "beyond-limit"),
    (51, "io-error"),
    (52, "bad-frame"),
    (53, "not-for-rig"),
    (54, "wrong-sequence"),
    (55, "wrong-reply"),
    (56, "out-of-range"),
    (57, "gripper-fault"),
    (58, "heartbeat-lost"),
    (59, "no-contact"),
];

/// The fault codes are a contract: numbers and names never change and
/// never repeat.
#[test]
fn fault_codes_are_stable_and_unique() {
    use gwn_runtime::Code;
    let expected = CODES;
    let got: Vec<(u8, &str)> = Code::ALL.iter().map(|c| (c.number(), c.name())).collect();
    assert_eq!(got, expected);
    let mut numbers: Vec<u8> = got.iter().map(|g| g.0).collect();
    numbers.dedup();
    assert_eq!(numbers.len(), got.len());
    for (n, _) in expected {
        assert_eq!(Code::from_number(*n).map(Code::number), Some(*n));
    }
    assert_eq!(Code::from_number(1), None);
    // Every load error has its own code.
    let errors = [
        LoadError::NoPlan,
        LoadError::Truncated {
            expected: None,
            got: 0,
        },
        LoadError::BadMagic,
        LoadError::UnsupportedVersion(9),
        LoadError::TrailingBytes {
            expected: 1,
            got: 2,
        },
        LoadError::CrcMismatch {
            stored: 0,
            computed: 1,
        },
        LoadError::UnknownDomain(7),
        LoadError::Malformed,
        LoadError::NonForwardEdge { from: 1, to: 0 },
        LoadError::BadPromise,
        LoadError::UnsupportedLeaf { node: 0 },
    ];
    let mut codes: Vec<u8> = errors.iter().map(|e| e.code().number()).collect();
    codes.sort_unstable();
    codes.dedup();
    assert_eq!(codes.len(), errors.len());
}
