//! The controller's side of an update over CAN ([`sdo`]'s frames): blocks
//! of segments gathered in RAM and written once in order, so that a block
//! sent again never writes flash twice; a block acknowledged up to its
//! last segment in order; the CRC-32 of every byte checked at the end,
//! then the plan as [`Update::commit`] checks it.

use super::sdo::{self, Request, Response, BLOCK, SEGMENT};
use super::Update;
use crate::board::Board;
use crate::store::{Mapped, Store};
use embedded_can::nb::Can;
use embedded_can::{ErrorKind, Frame, Id, StandardId};
use embedded_hal_nb::nb;
use embedded_storage::nor_flash::NorFlash;
use gwn_runtime::table::crc32;
use gwn_runtime::{Clock, Code};

const BLOCK_BYTES: usize = BLOCK as usize * SEGMENT;

/// A transfer in progress.
struct Rx {
    update: Update,
    token: u8,
    /// The block being gathered, from byte `update.received`.
    block: heapless::Vec<u8, BLOCK_BYTES>,
    /// The last segment of the block received in order (0: none).
    seq: u8,
    /// When its last frame came.
    heard_ms: u32,
}

/// The update server of a controller with node id `node`.
pub struct CanServer {
    pub node: u8,
    /// Send the node's heartbeat this often (ms) while serving, so that a
    /// device watching it (the gripper) does not take the controller for
    /// lost between runs.
    pub heartbeat_ms: Option<u32>,
    last_beat: Option<u32>,
    rx: Option<Rx>,
}

impl CanServer {
    pub fn new(node: u8) -> CanServer {
        CanServer {
            node,
            heartbeat_ms: None,
            last_beat: None,
            rx: None,
        }
    }

    /// Whether the heartbeat is due at `now_ms` (and from then, sent).
    fn beat(&mut self, now_ms: u32) -> bool {
        let Some(period) = self.heartbeat_ms else {
            return false;
        };
        let due = self
            .last_beat
            .is_none_or(|t| now_ms.wrapping_sub(t) >= period);
        if due {
            self.last_beat = Some(now_ms);
        }
        due
    }

    /// Whether a transfer is in progress.
    pub fn busy(&self) -> bool {
        self.rx.is_some()
    }

    /// Takes one request (a frame's data on [`sdo::request_id`]) at
    /// `now_ms`; the answer to send, if any. A frame that does not decode
    /// is passed over.
    pub fn request<F: NorFlash + Mapped, B: Board>(
        &mut self,
        store: &mut Store<'_, F>,
        board: &B,
        data: &[u8],
        now_ms: u32,
    ) -> Option<Response> {
        let req = Request::decode(data)?;
        if let Some(rx) = self.rx.as_mut() {
            rx.heard_ms = now_ms;
        }
        match req {
            Request::Initiate { size, token } => Some(self.initiate(store, size, token, now_ms)),
            Request::Segment { seq, data } => self.segment(store, seq, &data),
            Request::End { crc, token } => Some(self.end(store, board, crc, token)),
            Request::Status => Some(state(store, board)),
            Request::Abort { token } => {
                if self.rx.as_ref().is_some_and(|r| r.token == token) {
                    self.rx = None;
                }
                None
            }
        }
    }

    /// Abandons a transfer whose host has said nothing for `idle_ms`.
    pub fn tick(&mut self, now_ms: u32, idle_ms: u32) -> Option<Response> {
        let rx = self.rx.as_ref()?;
        if now_ms.wrapping_sub(rx.heard_ms) < idle_ms {
            return None;
        }
        let token = rx.token;
        self.rx = None;
        Some(Response::Aborted {
            token,
            code: Code::Timeout.number(),
        })
    }

    fn initiate<F: NorFlash + Mapped>(
        &mut self,
        store: &mut Store<'_, F>,
        size: u32,
        token: u8,
        now_ms: u32,
    ) -> Response {
        if self.rx.as_ref().is_some_and(|r| r.token != token) {
            let code = Code::UpdateBusy.number();
            return Response::Aborted { token, code };
        }
        // This host's again before any segment (its answer lost, or sent
        // again while a slow erase ran): the slot is erased, ready again.
        if let Some(rx) = self
            .rx
            .as_mut()
            .filter(|r| r.update.size == size && r.update.received == 0 && r.seq == 0)
        {
            rx.heard_ms = now_ms;
            return Response::Ready {
                block: BLOCK,
                token,
            };
        }
        // A first initiate, or this host's again mid-transfer: begin.
        self.rx = None;
        match Update::begin(store, u32::from(token), size) {
            Ok(update) => {
                self.rx = Some(Rx {
                    update,
                    token,
                    block: heapless::Vec::new(),
                    seq: 0,
                    heard_ms: now_ms,
                });
                Response::Ready {
                    block: BLOCK,
                    token,
                }
            }
            Err(code) => Response::Aborted {
                token,
                code: code.number(),
            },
        }
    }

