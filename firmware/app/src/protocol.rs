//! The co-simulation link between a controller and the host that plays
//! nature (`gwn emulate`).
//!
//! # Frames
//! A frame is the postcard encoding of a [`Frame`], then the CRC-32
//! (ISO-HDLC, as the plan tables use) of those bytes, little-endian, all
//! COBS-encoded and ended by a 0x00 byte. At most [`MAX_FRAME`] bytes go on
//! the wire per frame. A frame that does not decode, or whose CRC is wrong,
//! is a [`Code::BadFrame`].
//!
//! # Exchanges
//! Every frame carries a sequence number from its sender's counter. A
//! request's answer carries the request's number, so each reply is tied to
//! its request and a stale or foreign one is recognised:
//! - controller → host: [`Up::Act`] (answered by [`Down::Acted`]) and
//!   [`Up::Sense`] (answered by [`Down::Reading`]);
//! - host → controller: [`Down::Run`] (answered by [`Up::Finished`] or
//!   [`Up::Fault`]) and [`Down::Shutdown`] (answered by [`Up::Bye`]);
//! - the controller's [`Up::Boot`], [`Up::Refused`], [`Up::Safe`] and
//!   [`Up::Log`] answer nothing.
//!
//! Actions and sensors travel as their 8-byte table records. A finished
//! run says how it ended ([`Up::Finished`]'s `end`: [`END_CERTAIN`],
//! [`END_HOPEFUL`] or [`END_GIVE_UP`]) and, for a hopeful end, the leaf's
//! probability in parts per million (no floats on the wire). After a
//! give-up the controller sends [`Up::Safe`] before [`Up::Finished`], as
//! it does before a fault's [`Up::Fault`].

pub use crate::update::CHUNK;
use gwn_runtime::table::crc32;
use gwn_runtime::Code;
use serde::{de::DeserializeOwned, Deserialize, Serialize};

/// Bytes of one frame on the wire, delimiter included.
pub const MAX_FRAME: usize = 160;
/// Bytes of one log line.
pub const LOG_LEN: usize = 96;

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Frame<B> {
    pub seq: u16,
    pub body: B,
}

/// Controller to host.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Up {
    /// The plan in the region was accepted.
    Boot {
        board: heapless::String<16>,
        plan_id: u32,
        domain: u8,
        nodes: u16,
        depth: u32,
    },
    /// The plan was refused, with its fault code.
    Refused { code: u8 },
    /// Perform this action (a table action record) at plan node `node`.
    Act {
        run: u16,
        node: u16,
        action: [u8; 8],
    },
    /// Read this sensor (a table sensor record) at plan node `node`.
    Sense {
        run: u16,
        node: u16,
        sensor: [u8; 8],
    },
    /// After a fault the rig went to its safe state.
    Safe { run: u16 },
    /// Run `run` ended at leaf `node`, goal `goal`, in `steps`; for a
    /// squeeze plan, how the part is held there (the jaws' angle in its
    /// frame, radians). `end` is how it ended ([`END_CERTAIN`] at `Done`,
    /// [`END_HOPEFUL`], [`END_GIVE_UP`] with goal 0xFFFF) and `ppm` the
    /// probability that the goal holds, in millionths (1,000,000 when
    /// certain, 0 after a give-up).
    Finished {
        run: u16,
        node: u16,
        goal: u16,
        steps: u32,
        grasp: Option<f32>,
        end: u8,
        ppm: u32,
    },
    /// Run `run` stopped at `node` with fault `code`; `safe` is whether the
    /// safe state was then reached.
    Fault {
        run: u16,
        node: u16,
        steps: u32,
        code: u8,
        safe: bool,
    },
    /// One line of the controller's log.
    Log(heapless::String<LOG_LEN>),
    /// Update `upload` holds its first `next` bytes: the offset of the
    /// chunk to send next (0 after [`Down::Begin`], once the slot is
    /// erased).
    Ack { upload: u32, next: u32 },
    /// Update `upload` is refused with `code` and, unless the code is
    /// `update-busy` (another host's update goes on), abandoned. The plan
    /// in force runs on; the controller boots again ([`Up::Boot`] or
    /// [`Up::Refused`] follows).
    Abandoned { upload: u32, code: u8 },
    /// Update `upload` passed every check and is in force in `slot`; the
    /// controller boots it ([`Up::Boot`] follows).
    Committed {
        upload: u32,
        slot: u8,
        plan_id: u32,
        sequence: u32,
    },
    /// What is in force: the slot and its plan's id (none if refused) and
    /// sequence number; `refused`, the code the plan in force was refused
    /// with; `fell_back`, the code the other slot's plan was refused with
    /// when the controller switched back to this one; `keys`, how many
    /// keys the controller holds (0: it runs unsigned plans).
    State {
        slot: u8,
        plan_id: Option<u32>,
        sequence: u32,
        refused: Option<u8>,
        fell_back: Option<u8>,
        keys: u8,
    },
    /// The controller stops with exit status `status`.
    Bye { status: u8, stack_used: Option<u32> },
}

