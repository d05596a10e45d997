//! Signed plans: an envelope around a table, and the checks a controller
//! makes before it runs one.
//!
//! | offset | bytes | field |
//! |---|---|---|
//! | 0 | 4 | magic `GWNS` |
//! | 4 | 1 | envelope version, [`VERSION`] |
//! | 5 | 3 | zero |
//! | 8 | 8 | key id: the first 8 bytes of the signer's ed25519 public key |
//! | 16 | 4 | sequence number (anti-rollback), little-endian |
//! | 20 | 16 | board name, UTF-8, zero-padded |
//! | 36 | 4 | table length `n`, little-endian |
//! | 40 | n | the table, as `gwn plan` writes it |
//! | 40 + n | 64 | ed25519 signature of bytes 0 .. 40 + n |
//!
//! The signature covers every byte before it, so no field that decides
//! what runs (key id, sequence, board, length, table) can change unseen.
//! Verification is `salty` (made for Cortex-M: the least flash and stack
//! of the verifiers measured, `docs/signing.md`), with the signature's
//! scalar held to its canonical range so that no second encoding of a
//! signature passes; the host signs with `ed25519-dalek`, so each checks
//! the other.

use crate::code::Code;
use crate::table::Plan;

pub const MAGIC: [u8; 4] = *b"GWNS";
pub const VERSION: u8 = 1;
pub const HEADER_BYTES: usize = 40;
pub const SIGNATURE_BYTES: usize = 64;
pub const BOARD_BYTES: usize = 16;
pub const KEY_ID_BYTES: usize = 8;

/// An ed25519 public key.
pub type PublicKey = [u8; 32];

/// A key's id, as envelopes carry it.
pub fn key_id(key: &PublicKey) -> [u8; KEY_ID_BYTES] {
    let mut id = [0u8; KEY_ID_BYTES];
    id.copy_from_slice(&key[..KEY_ID_BYTES]);
    id
}

/// What an envelope says about its plan, once decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Seal {
    pub key_id: [u8; KEY_ID_BYTES],
    pub sequence: u32,
    board: [u8; BOARD_BYTES],
}

impl Seal {
    /// The board name, without its padding.
    pub fn board(&self) -> &str {
        let end = self
            .board
            .iter()
            .position(|b| *b == 0)
            .unwrap_or(BOARD_BYTES);
        self.board
            .get(..end)
            .and_then(|b| core::str::from_utf8(b).ok())
            .unwrap_or("")
    }
}

/// A decoded envelope: its fields, its table, and what the signature covers.
#[derive(Clone, Copy, Debug)]
pub struct Envelope<'a> {
    pub seal: Seal,
    pub table: &'a [u8],
    signed: &'a [u8],
    signature: &'a [u8],
}

/// Whether `bytes` start as an envelope does (else: a bare table).
pub fn is_envelope(bytes: &[u8]) -> bool {
    bytes.starts_with(&MAGIC)
}

fn word(bytes: &[u8], at: usize) -> Option<u32> {
    let b: [u8; 4] = bytes.get(at..at + 4)?.try_into().ok()?;
    Some(u32::from_le_bytes(b))
}