    fn segment<F: NorFlash + Mapped>(
        &mut self,
        store: &mut Store<'_, F>,
        seq: u8,
        data: &[u8; SEGMENT],
    ) -> Option<Response> {
        let rx = self.rx.as_mut()?;
        let start = rx.update.received;
        let left = rx.update.size.saturating_sub(start) as usize;
        // The block's last segment: a full block, or the end of the data.
        let last = left.div_ceil(SEGMENT).min(usize::from(BLOCK)) as u8;
        if seq == 1 {
            // The block again from its start (its answer was lost).
            rx.block.clear();
            rx.seq = 0;
        }
        if seq == rx.seq + 1 && seq <= last {
            let room = left.saturating_sub(rx.block.len()).min(SEGMENT);
            let _ = rx.block.extend_from_slice(data.get(..room).unwrap_or(&[]));
            rx.seq = seq;
        }
        if seq != last {
            return None;
        }
        // The end of the block: write what came in order, say how far.
        // Short of the end, only whole write granules: the rest comes again.
        let token = rx.token;
        let ackseq = rx.seq;
        if start as usize + rx.block.len() < rx.update.size as usize {
            rx.block
                .truncate(rx.block.len() / F::WRITE_SIZE * F::WRITE_SIZE);
        }
        if !rx.block.is_empty() {
            if let Err(code) = rx.update.chunk(store, start, &rx.block) {
                self.rx = None;
                let code = code.number();
                return Some(Response::Aborted { token, code });
            }
        }
        rx.block.clear();
        rx.seq = 0;
        Some(Response::BlockAck {
            ackseq,
            token,
            next: rx.update.received,
        })
    }

    fn end<F: NorFlash + Mapped, B: Board>(
        &mut self,
        store: &mut Store<'_, F>,
        board: &B,
        crc: u32,
        token: u8,
    ) -> Response {
        let Some(rx) = self.rx.take_if(|r| r.token == token) else {
            let code = match self.rx {
                Some(_) => Code::UpdateBusy,
                None => Code::Incomplete,
            };
            return Response::Aborted {
                token,
                code: code.number(),
            };
        };
        let u = rx.update;
        let written = store.slot(u.slot).get(..u.received as usize).unwrap_or(&[]);
        let result = if u.received == u.size && crc32(written) != crc {
            Err(Code::CrcMismatch)
        } else {
            u.commit(store, board)
        };
        match result {
            Ok(s) => Response::Done {
                token,
                plan_id: s.plan_id,
            },
            Err(code) => Response::Aborted {
                token,
                code: code.number(),
            },
        }
    }
}

/// The [`Response::State`] of what is in force.
pub fn state<F: NorFlash + Mapped, B: Board>(store: &Store<'_, F>, board: &B) -> Response {
    let slot = store.active();
    let (plan_id, refused) = match store.open(slot, board, None) {
        Ok(o) => (o.plan.id(), 0),
        Err(c) => (0, c.number()),
    };
    let fell_back = store
        .record()
        .filter(|r| r.flags & crate::store::journal::FELL_BACK != 0)
        .map_or(0, |r| r.refused);
    Response::State {
        slot,
        plan_id,
        refused,
        fell_back,
    }
}

/// Serves updates on `can` as node `server.node` until `stop` says so:
/// other identifiers, extended and remote frames are passed over; a
/// transfer whose host is silent for `idle_ms` is abandoned; the node's
/// heartbeat goes out every [`CanServer::heartbeat_ms`], if set. A
/// receive overrun (frames lost) is passed over; any other bus error ends
/// it with [`Code::IoError`]. `stop` sees every answer sent (a host build
/// saves its flash on DONE).
pub fn serve_can<C: Can, F: NorFlash + Mapped, B: Board, K: Clock>(
    can: &mut C,
    server: &mut CanServer,
    store: &mut Store<'_, F>,
    (board, clock): (&B, &mut K),
    idle_ms: u32,
    mut stop: impl FnMut(&Store<'_, F>, Option<Response>) -> bool,
) -> Result<(), Code> {
    let request = sdo::request_id(server.node);
    let response = StandardId::new(sdo::response_id(server.node)).ok_or(Code::BadRigConfig)?;
    let heartbeat = StandardId::new(sdo::heartbeat_id(server.node)).ok_or(Code::BadRigConfig)?;
    loop {
        let answer = match can.receive() {
            Ok(f)
                if !f.is_remote_frame()
                    && f.id()
                        == Id::Standard(StandardId::new(request).ok_or(Code::BadRigConfig)?) =>
            {
                server.request(store, board, f.data(), clock.now_ms())
            }
            Ok(_) => None,
            Err(nb::Error::WouldBlock) => {
                let a = server.tick(clock.now_ms(), idle_ms);
                if a.is_none() {
                    clock.idle();
                }
                a
            }
            // A receive FIFO that overran (bxcan's, while the CPU stalled
            // on a flash erase): frames were lost, which retries mend.
            Err(nb::Error::Other(e)) if embedded_can::Error::kind(&e) == ErrorKind::Overrun => None,
            Err(nb::Error::Other(_)) => return Err(Code::IoError),
        };
        if let Some(a) = answer {
            let frame = C::Frame::new(response, &a.encode()).ok_or(Code::BadFrame)?;
            send(can, clock, &frame)?;
        }
        if server.beat(clock.now_ms()) {
            let frame = C::Frame::new(heartbeat, &[sdo::PRE_OPERATIONAL]).ok_or(Code::BadFrame)?;
            send(can, clock, &frame)?;
        }
        if stop(store, answer) {
            return Ok(());
        }
    }
}

/// Sends `frame`; a full transmit queue: waits for room rather than lose it.
fn send<C: Can, K: Clock>(can: &mut C, clock: &mut K, frame: &C::Frame) -> Result<(), Code> {
    loop {
        match can.transmit(frame) {
            Ok(_) => return Ok(()),
            Err(nb::Error::WouldBlock) => clock.idle(),
            Err(nb::Error::Other(_)) => return Err(Code::IoError),
        }
    }
}