/// [`Up::Finished`]'s `end` for a run that reached `Done`.
pub const END_CERTAIN: u8 = 0;
/// ... that reached a hopeful leaf.
pub const END_HOPEFUL: u8 = 1;
/// ... that reached a give-up leaf.
pub const END_GIVE_UP: u8 = 2;

/// A run's end as [`Up::Finished`] carries it: `(end, ppm)`.
pub fn end_fields(end: gwn_runtime::End) -> (u8, u32) {
    match end {
        gwn_runtime::End::Certain => (END_CERTAIN, 1_000_000),
        // Integer arithmetic: no soft-float on a single-precision FPU.
        gwn_runtime::End::Hopeful { probability } => (
            END_HOPEFUL,
            gwn_runtime::table::scaled(probability, 1_000_000),
        ),
        gwn_runtime::End::GiveUp => (END_GIVE_UP, 0),
    }
}

/// The end [`Up::Finished`]'s `end` and `ppm` stand for; `None` for an
/// unknown `end`.
pub fn end_of(end: u8, ppm: u32) -> Option<gwn_runtime::End> {
    match end {
        END_CERTAIN => Some(gwn_runtime::End::Certain),
        END_HOPEFUL => Some(gwn_runtime::End::Hopeful {
            probability: f64::from(ppm) / 1_000_000.0,
        }),
        END_GIVE_UP => Some(gwn_runtime::End::GiveUp),
        _ => None,
    }
}

/// Host to controller.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Down {
    /// Start run `run` from the plan's root.
    Run { run: u16 },
    /// The action asked for is done.
    Acted,
    /// The sensor asked for reads `value`.
    Reading { value: i32 },
    /// Stop.
    Shutdown,
    /// Begin update `upload` (an id the host chose) of `size` bytes: a
    /// signed envelope, or a table on a controller without keys.
    Begin { upload: u32, size: u32 },
    /// The bytes at `offset` of update `upload`.
    Chunk {
        upload: u32,
        offset: u32,
        data: heapless::Vec<u8, CHUNK>,
    },
    /// Check update `upload` and, if it passes, switch to it.
    Commit { upload: u32 },
    /// Which plan is in force (answered by [`Up::State`]).
    Status,
}

/// Encodes `frame` into `out`, returning the bytes to send.
pub fn encode<'o, B: Serialize>(
    frame: &Frame<B>,
    out: &'o mut [u8; MAX_FRAME],
) -> Result<&'o [u8], Code> {
    let mut raw = [0u8; MAX_FRAME];
    let n = postcard::to_slice(frame, &mut raw)
        .map_err(|_| Code::BadFrame)?
        .len();
    let crc = crc32(raw.get(..n).ok_or(Code::BadFrame)?).to_le_bytes();
    raw.get_mut(n..n + 4)
        .ok_or(Code::BadFrame)?
        .copy_from_slice(&crc);
    let body = raw.get(..n + 4).ok_or(Code::BadFrame)?;
    // Leave room for the delimiter.
    let room = out.get_mut(..MAX_FRAME - 1).ok_or(Code::BadFrame)?;
    let len = cobs::try_encode(body, room).map_err(|_| Code::BadFrame)?;
    *out.get_mut(len).ok_or(Code::BadFrame)? = 0;
    out.get(..=len).ok_or(Code::BadFrame)
}

