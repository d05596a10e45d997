//! The gripper rig on a busy bus, with a clock that moves only while the
//! rig idles: every answer arrives behind a burst of other nodes' traffic,
//! as on a loaded bus or a socket that has fallen behind. The rig must read
//! a busy bus at full speed and idle only when it is empty; otherwise each
//! frame ahead of the answer costs an idle period and the answer times out.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use embedded_can::{Frame as _, StandardId};
use gwn_runtime::gripper::frame::{self, Command, Message, NodeId, Reply};
use gwn_runtime::gripper::{Calibration, GripperRig, Timing};
use gwn_runtime::{Action, Clock, Rig, Sensor};
use std::cell::Cell;
use std::collections::VecDeque;
use std::rc::Rc;

mod common;
use common::can::{NoError, TestFrame};

/// Frames of others ahead of each answer.
const BURST: usize = 2_000;

/// Milliseconds that pass only in `idle`, one each.
#[derive(Clone)]
struct IdleClock(Rc<Cell<u32>>);

impl Clock for IdleClock {
    fn now_ms(&self) -> u32 {
        self.0.get()
    }
    fn idle(&mut self) {
        self.0.set(self.0.get() + 1);
    }
}

/// A gripper whose every answer comes after `BURST` frames of others, and
/// whose heartbeat is among them.
struct Busy {
    gripper: NodeId,
    queue: VecDeque<TestFrame>,
    commands: usize,
}

fn frame(node: NodeId, m: &Message) -> TestFrame {
    let (id, data) = frame::encode(node, m);
    TestFrame::new(StandardId::new(id).unwrap(), &data).unwrap()
}

impl Busy {
    fn beat(&self) -> TestFrame {
        frame(
            self.gripper,
            &Message::Heartbeat {
                node: self.gripper.id(),
                state: frame::OPERATIONAL,
            },
        )
    }
}

impl embedded_can::nb::Can for Busy {
    type Frame = TestFrame;
    type Error = NoError;
    fn transmit(&mut self, f: &TestFrame) -> nb::Result<Option<TestFrame>, NoError> {
        let Ok(Message::Command(c)) = frame::decode(self.gripper, f.id, &f.data) else {
            return Ok(None);
        };
        self.commands += 1;
        for k in 0..BURST {
            let other = match k % 3 {
                0 => TestFrame::new(StandardId::new(0x123).unwrap(), &[k as u8]).unwrap(),
                // Another gripper's reply and heartbeat.
                1 => frame(
                    NodeId::new(0x11).unwrap(),
                    &Message::Reply(Reply::Accepted {
                        op: frame::SQUEEZE,
                        seq: c.seq(),
                    }),
                ),
                _ => self.beat(),
            };
            self.queue.push_back(other);
        }
        let (op, seq) = (c.op(), c.seq());
        let replies = match c {
            Command::Squeeze { .. } | Command::Open { .. } => vec![
                Reply::Accepted { op, seq },
                Reply::Done {
                    op,
                    seq,
                    contact: op == frame::SQUEEZE,
                },
            ],
            Command::Read { .. } => vec![Reply::Separation {
                seq,
                valid: true,
                counts: 52_000,
            }],
            Command::Stop { .. } | Command::Clear { .. } => vec![Reply::Done {
                op,
                seq,
                contact: false,
            }],
        };
        for r in replies {
            self.queue
                .push_back(frame(self.gripper, &Message::Reply(r)));
        }
        Ok(None)
    }
    fn receive(&mut self) -> nb::Result<TestFrame, NoError> {
        self.queue.pop_front().ok_or(nb::Error::WouldBlock)
    }
}

#[test]
fn answers_behind_a_burst_of_traffic_are_read_in_time() {
    let gripper = NodeId::new(0x10).unwrap();
    let mut bus = Busy {
        gripper,
        queue: VecDeque::new(),
        commands: 0,
    };
    bus.queue.push_back(bus.beat());
    let time = Rc::new(Cell::new(0));
    let calibration = Calibration {
        counts_per_mm: 1000.0,
        max_width_mm: 200.0,
        wrist_min_deg: 0.0,
        wrist_max_deg: 180.0,
    };
    let mut rig = GripperRig::new(
        bus,
        IdleClock(time.clone()),
        gripper,
        NodeId::new(0x01).unwrap(),
        calibration,
        Timing::default(),
    );
    assert_eq!(rig.act(Action::Squeeze { angle: 0.5 }), Ok(()));
    let separation = Sensor::Separation { bins: 2, first: 0 };
    assert_eq!(rig.sense(separation), Ok(52_000));
    assert_eq!(rig.act(Action::Open), Ok(()));
    assert_eq!(rig.safe_state(), Ok(()));
    // No retry was needed, and no time passed while frames waited.
    let bus = rig.release();
    assert_eq!(bus.commands, 4);
    assert!(time.get() < 10, "{} ms idled", time.get());
}
