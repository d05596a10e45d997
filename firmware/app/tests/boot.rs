//! Boot refuses a plan whose domain needs a rig section it lacks, whatever
//! the board's own check says.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use gwn_firmware::{boot, Board};
use gwn_runtime::table::{encode_threshold, encoded_len_bound, write, Parts, Sections};
use gwn_runtime::{Action, Code, DomainKind, Node, Sensor};

/// A board that runs everything and takes any rig section.
struct Lax;

impl Board for Lax {
    fn name(&self) -> &'static str {
        "lax"
    }
    fn runs(&self, _: DomainKind) -> bool {
        true
    }
    fn check_rig(&self, _: DomainKind, _: &[u8]) -> Result<(), Code> {
        Ok(())
    }
}

fn table(domain: DomainKind, action: Action, sensor: Sensor, data: &[u8], rig: &[u8]) -> Vec<u8> {
    let nodes = [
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
    let mut out = vec![0; encoded_len_bound(&parts)];
    let n = write(&parts, &mut out).unwrap();
    out.truncate(n);
    out
}

#[test]
fn a_plan_without_the_section_its_domain_needs_is_refused() {
    let squeeze = Action::Squeeze { angle: 0.5 };
    let separation = Sensor::Separation { bins: 2, first: 0 };
    let t = encode_threshold(20_000, 20.0);
    let plan = table(DomainKind::Squeeze, squeeze, separation, &t, &[]);
    assert_eq!(boot(&plan, &Lax, &[]).unwrap_err(), Code::BadRigConfig);
    let tilt = Action::Tilt { azimuth: 1.0 };
    let plan = table(DomainKind::Tray, tilt, Sensor::Beam { index: 0 }, &[], &[]);
    assert_eq!(boot(&plan, &Lax, &[]).unwrap_err(), Code::BadRigConfig);
    // A finite plan needs none.
    let finite = Action::Finite { index: 0 };
    let readings = Sensor::Finite {
        index: 0,
        readings: 2,
    };
    let plan = table(DomainKind::Finite, finite, readings, &[], &[]);
    assert!(boot(&plan, &Lax, &[]).is_ok());
}

/// The relabelled table: squeeze records under a finite header.
#[test]
fn squeeze_records_under_a_finite_header_are_refused() {
    let squeeze = Action::Squeeze { angle: 0.5 };
    let separation = Sensor::Separation { bins: 2, first: 0 };
    let plan = table(DomainKind::Finite, squeeze, separation, &[], &[]);
    assert_eq!(boot(&plan, &Lax, &[]).unwrap_err(), Code::ForeignRecord);
}