/// Reassembles frames from bytes as they arrive.
#[derive(Default)]
pub struct Reader {
    buf: heapless::Vec<u8, MAX_FRAME>,
    overflow: bool,
}

impl Reader {
    /// Takes one byte; at a delimiter returns the frame it ends (or
    /// [`Code::BadFrame`]).
    pub fn push<B: DeserializeOwned>(&mut self, byte: u8) -> Option<Result<Frame<B>, Code>> {
        if byte != 0 {
            if self.buf.push(byte).is_err() {
                self.overflow = true;
            }
            return None;
        }
        let result = if self.overflow || self.buf.is_empty() {
            Err(Code::BadFrame)
        } else {
            decode(&mut self.buf)
        };
        self.buf.clear();
        self.overflow = false;
        Some(result)
    }
}

/// Decodes one frame's bytes (without the delimiter), in place.
pub fn decode<B: DeserializeOwned>(bytes: &mut [u8]) -> Result<Frame<B>, Code> {
    let n = cobs::decode_in_place(bytes).map_err(|_| Code::BadFrame)?;
    let body_len = n.checked_sub(4).ok_or(Code::BadFrame)?;
    let body = bytes.get(..body_len).ok_or(Code::BadFrame)?;
    let stored = bytes.get(body_len..n).ok_or(Code::BadFrame)?;
    if crc32(body).to_le_bytes() != *stored {
        return Err(Code::BadFrame);
    }
    postcard::from_bytes(body).map_err(|_| Code::BadFrame)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    fn frames(bytes: &[u8]) -> Vec<Result<Frame<Up>, Code>> {
        let mut r = Reader::default();
        bytes.iter().filter_map(|b| r.push(*b)).collect()
    }

    #[test]
    fn frames_round_trip_and_corruption_is_caught() {
        let mut line = heapless::String::new();
        line.push_str("run 0 step 1 n0: tilt 90.000°").unwrap();
        let sent = [
            Frame {
                seq: 7,
                body: Up::Act {
                    run: 3,
                    node: 9,
                    action: [2, 0, 0, 0, 1, 2, 3, 4],
                },
            },
            Frame {
                seq: 65535,
                body: Up::Log(line),
            },
            Frame {
                seq: 0,
                body: Up::Bye {
                    status: 49,
                    stack_used: Some(1400),
                },
            },
        ];
        let mut wire = Vec::new();
        for f in &sent {
            let mut out = [0u8; MAX_FRAME];
            wire.extend_from_slice(encode(f, &mut out).unwrap());
        }
        assert_eq!(
            wire.iter().filter(|b| **b == 0).count(),
            3,
            "one delimiter each"
        );
        let got: Vec<Frame<Up>> = frames(&wire).into_iter().map(Result::unwrap).collect();
        assert_eq!(got, sent);
        // Any one flipped bit loses that frame (or splits it), never
        // yields a different frame.
        for i in 0..wire.len() {
            for bit in 0..8 {
                let mut bad = wire.clone();
                bad[i] ^= 1 << bit;
                for f in frames(&bad).into_iter().flatten() {
                    assert!(sent.contains(&f), "byte {i} bit {bit}: {f:?}");
                }
            }
        }
    }

    /// Random bytes, and a frame longer than a buffer, decode to errors.
    #[test]
    fn any_bytes_are_an_error_or_a_frame() {
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut bytes = Vec::new();
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            bytes.push((x % 7) as u8);
        }
        let n = frames(&bytes).len();
        assert!(n > 100);
        let long = [1u8; 3 * MAX_FRAME];
        let mut r = Reader::default();
        for b in long {
            assert!(r.push::<Down>(b).is_none());
        }
        assert_eq!(r.push::<Down>(0), Some(Err(Code::BadFrame)));
    }
}
