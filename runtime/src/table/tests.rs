//! The loader keeps each domain's records and sections to its own tables.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

extern crate std;

use super::*;
use crate::code::Code;
use std::vec::Vec;

/// A two-node table (act, then done) of `domain` with these sections.
fn table(domain: DomainKind, action: Action, sensor: Sensor, data: &[u8], rig: &[u8]) -> Vec<u8> {
    let nodes: Vec<u8> = [
        Node::Act { action: 0, next: 1 }.encode(),
        Node::Done { goal: 0 }.encode(),
    ]
    .concat();
    let parts = Parts {
        domain,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: Sections {
            actions: &action.encode(),
            sensors: &sensor.encode(),
            nodes: &nodes,
            edges: &[],
            data,
            rig,
            promise: &[],
            identity: &[],
        },
    };
    let mut out = std::vec![0; encoded_len_bound(&parts)];
    let n = write(&parts, &mut out).unwrap();
    out.truncate(n);
    out
}

const FINITE_A: Action = Action::Finite { index: 0 };
const SQUEEZE_A: Action = Action::Squeeze { angle: 0.5 };
const TILT_A: Action = Action::Tilt { azimuth: 1.0 };
const FINITE_S: Sensor = Sensor::Finite {
    index: 0,
    readings: 2,
};
const SEPARATION_S: Sensor = Sensor::Separation { bins: 2, first: 0 };
const BEAM_S: Sensor = Sensor::Beam { index: 0 };

fn threshold() -> [u8; THRESHOLD_BYTES] {
    encode_threshold(20_000, 20.0)
}

/// A gripper section as the loader sees it: its magic, then bytes the
/// loader does not read (the gripper's own decoder does).
fn gripper_section() -> Vec<u8> {
    let mut out = GRIPPER_MAGIC.to_vec();
    out.extend([0u8; 28]);
    out
}

/// A tray section as the loader sees it: anything without that magic.
fn tray_section() -> Vec<u8> {
    std::vec![7u8; 24]
}

fn refusal(bytes: &[u8]) -> LoadError {
    let e = Plan::parse(bytes).unwrap_err();
    assert_eq!(e.code(), Code::ForeignRecord, "{e}");
    e
}

#[test]
fn each_domain_loads_its_own_records_and_sections() {
    let t = threshold();
    let g = gripper_section();
    let r = tray_section();
    Plan::parse(&table(DomainKind::Finite, FINITE_A, FINITE_S, &[], &[])).unwrap();
    Plan::parse(&table(DomainKind::Squeeze, SQUEEZE_A, SEPARATION_S, &t, &g)).unwrap();
    Plan::parse(&table(
        DomainKind::Squeeze,
        Action::Open,
        SEPARATION_S,
        &t,
        &[],
    ))
    .unwrap();
    Plan::parse(&table(DomainKind::Tray, TILT_A, BEAM_S, &[], &r)).unwrap();
    Plan::parse(&table(DomainKind::Tray, TILT_A, BEAM_S, &[], &[])).unwrap();
}

#[test]
fn actions_and_sensors_of_another_domain_are_refused() {
    let t = threshold();
    let cases = [
        (DomainKind::Finite, SQUEEZE_A, FINITE_S, Section::Actions),
        (DomainKind::Finite, Action::Open, FINITE_S, Section::Actions),
        (DomainKind::Finite, TILT_A, FINITE_S, Section::Actions),
        (DomainKind::Finite, FINITE_A, BEAM_S, Section::Sensors),
        (DomainKind::Finite, FINITE_A, SEPARATION_S, Section::Sensors),
        (DomainKind::Squeeze, TILT_A, SEPARATION_S, Section::Actions),
        (
            DomainKind::Squeeze,
            FINITE_A,
            SEPARATION_S,
            Section::Actions,
        ),
        (DomainKind::Squeeze, SQUEEZE_A, FINITE_S, Section::Sensors),
        (DomainKind::Squeeze, SQUEEZE_A, BEAM_S, Section::Sensors),
        (DomainKind::Tray, SQUEEZE_A, BEAM_S, Section::Actions),
        (DomainKind::Tray, FINITE_A, BEAM_S, Section::Actions),
        (DomainKind::Tray, TILT_A, FINITE_S, Section::Sensors),
        (DomainKind::Tray, TILT_A, SEPARATION_S, Section::Sensors),
    ];
    for (domain, action, sensor, section) in cases {
        // Thresholds only where the table may have them.
        let data: &[u8] = if domain == DomainKind::Squeeze {
            &t
        } else {
            &[]
        };
        let e = refusal(&table(domain, action, sensor, data, &[]));
        assert_eq!(
            e,
            LoadError::ForeignRecord { section, index: 0 },
            "{domain:?} with {action:?}, {sensor:?}"
        );
    }
}

#[test]
fn sections_of_another_domain_are_refused() {
    let t = threshold();
    let g = gripper_section();
    let r = tray_section();
    let cases = [
        (
            DomainKind::Finite,
            FINITE_A,
            FINITE_S,
            &t[..],
            &[][..],
            Section::Data,
        ),
        (
            DomainKind::Finite,
            FINITE_A,
            FINITE_S,
            &[],
            &g[..],
            Section::Rig,
        ),
        (
            DomainKind::Finite,
            FINITE_A,
            FINITE_S,
            &[],
            &r[..],
            Section::Rig,
        ),
        (
            DomainKind::Squeeze,
            SQUEEZE_A,
            SEPARATION_S,
            &t,
            &r,
            Section::Rig,
        ),
        (DomainKind::Tray, TILT_A, BEAM_S, &[], &g, Section::Rig),
        (DomainKind::Tray, TILT_A, BEAM_S, &t, &r, Section::Data),
    ];
    for (domain, action, sensor, data, rig, section) in cases {
        let e = refusal(&table(domain, action, sensor, data, rig));
        assert_eq!(e, LoadError::ForeignSection { section }, "{domain:?}");
        assert!(std::format!("{e}").contains("another domain"), "{e}");
    }
}
