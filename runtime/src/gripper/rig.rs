//! The gripper rig (feature `gripper`): a squeeze plan's `Squeeze`, `Open`
//! and `Separation` records as requests to a parallel-jaw gripper over CAN
//! (`embedded_can::nb::Can`, which bxcan and socketcan both implement).
//!
//! Each request has a timeout and, until the gripper accepts it, a bounded
//! number of retries with the same sequence number (the gripper answers a
//! repeated number again without acting again, so a retry is safe). A
//! motion is accepted, then done. While it waits the rig sends its own
//! heartbeat and watches the gripper's (and before its first request waits
//! for the gripper's first heartbeat). Frames of other nodes are ignored;
//! a late answer to one of the two requests before is passed over.
//! Everything else that does not fit is a typed fault ([`GripperError`]).
//!
//! The safe state is *stop and hold*: the jaws stop where they are, so a
//! held part is not dropped (an opening gripper would let it fall). The rig
//! sends STOP and waits briefly for it to be done.

use super::frame::{self, Command, Message, NodeId, Reply};
use super::GripperConfig;
use crate::clock::Clock;
use crate::code::{Code, RigError};
use crate::exec::Rig;
use crate::table::{Action, Reading, Sensor};
use embedded_can::nb::Can;
use embedded_can::{Frame, Id, StandardId};

/// How long the rig waits, and how often it repeats itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timing {
    /// For a request to be accepted (a motion) or answered (a reading).
    pub answer_ms: u32,
    /// Times a request is sent again when no answer comes.
    pub retries: u8,
    /// For a motion to be done once accepted.
    pub motion_ms: u32,
    /// Between the rig's own heartbeats.
    pub heartbeat_ms: u32,
    /// Without a gripper heartbeat for this long, the gripper is lost.
    pub heartbeat_timeout_ms: u32,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            answer_ms: 100,
            retries: 2,
            motion_ms: 3_000,
            heartbeat_ms: 100,
            heartbeat_timeout_ms: 350,
        }
    }
}

/// What the gripper is: its encoder and its wrist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    pub counts_per_mm: f32,
    /// The widest the jaws open: readings beyond are out of range.
    pub max_width_mm: f32,
    pub wrist_min_deg: f32,
    pub wrist_max_deg: f32,
}

impl Calibration {
    /// Checks a squeeze plan's rig section: it must decode
    /// ([`Code::BadRigConfig`]), be for this encoder calibration
    /// ([`Code::WrongCalibration`]) and ask no more of the wrist than it has.
    pub fn check(&self, rig: &[u8]) -> Result<(), Code> {
        let c = GripperConfig::decode(rig).ok_or(Code::BadRigConfig)?;
        if (c.counts_per_mm - self.counts_per_mm).abs() > 1e-6 * self.counts_per_mm {
            return Err(Code::WrongCalibration);
        }
        if c.wrist_min_deg < self.wrist_min_deg || c.wrist_max_deg > self.wrist_max_deg {
            return Err(Code::BadRigConfig);
        }
        Ok(())
    }

    fn reaches(&self, radians: f32) -> bool {
        let deg = radians * (180.0 / core::f32::consts::PI);
        deg >= self.wrist_min_deg && deg <= self.wrist_max_deg
    }
}

/// Why the gripper rig failed; each has its fault code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GripperError {
    /// No answer, even after the retries.
    Timeout {
        op: u8,
    },
    /// An answer with another request's sequence number.
    WrongSequence {
        expected: u8,
        got: u8,
    },
    /// An answer of another kind than the request asks for.
    WrongReply {
        op: u8,
        got: u8,
    },
    /// A frame on the gripper's identifiers that does not decode (a DLC
    /// or field the protocol does not have).
    BadFrame {
        id: u16,
    },
    /// An encoder value outside the jaws' travel, or marked invalid.
    OutOfRange {
        counts: i32,
    },
    /// The gripper sent a fault (its code), or refused a command.
    Gripper {
        code: u8,
    },
    HeartbeatLost,
    /// A squeeze closed on nothing.
    NoContact,
    /// A record this rig does not execute.
    NotForRig,
    /// A squeeze angle beyond the wrist's range.
    BeyondLimit,
    /// The CAN controller failed.
    Bus(embedded_can::ErrorKind),
}

impl RigError for GripperError {
    fn code(&self) -> Code {
        match self {
            GripperError::Timeout { .. } => Code::Timeout,
            GripperError::WrongSequence { .. } => Code::WrongSequence,
            GripperError::WrongReply { .. } => Code::WrongReply,
            GripperError::BadFrame { .. } => Code::BadFrame,
            GripperError::OutOfRange { .. } => Code::OutOfRange,
            GripperError::Gripper { .. } => Code::GripperFault,
            GripperError::HeartbeatLost => Code::HeartbeatLost,
            GripperError::NoContact => Code::NoContact,
            GripperError::NotForRig => Code::NotForRig,
            GripperError::BeyondLimit => Code::BeyondLimit,
            GripperError::Bus(_) => Code::IoError,
        }
    }
}