impl<'a> Envelope<'a> {
    /// Decodes the envelope at the start of `bytes` (what follows it, such
    /// as erased flash, is ignored). [`Code::BadEnvelope`] if it is cut
    /// short, claims more bytes than there are, or is of another version.
    pub fn parse(bytes: &'a [u8]) -> Result<Envelope<'a>, Code> {
        let bad = Code::BadEnvelope;
        let header = bytes.get(..HEADER_BYTES).ok_or(bad)?;
        if !is_envelope(header) || header.get(4..8) != Some(&[VERSION, 0, 0, 0]) {
            return Err(bad);
        }
        let mut seal = Seal {
            key_id: [0; KEY_ID_BYTES],
            sequence: word(header, 16).ok_or(bad)?,
            board: [0; BOARD_BYTES],
        };
        seal.key_id.copy_from_slice(header.get(8..16).ok_or(bad)?);
        seal.board.copy_from_slice(header.get(20..36).ok_or(bad)?);
        if core::str::from_utf8(&seal.board).is_err() {
            return Err(bad);
        }
        let n = word(header, 36).ok_or(bad)? as usize;
        let end = HEADER_BYTES.checked_add(n).ok_or(bad)?;
        let signed = bytes.get(..end).ok_or(bad)?;
        let signature = bytes.get(end..end + SIGNATURE_BYTES).ok_or(bad)?;
        Ok(Envelope {
            seal,
            table: signed.get(HEADER_BYTES..).ok_or(bad)?,
            signed,
            signature,
        })
    }

    /// Bytes of the whole envelope, signature included.
    pub fn len(&self) -> usize {
        self.signed.len() + SIGNATURE_BYTES
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether `key` made the signature over every byte before it.
    pub fn verify(&self, key: &PublicKey) -> bool {
        let Ok(sig) = <&[u8; SIGNATURE_BYTES]>::try_from(self.signature) else {
            return false;
        };
        let Some(s) = sig.get(32..) else {
            return false;
        };
        if !canonical(s) {
            return false;
        }
        let Ok(key) = salty::PublicKey::try_from(key) else {
            return false;
        };
        key.verify(self.signed, &salty::Signature::from(sig))
            .is_ok()
    }
}

/// The order of the ed25519 group, little-endian.
const ORDER: [u8; 32] = [
    0xed, 0xd3, 0xf5, 0x5c, 0x1a, 0x63, 0x12, 0x58, 0xd6, 0x9c, 0xf7, 0xa2, 0xde, 0xf9, 0xde, 0x14,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x10,
];

/// Whether a signature's scalar `s` (32 bytes, little-endian) is below
/// the group order, as RFC 8032 requires.
fn canonical(s: &[u8]) -> bool {
    for (a, b) in s.iter().rev().zip(ORDER.iter().rev()) {
        if a != b {
            return a < b;
        }
    }
    false
}

/// The header of an envelope for a table of `table_len` bytes; `None` for
/// a board name longer than [`BOARD_BYTES`] or a table beyond `u32`.
pub fn header(
    key: &PublicKey,
    sequence: u32,
    board: &str,
    table_len: usize,
) -> Option<[u8; HEADER_BYTES]> {
    if board.len() > BOARD_BYTES {
        return None;
    }
    let mut h = [0u8; HEADER_BYTES];
    h.get_mut(..4)?.copy_from_slice(&MAGIC);
    *h.get_mut(4)? = VERSION;
    h.get_mut(8..16)?.copy_from_slice(&key_id(key));
    h.get_mut(16..20)?.copy_from_slice(&sequence.to_le_bytes());
    h.get_mut(20..20 + board.len())?
        .copy_from_slice(board.as_bytes());
    let n = u32::try_from(table_len).ok()?;
    h.get_mut(36..40)?.copy_from_slice(&n.to_le_bytes());
    Some(h)
}

/// What a controller trusts: its keys (none: it runs unsigned plans, as
/// before signing existed), its board name, and the sequence number of
/// the plan it runs (a lower one is a rollback).
#[derive(Clone, Copy, Debug)]
pub struct Trust<'k> {
    pub keys: &'k [PublicKey],
    pub board: &'k str,
    pub running: Option<u32>,
}

/// A plan that passed [`open`], with its seal if it was signed.
#[derive(Clone, Copy, Debug)]
pub struct Opened<'a> {
    pub plan: Plan<'a>,
    pub seal: Option<Seal>,
    /// Bytes of the plan in its region: the envelope's, or the table's.
    pub len: usize,
}

/// Opens the plan at the start of `region` under `trust`. With keys, a
/// bare table is [`Code::Unsigned`]; an envelope's key must be one of them
/// ([`Code::UnknownKey`]) and its signature right ([`Code::BadSignature`]),
/// checked before any other field is believed. Then, keys or not, the
/// board must be this one ([`Code::WrongBoard`]), the sequence no lower
/// than the running plan's ([`Code::Rollback`]), and the table load.
pub fn open<'a>(region: &'a [u8], trust: &Trust<'_>) -> Result<Opened<'a>, Code> {
    if !is_envelope(region) {
        if !trust.keys.is_empty() {
            // A blank region is still "no plan", not an unsigned one.
            return match Plan::from_region(region) {
                Err(e) => Err(e.code()),
                Ok(_) => Err(Code::Unsigned),
            };
        }
        let plan = Plan::from_region(region).map_err(|e| e.code())?;
        let len = plan.header().total_len as usize;
        return Ok(Opened {
            plan,
            seal: None,
            len,
        });
    }
    let env = Envelope::parse(region)?;
    if !trust.keys.is_empty() {
        let key = trust
            .keys
            .iter()
            .find(|k| key_id(k) == env.seal.key_id)
            .ok_or(Code::UnknownKey)?;
        if !env.verify(key) {
            return Err(Code::BadSignature);
        }
    }
    if env.seal.board() != trust.board {
        return Err(Code::WrongBoard);
    }
    if trust.running.is_some_and(|r| env.seal.sequence < r) {
        return Err(Code::Rollback);
    }
    let plan = Plan::parse(env.table).map_err(|e| e.code())?;
    Ok(Opened {
        plan,
        seal: Some(env.seal),
        len: env.len(),
    })
}
