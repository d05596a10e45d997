//! The gripper's side of the protocol (feature `gripper`): what a real
//! gripper does, for simulators (`gwn gripper-sim`) and tests. It answers
//! each command on its node, a motion twice (accepted, then done), a
//! repeated sequence number again from memory without acting, sends its
//! heartbeat, and stops with a fault (an emergency frame) when the
//! controller's heartbeat stops. The jaws and the part are a
//! [`Mechanism`].

use super::frame::{self, Command, Message, NodeId, Reply};
use crate::clock::Clock;
use crate::code::Code;
use embedded_can::nb::Can;
use embedded_can::{Frame, Id, StandardId};

/// The jaws and the wrist, and the part between them.
pub trait Mechanism {
    /// Turns the wrist to `radians` and closes; whether the jaws end on the
    /// part.
    fn squeeze(&mut self, radians: f32) -> bool;
    fn open(&mut self);
    /// The finger separation in encoder counts; `None` when the jaws are
    /// open.
    fn separation(&mut self) -> Option<i32>;
    /// Stops where the jaws are.
    fn stop(&mut self) {}
}

/// A gripper on the bus.
pub struct Device<C, K, M> {
    can: C,
    clock: K,
    node: NodeId,
    /// The controller whose heartbeat the gripper watches.
    controller: NodeId,
    pub mechanism: M,
    /// The last command acted on, and what was answered.
    last: Option<(u8, u8, heapless::Vec<Reply, 2>)>,
    /// A latched fault: motions are refused until CLEAR.
    fault: Option<Code>,
    heartbeat_ms: u32,
    /// Without a controller heartbeat for this long, it is lost (`None`:
    /// not watched).
    watch_ms: Option<u32>,
    last_heartbeat_out: Option<u32>,
    last_heartbeat_in: Option<u32>,
    /// Heartbeats stopped (fault injection).
    pub mute_heartbeat: bool,
    /// How long a motion takes: its `Done` follows `Accepted` this much
    /// later, heartbeats going on meanwhile.
    pub motion_ms: u32,
    /// A motion's `Done`, due at the time given.
    pending: Option<(u32, Reply)>,
}

impl<C: Can, K: Clock, M: Mechanism> Device<C, K, M> {
    pub fn new(
        can: C,
        clock: K,
        node: NodeId,
        controller: NodeId,
        mechanism: M,
        heartbeat_ms: u32,
        watch_ms: Option<u32>,
    ) -> Self {
        Device {
            can,
            clock,
            node,
            controller,
            mechanism,
            last: None,
            fault: None,
            heartbeat_ms,
            watch_ms,
            last_heartbeat_out: None,
            last_heartbeat_in: None,
            mute_heartbeat: false,
            motion_ms: 0,
            pending: None,
        }
    }

    pub fn fault(&self) -> Option<Code> {
        self.fault
    }

    /// The bus, for a simulator's own mischief.
    pub fn can_mut(&mut self) -> &mut C {
        &mut self.can
    }

    fn send(&mut self, m: &Message) -> Result<(), C::Error> {
        let (id, data) = frame::encode(self.node, m);
        let Some(sid) = StandardId::new(id) else {
            return Ok(());
        };
        match C::Frame::new(sid, &data) {
            Some(f) => nb::block!(self.can.transmit(&f)).map(|_| ()),
            None => Ok(()),
        }
    }

    /// Latches `code`, stops, and says so on the emergency identifier.
    pub fn raise(&mut self, code: Code) -> Result<(), C::Error> {
        self.fault = Some(code);
        self.mechanism.stop();
        self.send(&Message::Fault {
            code: code.number(),
        })
    }

    /// Handles everything that has arrived and keeps the heartbeats; call
    /// it often. Returns the last command acted on (for logs).
    pub fn poll(&mut self) -> Result<Option<Command>, C::Error> {
        let mut last = None;
        while let Some(handled) = self.poll_one()? {
            last = handled.or(last);
        }
        Ok(last)
    }

