//! The table loader, `Plan::parse` (and `Plan::from_region`, which flash
//! goes through): it promises never to panic. The input is tried as it is,
//! then with its last four bytes set to the CRC of the rest, so that the
//! fuzzer gets past the CRC check to the header, records and edges; a plan
//! that loads is then walked as the executor walks it.
#![no_main]

use gwn_runtime::table::crc32;
use gwn_runtime::{Node, Plan};
use libfuzzer_sys::fuzz_target;

fn walk(plan: &Plan) {
    let _ = (plan.id(), plan.domain(), plan.root(), plan.max_depth());
    let _ = (plan.data(), plan.rig_config(), plan.goal_count());
    for i in 0..plan.action_count() {
        let _ = plan.action(i);
    }
    for i in 0..plan.node_count() {
        if let Some(Node::Sense { sensor, first_edge }) = plan.node(i) {
            let Some(s) = plan.sensor(sensor) else {
                continue;
            };
            for b in 0..s.branches() {
                let _ = plan.child(first_edge, b);
            }
            for raw in [i32::MIN, -1, 0, 1, 2, 255, 256, i32::MAX] {
                let _ = plan.branch(s, raw);
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    if let Ok(plan) = Plan::parse(data) {
        walk(&plan);
    }
    let _ = Plan::from_region(data);
    if let Some(body_len) = data.len().checked_sub(4) {
        let mut fixed = data.to_vec();
        let crc = crc32(&fixed[..body_len]).to_le_bytes();
        fixed[body_len..].copy_from_slice(&crc);
        if let Ok(plan) = Plan::parse(&fixed) {
            walk(&plan);
        }
    }
});
