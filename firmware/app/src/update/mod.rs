//! An update of the plan store, message by message, whatever carries the
//! messages (the serial link's frames, [`crate::serve`]; CAN, [`can`]):
//! begin, chunks in order, commit. Nothing here touches the slot in force, so a refusal or
//! an abandoned update leaves the running plan as it was; only
//! [`Update::commit`]'s last write switches.

pub mod can;
pub mod sdo;

use crate::board::Board;
use crate::store::journal::Record;
use crate::store::{Mapped, Store};
use embedded_storage::nor_flash::NorFlash;
use gwn_runtime::Code;

/// Bytes of data in one chunk at most (a multiple of every write granule
/// up to 8 bytes, and within a link frame).
pub const CHUNK: usize = 120;

/// An update in progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Update {
    /// The id the host chose for it; another id is another host.
    pub upload: u32,
    pub size: u32,
    /// Bytes written so far: the offset the next chunk must have.
    pub received: u32,
    pub slot: u8,
}

/// What a committed update switched to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Switched {
    pub slot: u8,
    pub plan_id: u32,
    pub sequence: u32,
}

impl Update {
    /// Begins update `upload` of `size` bytes: erases the slot not in
    /// force, one erase unit at a time. [`Code::Oversize`] for a size the
    /// slot cannot hold (or zero).
    pub fn begin<F: NorFlash + Mapped>(
        store: &mut Store<'_, F>,
        upload: u32,
        size: u32,
    ) -> Result<Update, Code> {
        let slot = 1 - store.active();
        let (at, len) = store.layout.slot_at(slot);
        if size == 0 || size > len {
            return Err(Code::Oversize);
        }
        let unit = F::ERASE_SIZE as u32;
        let mut from = at;
        while from < at + len {
            store
                .flash
                .erase(from, from + unit)
                .map_err(|_| Code::FlashFailed)?;
            from += unit;
        }
        Ok(Update {
            upload,
            size,
            received: 0,
            slot,
        })
    }

    /// Writes the chunk at `offset`; returns the offset the next chunk
    /// must have. A chunk wholly before it (a repeat, its answer lost) is
    /// passed over; one after it (a chunk lost before) is not written, and
    /// the answer says where to resume. [`Code::BadChunk`] for a chunk past
    /// the size begun, or one whose length breaks the flash's write
    /// granule before the last.
    pub fn chunk<F: NorFlash + Mapped>(
        &mut self,
        store: &mut Store<'_, F>,
        offset: u32,
        data: &[u8],
    ) -> Result<u32, Code> {
        let len = u32::try_from(data.len()).map_err(|_| Code::BadChunk)?;
        let end = offset.checked_add(len).ok_or(Code::BadChunk)?;
        if end > self.size || data.is_empty() {
            return Err(Code::BadChunk);
        }
        if offset != self.received {
            return Ok(self.received);
        }
        let granule = F::WRITE_SIZE;
        let last = end == self.size;
        if !last && !data.len().is_multiple_of(granule) {
            return Err(Code::BadChunk);
        }
        let at = store.layout.slot_at(self.slot).0 + offset;
        let whole = data.len() / granule * granule;
        let (body, tail) = data.split_at(whole);
        let failed = |_| Code::FlashFailed;
        if !body.is_empty() {
            store.flash.write(at, body).map_err(failed)?;
        }
        if !tail.is_empty() {
            // The last chunk's end, padded as erased flash reads.
            let mut pad = [0xFFu8; 8];
            pad.get_mut(..tail.len())
                .ok_or(Code::BadChunk)?
                .copy_from_slice(tail);
            let padded = pad.get(..granule).ok_or(Code::BadChunk)?;
            store
                .flash
                .write(at + whole as u32, padded)
                .map_err(failed)?;
        }
        self.received = end;
        Ok(end)
    }

    /// Checks the written slot as a boot would (envelope, signature,
    /// board, sequence against the plan in force, loader, rig) and, if it
    /// passes, appends the record that switches to it. [`Code::Incomplete`]
    /// before every byte arrived; else the check's refusal.
    pub fn commit<F: NorFlash + Mapped, B: Board>(
        &self,
        store: &mut Store<'_, F>,
        board: &B,
    ) -> Result<Switched, Code> {
        if self.received != self.size {
            return Err(Code::Incomplete);
        }
        let record = store.record();
        // Without a record, slot 0 was flashed whole: its seal says.
        let running = match record {
            Some(r) => Some(r.sequence),
            None => store
                .open_len(0, None, board, None)
                .ok()
                .and_then(|o| o.seal)
                .map(|s| s.sequence),
        };
        let opened = store.open_len(self.slot, Some(self.size as usize), board, running)?;
        if opened.len as u32 != self.size {
            // Bytes beyond the plan would not be covered by its checks.
            return Err(Code::TrailingBytes);
        }
        let next = Record {
            counter: record.map_or(0, |r| r.counter.wrapping_add(1)),
            active: self.slot,
            flags: 0,
            refused: 0,
            sequence: opened.seal.map_or(0, |s| s.sequence),
            plan_id: opened.plan.id(),
            len: self.size,
        };
        store.append(&next)?;
        Ok(Switched {
            slot: self.slot,
            plan_id: next.plan_id,
            sequence: next.sequence,
        })
    }
}
