//! The state record: which slot runs, journaled over two erase units so
//! that a power cut at any byte of any write or erase leaves the last
//! complete record in force.
//!
//! Records are appended in one unit until it is full; the next goes into
//! the other unit, erased first. The record in force is the valid one
//! (magic and CRC right) with the highest counter, in either unit. A torn
//! record fails its CRC and is passed over; an interrupted erase touches
//! only the unit that does not hold the record in force.

pub use crate::layout::Units;
use gwn_runtime::table::crc32;

pub const RECORD_BYTES: usize = 32;
const MAGIC: [u8; 4] = *b"GWNJ";

/// Flags of a record.
pub const FELL_BACK: u8 = 1;

/// One state record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Record {
    pub counter: u32,
    /// The slot in force, 0 or 1.
    pub active: u8,
    /// [`FELL_BACK`]: the other slot's plan was refused at boot, and this
    /// record switched back; `refused` is its code.
    pub flags: u8,
    pub refused: u8,
    /// The sequence number of the plan in `active` (0 for unsigned).
    pub sequence: u32,
    /// The plan's id and bytes, as they were checked.
    pub plan_id: u32,
    pub len: u32,
}

impl Record {
    pub fn encode(&self) -> [u8; RECORD_BYTES] {
        let mut b = [0u8; RECORD_BYTES];
        let fields: [&[u8]; 8] = [
            &MAGIC,
            &self.counter.to_le_bytes(),
            &[self.active, self.flags, self.refused, 0],
            &self.sequence.to_le_bytes(),
            &self.plan_id.to_le_bytes(),
            &self.len.to_le_bytes(),
            &[0; 4],
            &[0; 4],
        ];
        for (chunk, f) in b.chunks_mut(4).zip(fields) {
            chunk.copy_from_slice(f);
        }
        let crc = crc32(b.get(..RECORD_BYTES - 4).unwrap_or(&[]));
        if let Some(tail) = b.get_mut(RECORD_BYTES - 4..) {
            tail.copy_from_slice(&crc.to_le_bytes());
        }
        b
    }

    /// The record in `bytes`, if its magic and CRC are right.
    pub fn decode(bytes: &[u8]) -> Option<Record> {
        let b: &[u8; RECORD_BYTES] = bytes.get(..RECORD_BYTES)?.try_into().ok()?;
        let word = |i: usize| -> Option<u32> {
            Some(u32::from_le_bytes(
                b.get(4 * i..4 * i + 4)?.try_into().ok()?,
            ))
        };
        if b.get(..4) != Some(&MAGIC) || word(7)? != crc32(b.get(..RECORD_BYTES - 4)?) {
            return None;
        }
        let [active, flags, refused, _] = word(2)?.to_le_bytes();
        (active < 2).then_some(Record {
            counter: word(1)?,
            active,
            flags,
            refused,
            sequence: word(3)?,
            plan_id: word(4)?,
            len: word(5)?,
        })
    }
}

/// The record in force, and where it is: `(unit, index)`.
pub fn current(flash: &[u8], units: &Units) -> Option<(Record, usize, usize)> {
    let mut best: Option<(Record, usize, usize)> = None;
    for (u, at) in units.at.iter().enumerate() {
        let unit = flash.get(*at as usize..(*at + units.len) as usize)?;
        for (i, bytes) in unit.chunks_exact(RECORD_BYTES).enumerate() {
            if let Some(r) = Record::decode(bytes) {
                if best.is_none_or(|(b, _, _)| r.counter > b.counter) {
                    best = Some((r, u, i));
                }
            }
        }
    }
    best
}

/// Where the next record goes: `(unit, byte offset in the flash, erase
/// the unit first)`. After the record in force, past any torn record (a
/// record's bytes not all erased), in the same unit while there is room;
/// else at the start of the other unit, erased.
pub fn next_place(flash: &[u8], units: &Units) -> (usize, u32, bool) {
    let per_unit = units.len as usize / RECORD_BYTES;
    let Some((_, u, i)) = current(flash, units) else {
        // No record yet: unit 0, erased first unless it is blank.
        return (0, units.at[0], !blank(flash, units.at[0], units.len));
    };
    let at = units.at.get(u).copied().unwrap_or(0);
    for k in i + 1..per_unit {
        let off = at + (k * RECORD_BYTES) as u32;
        if blank(flash, off, RECORD_BYTES as u32) {
            return (u, off, false);
        }
    }
    let other = 1 - u;
    (other, units.at.get(other).copied().unwrap_or(0), true)
}

fn blank(flash: &[u8], at: u32, len: u32) -> bool {
    flash
        .get(at as usize..(at + len) as usize)
        .is_some_and(|b| b.iter().all(|x| *x == 0xFF))
}