/// What one receive gave.
#[derive(Clone, Copy)]
enum Polled {
    /// The bus was empty.
    Nothing,
    /// A frame for someone else, or a heartbeat.
    Other,
    Reply(Reply),
}

/// The controller's side of one gripper.
pub struct GripperRig<C, K> {
    can: C,
    clock: K,
    node: NodeId,
    /// The controller's own node id, for its heartbeat.
    controller: NodeId,
    calibration: Calibration,
    timing: Timing,
    seq: u8,
    /// Whether the gripper's heartbeat was ever seen.
    heard: bool,
    last_heartbeat_in: u32,
    last_heartbeat_out: Option<u32>,
    /// Going to the safe state: a lost heartbeat is already known.
    safing: bool,
}

impl<C: Can, K: Clock> GripperRig<C, K> {
    pub fn new(
        can: C,
        clock: K,
        node: NodeId,
        controller: NodeId,
        calibration: Calibration,
        timing: Timing,
    ) -> Self {
        let now = clock.now_ms();
        GripperRig {
            can,
            clock,
            node,
            controller,
            calibration,
            timing,
            seq: 0,
            heard: false,
            last_heartbeat_in: now,
            last_heartbeat_out: None,
            safing: false,
        }
    }

    /// The bus back, for whatever comes after the plan.
    pub fn release(self) -> C {
        self.can
    }

    fn send(&mut self, m: &Message) -> Result<(), GripperError> {
        let (id, data) = frame::encode(self.node, m);
        let sid = StandardId::new(id).ok_or(GripperError::NotForRig)?;
        let f = C::Frame::new(sid, &data).ok_or(GripperError::NotForRig)?;
        nb::block!(self.can.transmit(&f))
            .map(|_| ())
            .map_err(|e| GripperError::Bus(embedded_can::Error::kind(&e)))
    }

    /// The controller's heartbeat when due, and the gripper's watched.
    fn keep_alive(&mut self) -> Result<(), GripperError> {
        let now = self.clock.now_ms();
        let due = self
            .last_heartbeat_out
            .is_none_or(|t| now.wrapping_sub(t) >= self.timing.heartbeat_ms);
        if due {
            self.last_heartbeat_out = Some(now);
            let beat = Message::Heartbeat {
                node: self.controller.id(),
                state: frame::OPERATIONAL,
            };
            self.send(&beat)?;
        }
        if !self.safing
            && now.wrapping_sub(self.last_heartbeat_in) > self.timing.heartbeat_timeout_ms
        {
            return Err(GripperError::HeartbeatLost);
        }
        Ok(())
    }

    /// One received frame, if any: a reply of this gripper; its heartbeat
    /// and other nodes' traffic are taken in silently.
    fn poll(&mut self) -> Result<Polled, GripperError> {
        let f = match self.can.receive() {
            Ok(f) => f,
            Err(nb::Error::WouldBlock) => return Ok(Polled::Nothing),
            Err(nb::Error::Other(e)) => {
                return Err(GripperError::Bus(embedded_can::Error::kind(&e)))
            }
        };
        let Id::Standard(sid) = f.id() else {
            return Ok(Polled::Other);
        };
        if f.is_remote_frame() {
            return Ok(Polled::Other);
        }
        match frame::decode(self.node, sid.as_raw(), f.data()) {
            Ok(Message::Reply(r)) => Ok(Polled::Reply(r)),
            Ok(Message::Fault { code }) => Err(GripperError::Gripper { code }),
            Ok(Message::Heartbeat { node, .. }) => {
                if node == self.node.id() {
                    self.last_heartbeat_in = self.clock.now_ms();
                    self.heard = true;
                }
                Ok(Polled::Other)
            }
            // Our own commands echoed, or another controller's.
            Ok(Message::Command(_)) | Err(frame::DecodeError::Unrelated) => Ok(Polled::Other),
            Err(frame::DecodeError::BadDlc { id, .. } | frame::DecodeError::BadField { id }) => {
                // Only the gripper's own frames can be wrong; a bad
                // heartbeat of another node is someone else's business.
                if id == self.node.reply() || id == self.node.fault() || id == self.node.heartbeat()
                {
                    Err(GripperError::BadFrame { id })
                } else {
                    Ok(Polled::Other)
                }
            }
        }
    }