    /// One received frame: `None` when there was none, else the command it
    /// was, if any.
    fn poll_one(&mut self) -> Result<Option<Option<Command>>, C::Error> {
        let now = self.clock.now_ms();
        let due = self
            .last_heartbeat_out
            .is_none_or(|t| now.wrapping_sub(t) >= self.heartbeat_ms);
        if due && !self.mute_heartbeat {
            self.last_heartbeat_out = Some(now);
            let state = if self.fault.is_some() {
                frame::PRE_OPERATIONAL
            } else {
                frame::OPERATIONAL
            };
            self.send(&Message::Heartbeat {
                node: self.node.id(),
                state,
            })?;
        }
        if let Some((due, r)) = self.pending {
            if now.wrapping_sub(due) < u32::MAX / 2 {
                self.pending = None;
                if let Some((_, _, replies)) = &mut self.last {
                    let _ = replies.push(r);
                }
                self.send(&Message::Reply(r))?;
            }
        }
        if let (Some(w), Some(t)) = (self.watch_ms, self.last_heartbeat_in) {
            if now.wrapping_sub(t) > w && self.fault.is_none() {
                self.raise(Code::HeartbeatLost)?;
            }
        }
        let f = match self.can.receive() {
            Ok(f) => f,
            Err(nb::Error::WouldBlock) => return Ok(None),
            Err(nb::Error::Other(e)) => return Err(e),
        };
        let Id::Standard(sid) = f.id() else {
            return Ok(Some(None));
        };
        match frame::decode(self.node, sid.as_raw(), f.data()) {
            Ok(Message::Heartbeat { node, .. }) if node == self.controller.id() => {
                self.last_heartbeat_in = Some(self.clock.now_ms());
                Ok(Some(None))
            }
            Ok(Message::Command(c)) => {
                self.command(c)?;
                Ok(Some(Some(c)))
            }
            // A broken command is the controller's to notice: no answer.
            _ => Ok(Some(None)),
        }
    }

    /// A motion's `Done`: now, or after [`Device::motion_ms`].
    fn finish(
        &mut self,
        replies: &mut heapless::Vec<Reply, 2>,
        done: Reply,
    ) -> Result<(), C::Error> {
        if self.motion_ms == 0 {
            let _ = replies.push(done);
            return self.send(&Message::Reply(done));
        }
        let due = self.clock.now_ms().wrapping_add(self.motion_ms);
        self.pending = Some((due, done));
        Ok(())
    }

    fn command(&mut self, c: Command) -> Result<(), C::Error> {
        if let Some((op, seq, replies)) = &self.last {
            if (*op, *seq) == (c.op(), c.seq()) {
                let again = replies.clone();
                for r in again {
                    self.send(&Message::Reply(r))?;
                }
                return Ok(());
            }
        }
        let (op, seq) = (c.op(), c.seq());
        let mut replies: heapless::Vec<Reply, 2> = heapless::Vec::new();
        let mut answer = |d: &mut Self, r: Reply| -> Result<(), C::Error> {
            let _ = replies.push(r);
            d.send(&Message::Reply(r))
        };
        match (c, self.fault) {
            (Command::Squeeze { .. } | Command::Open { .. }, Some(code)) => answer(
                self,
                Reply::Rejected {
                    op,
                    seq,
                    code: code.number(),
                },
            )?,
            (Command::Squeeze { angle_mdeg, .. }, None) => {
                answer(self, Reply::Accepted { op, seq })?;
                let radians = angle_mdeg as f32 * (core::f32::consts::PI / 180_000.0);
                let contact = self.mechanism.squeeze(radians);
                self.finish(&mut replies, Reply::Done { op, seq, contact })?;
            }
            (Command::Open { .. }, None) => {
                answer(self, Reply::Accepted { op, seq })?;
                self.mechanism.open();
                let done = Reply::Done {
                    op,
                    seq,
                    contact: false,
                };
                self.finish(&mut replies, done)?;
            }
            (Command::Read { .. }, _) => {
                let s = self.mechanism.separation();
                answer(
                    self,
                    Reply::Separation {
                        seq,
                        valid: s.is_some(),
                        counts: s.unwrap_or(0),
                    },
                )?;
            }
            (Command::Stop { .. }, _) => {
                // A motion under way ends here, without its `Done`.
                self.pending = None;
                self.mechanism.stop();
                answer(
                    self,
                    Reply::Done {
                        op,
                        seq,
                        contact: false,
                    },
                )?;
            }
            (Command::Clear { .. }, _) => {
                self.fault = None;
                answer(
                    self,
                    Reply::Done {
                        op,
                        seq,
                        contact: false,
                    },
                )?;
            }
        }
        self.last = Some((op, seq, replies));
        Ok(())
    }
}
