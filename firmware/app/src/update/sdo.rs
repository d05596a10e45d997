//! The update's frames on CAN, after CANopen's SDO block download (CiA
//! 301): the host (client) sends on `0x600 + c`, the controller (server,
//! node `c`) answers on `0x580 + c`, 8 data bytes each. Layouts and
//! exchanges: `docs/can-protocol.md`, "Plan updates".
//!
//! Unlike CiA 301, a segment's first byte is only its number (1 to 127,
//! bit 7 clear) and every other request's has bit 7 set, so that a frame
//! decodes the same whatever the transfer's state: a second host's
//! initiate in the middle of a block is seen as one, and refused.

/// The object the plan goes to: CiA 302's program data, sub-index 1.
pub const INDEX: u16 = 0x1F50;
pub const SUB: u8 = 1;
/// Segments per block.
pub const BLOCK: u8 = 32;
/// Data bytes per segment.
pub const SEGMENT: usize = 7;

pub fn request_id(node: u8) -> u16 {
    0x600 + u16::from(node)
}

pub fn response_id(node: u8) -> u16 {
    0x580 + u16::from(node)
}

/// CANopen's heartbeat (NMT error control): `0x700 + c`, one byte, the
/// node's state; pre-operational while it serves updates between runs.
pub fn heartbeat_id(node: u8) -> u16 {
    0x700 + u16::from(node)
}
pub const PRE_OPERATIONAL: u8 = 0x7F;

const INITIATE: u8 = 0xC6;
const END: u8 = 0xC1;
const STATUS: u8 = 0x90;
const ABORT: u8 = 0x80;
const READY: u8 = 0xA4;
const ACK: u8 = 0xA2;
const DONE: u8 = 0xA1;
const STATE: u8 = 0x91;

/// Host to controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Request {
    /// Begin an update of `size` bytes (below 2^24); `token` tells this
    /// host's transfer from another's.
    Initiate { size: u32, token: u8 },
    /// Segment `seq` (1 to [`BLOCK`]) of the block in progress.
    Segment { seq: u8, data: [u8; SEGMENT] },
    /// Every byte sent: their CRC-32; check and switch.
    End { crc: u32, token: u8 },
    /// Which plan is in force.
    Status,
    /// The host gives up its transfer.
    Abort { token: u8 },
}

/// Controller to host.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Response {
    /// The slot is erased: send blocks of `block` segments.
    Ready { block: u8, token: u8 },
    /// The block's segments up to `ackseq` arrived in order; the next
    /// block starts at byte `next`.
    BlockAck { ackseq: u8, token: u8, next: u32 },
    /// The plan passed every check and is in force.
    Done { token: u8, plan_id: u32 },
    /// Transfer `token` refused or abandoned, with a fault code.
    Aborted { token: u8, code: u8 },
    /// What is in force: its slot, its id (0 for none), the code it was
    /// refused with and the one the other slot was (0 for none).
    State {
        slot: u8,
        plan_id: u32,
        refused: u8,
        fell_back: u8,
    },
}

fn word(b: &[u8; 8], at: usize) -> u32 {
    let mut w = [0u8; 4];
    for (i, x) in w.iter_mut().enumerate() {
        *x = b.get(at + i).copied().unwrap_or(0);
    }
    u32::from_le_bytes(w)
}

fn put(b: &mut [u8; 8], at: usize, w: u32) {
    for (i, x) in w.to_le_bytes().into_iter().enumerate() {
        if let Some(slot) = b.get_mut(at + i) {
            *slot = x;
        }
    }
}

const IDX_LO: u8 = (INDEX & 0xFF) as u8;
const IDX_HI: u8 = (INDEX >> 8) as u8;

impl Request {
    pub fn encode(&self) -> [u8; 8] {
        match *self {
            Request::Initiate { size, token } => {
                let [s0, s1, s2, _] = size.to_le_bytes();
                [INITIATE, IDX_LO, IDX_HI, SUB, s0, s1, s2, token]
            }
            Request::Segment { seq, data } => {
                let [d0, d1, d2, d3, d4, d5, d6] = data;
                [seq & 0x7F, d0, d1, d2, d3, d4, d5, d6]
            }
            Request::End { crc, token } => {
                let [c0, c1, c2, c3] = crc.to_le_bytes();
                [END, c0, c1, c2, c3, token, 0, 0]
            }
            Request::Status => [STATUS, IDX_LO, IDX_HI, SUB, 0, 0, 0, 0],
            Request::Abort { token } => [ABORT, IDX_LO, IDX_HI, SUB, 0, token, 0, 0],
        }
    }

    /// The request in a frame's data; `None` for one of another length,
    /// opcode or object (a bad frame).
    pub fn decode(data: &[u8]) -> Option<Request> {
        let b: &[u8; 8] = data.try_into().ok()?;
        let ours = b.get(1..4) == Some(&[IDX_LO, IDX_HI, SUB]);
        match b[0] {
            s @ 1..=0x7F => {
                let [_, d0, d1, d2, d3, d4, d5, d6] = *b;
                Some(Request::Segment {
                    seq: s,
                    data: [d0, d1, d2, d3, d4, d5, d6],
                })
            }
            INITIATE if ours => Some(Request::Initiate {
                size: word(b, 4) & 0x00FF_FFFF,
                token: b[7],
            }),
            END => Some(Request::End {
                crc: word(b, 1),
                token: b[5],
            }),
            STATUS if ours => Some(Request::Status),
            ABORT if ours => Some(Request::Abort { token: b[5] }),
            _ => None,
        }
    }
}

impl Response {
    pub fn encode(&self) -> [u8; 8] {
        match *self {
            Response::Ready { block, token } => [READY, IDX_LO, IDX_HI, SUB, block, token, 0, 0],
            Response::BlockAck {
                ackseq,
                token,
                next,
            } => {
                let mut b = [ACK, ackseq, BLOCK, token, 0, 0, 0, 0];
                put(&mut b, 4, next);
                b
            }
            Response::Done { token, plan_id } => {
                let mut b = [DONE, token, 0, 0, 0, 0, 0, 0];
                put(&mut b, 4, plan_id);
                b
            }
            // The abort code reads 0x0800TTCC: class 08 (CiA 301's "data
            // cannot be transferred"), the transfer's token, the fault code.
            Response::Aborted { token, code } => [ABORT, IDX_LO, IDX_HI, SUB, code, token, 0, 0x08],
            Response::State {
                slot,
                plan_id,
                refused,
                fell_back,
            } => {
                let mut b = [STATE, slot, refused, fell_back, 0, 0, 0, 0];
                put(&mut b, 4, plan_id);
                b
            }
        }
    }

    pub fn decode(data: &[u8]) -> Option<Response> {
        let b: &[u8; 8] = data.try_into().ok()?;
        let ours = b.get(1..4) == Some(&[IDX_LO, IDX_HI, SUB]);
        match b[0] {
            READY if ours => Some(Response::Ready {
                block: b[4],
                token: b[5],
            }),
            ACK => Some(Response::BlockAck {
                ackseq: b[1],
                token: b[3],
                next: word(b, 4),
            }),
            DONE => Some(Response::Done {
                token: b[1],
                plan_id: word(b, 4),
            }),
            ABORT if ours => Some(Response::Aborted {
                token: b[5],
                code: b[4],
            }),
            STATE => Some(Response::State {
                slot: b[1],
                refused: b[2],
                fell_back: b[3],
                plan_id: word(b, 4),
            }),
            _ => None,
        }
    }
}