    /// The next reply to request (`op`, `seq`) within `timeout_ms`; `None`
    /// if none came.
    fn wait(&mut self, op: u8, seq: u8, timeout_ms: u32) -> Result<Option<Reply>, GripperError> {
        let start = self.clock.now_ms();
        loop {
            self.keep_alive()?;
            let polled = self.poll()?;
            match polled {
                Polled::Reply(r) if r.seq() == seq && r.op() == op => return Ok(Some(r)),
                Polled::Reply(r) if r.seq() == seq => {
                    return Err(GripperError::WrongReply { op, got: r.op() })
                }
                // A late answer to one of the two requests before.
                Polled::Reply(r) if seq.wrapping_sub(r.seq()) <= 2 => {}
                Polled::Reply(r) => {
                    return Err(GripperError::WrongSequence {
                        expected: seq,
                        got: r.seq(),
                    })
                }
                Polled::Other | Polled::Nothing => {}
            }
            if self.clock.now_ms().wrapping_sub(start) >= timeout_ms {
                return Ok(None);
            }
            // Idle only on an empty bus: a busy one is read at full speed,
            // so the answer is not left queued behind other traffic.
            if let Polled::Nothing = polled {
                self.clock.idle();
            }
        }
    }

    /// Waits for the gripper's first heartbeat (its boot-up), at most the
    /// heartbeat timeout.
    fn await_gripper(&mut self) -> Result<(), GripperError> {
        while !self.heard {
            self.keep_alive()?;
            if let Polled::Nothing = self.poll()? {
                self.clock.idle();
            }
        }
        Ok(())
    }

    /// Sends `c` until it is answered (up to the retries); its first answer.
    fn request(&mut self, c: Command) -> Result<Reply, GripperError> {
        if !self.safing {
            self.await_gripper()?;
        }
        for _ in 0..=self.timing.retries {
            self.send(&Message::Command(c))?;
            if let Some(r) = self.wait(c.op(), c.seq(), self.timing.answer_ms)? {
                if let Reply::Rejected { code, .. } = r {
                    return Err(GripperError::Gripper { code });
                }
                return Ok(r);
            }
        }
        Err(GripperError::Timeout { op: c.op() })
    }

    fn next_seq(&mut self) -> u8 {
        self.seq = self.seq.wrapping_add(1);
        self.seq
    }

    /// A motion: accepted, then done; whether the jaws touch the part.
    fn motion(&mut self, c: Command) -> Result<bool, GripperError> {
        let (op, seq) = (c.op(), c.seq());
        let first = self.request(c)?;
        let done = match first {
            Reply::Accepted { .. } => self
                .wait(op, seq, self.timing.motion_ms)?
                .ok_or(GripperError::Timeout { op })?,
            r => r,
        };
        match done {
            Reply::Done { contact, .. } => Ok(contact),
            Reply::Rejected { code, .. } => Err(GripperError::Gripper { code }),
            r => Err(GripperError::WrongReply { op, got: r.op() }),
        }
    }
}

impl<C: Can, K: Clock> Rig for GripperRig<C, K> {
    type Error = GripperError;

    fn act(&mut self, action: Action) -> Result<(), GripperError> {
        match action {
            Action::Squeeze { angle } => {
                if !self.calibration.reaches(angle) {
                    return Err(GripperError::BeyondLimit);
                }
                let angle_mdeg = frame::angle_mdeg(angle).ok_or(GripperError::BeyondLimit)?;
                let seq = self.next_seq();
                match self.motion(Command::Squeeze { seq, angle_mdeg })? {
                    true => Ok(()),
                    false => Err(GripperError::NoContact),
                }
            }
            Action::Open => {
                let seq = self.next_seq();
                self.motion(Command::Open { seq }).map(|_| ())
            }
            Action::Finite { .. } | Action::Tilt { .. } | Action::MoveBeam { .. } => {
                Err(GripperError::NotForRig)
            }
        }
    }

    fn sense(&mut self, sensor: Sensor) -> Result<Reading, GripperError> {
        let Sensor::Separation { .. } = sensor else {
            return Err(GripperError::NotForRig);
        };
        let seq = self.next_seq();
        let r = self.request(Command::Read { seq })?;
        let Reply::Separation { valid, counts, .. } = r else {
            return Err(GripperError::WrongReply {
                op: frame::READ,
                got: r.op(),
            });
        };
        let max = self.calibration.max_width_mm * self.calibration.counts_per_mm;
        if !valid || counts < 0 || counts as f32 > max {
            return Err(GripperError::OutOfRange { counts });
        }
        Ok(counts)
    }

    /// Stop and hold (see the module doc). A gripper that stays silent
    /// leaves it unconfirmed: an error.
    fn safe_state(&mut self) -> Result<(), GripperError> {
        let seq = self.next_seq();
        self.safing = true;
        let r = self.motion(Command::Stop { seq }).map(|_| ());
        self.safing = false;
        r
    }
}
