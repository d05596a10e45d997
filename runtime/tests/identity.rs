//! Version-3 tables: the identity section (parts and calibrations per goal)
//! and the tray's `MoveBeam` record, written, loaded and refused.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

use gwn_runtime::table::{
    self, crc32, identity, Calibration, GoalInfo, LoadError, Parts, Section, Sections, VERSION_1,
    VERSION_3,
};
use gwn_runtime::{Action, Code, DomainKind, Node, Plan, Sensor};

fn goals() -> [GoalInfo; 2] {
    [
        GoalInfo {
            part: Some(0),
            calibration: Some(Calibration::Beam {
                beam: 0,
                lo_mm: 18.0,
                hi_mm: 22.0,
            }),
        },
        GoalInfo {
            part: Some(1),
            calibration: None,
        },
    ]
}

/// Move beam 0, tilt, read beam 0: broken is goal 0, unbroken goal 1.
fn table(actions: &[Action], identity: Option<(&[&str], &[GoalInfo])>) -> Vec<u8> {
    let actions: Vec<u8> = actions.iter().flat_map(|a| a.encode()).collect();
    let nodes: Vec<u8> = [
        Node::Act { action: 0, next: 1 },
        Node::Act { action: 1, next: 2 },
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::Done { goal: 0 },
        Node::Done { goal: 1 },
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let edges: Vec<u8> = [3u16, 4].iter().flat_map(|e| e.to_le_bytes()).collect();
    let mut id = vec![0u8; 512];
    let id_len = match identity {
        Some((names, g)) => identity::encode_into(names, g, &mut id).unwrap(),
        None => 0,
    };
    let parts = Parts {
        domain: DomainKind::Tray,
        goals: 2,
        root: 0,
        max_depth: 3,
        sections: Sections {
            actions: &actions,
            sensors: &Sensor::Beam { index: 0 }.encode(),
            nodes: &nodes,
            edges: &edges,
            identity: &id[..id_len],
            ..Sections::default()
        },
    };
    let mut out = vec![0u8; table::encoded_len_bound(&parts)];
    let n = table::write(&parts, &mut out).unwrap();
    out.truncate(n);
    out
}

fn actions() -> [Action; 2] {
    [
        Action::MoveBeam {
            beam: 0,
            distance_mm: 20.0,
        },
        Action::Tilt { azimuth: 1.5 },
    ]
}

/// `bytes` with byte `at` set to `value` and the CRC made right again.
fn patched(bytes: &[u8], at: usize, value: u8) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at] = value;
    let n = b.len() - 4;
    let crc = crc32(&b[..n]).to_le_bytes();
    b[n..].copy_from_slice(&crc);
    b
}

#[test]
fn a_table_naming_parts_is_version_3_and_says_what_each_goal_holds() {
    let names = ["J", "J-mirror"];
    let bytes = table(&actions(), Some((&names, &goals())));
    let plan = Plan::parse(&bytes).unwrap();
    assert_eq!(plan.header().version, VERSION_3);
    assert_eq!(plan.part_count(), 2);
    assert_eq!(plan.part_name(1), Some("J-mirror"));
    assert_eq!(plan.part_name(2), None);
    assert_eq!(plan.goal_info(0), Some(goals()[0]));
    assert_eq!(plan.goal_info(1), Some(goals()[1]));
    assert_eq!(plan.goal_info(2), None);
    assert_eq!(plan.promise(), None);
    assert_eq!(plan.action(0), Some(actions()[0]));
    // Without identities the same plan is version 1, as before.
    let plain = Plan::parse(&table(&actions(), None))
        .unwrap()
        .header()
        .version;
    assert_eq!(plain, VERSION_1);
    assert_eq!(
        Plan::parse(&table(&actions(), None)).unwrap().goal_info(0),
        None
    );
}

#[test]
fn every_changed_byte_of_the_identity_section_is_refused_or_still_valid() {
    let names = ["J", "J-mirror"];
    let bytes = table(&actions(), Some((&names, &goals())));
    let section = Plan::parse(&bytes).unwrap().identity_section().to_vec();
    let start = bytes
        .windows(section.len())
        .position(|w| w == section.as_slice())
        .unwrap();
    let mut refused = 0;
    for (k, old) in section.iter().enumerate() {
        for value in [0u8, 1, 0x7F, 0xFF] {
            if *old == value {
                continue;
            }
            let b = patched(&bytes, start + k, value);
            match Plan::parse(&b) {
                Err(e) => {
                    assert_eq!(e, LoadError::BadIdentity, "byte {k} = {value}");
                    assert_eq!(e.code(), Code::BadIdentity);
                    refused += 1;
                }
                // A name's letter, a beam index or a float that stays in
                // range: a different but valid identity, decoded as such.
                Ok(p) => {
                    let info = (0..2).map(|g| p.goal_info(g)).collect::<Vec<_>>();
                    assert!(info.iter().all(Option::is_some), "byte {k} = {value}");
                }
            }
        }
    }
    assert!(refused > 20, "{refused}");
}

#[test]
fn move_beam_records_are_the_trays_alone_and_need_a_distance() {
    let names = ["J"];
    let one = [GoalInfo::default(), GoalInfo::default()];
    let ok = table(&actions(), Some((&names, &one)));
    assert!(Plan::parse(&ok).is_ok());
    for bad in [0.0f32, -1.0, f32::NAN, f32::INFINITY] {
        let a = [
            Action::MoveBeam {
                beam: 0,
                distance_mm: bad,
            },
            Action::Tilt { azimuth: 1.5 },
        ];
        assert_eq!(
            Plan::parse(&table(&a, None)).unwrap_err(),
            LoadError::BadRecord {
                section: Section::Actions,
                index: 0
            },
            "{bad}"
        );
    }
}
