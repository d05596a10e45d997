//! The plan store: the PLAN region as two slots and a journaled state
//! record ([`journal`]), behind `embedded-storage`'s `NorFlash`, so that
//! the same update logic runs on the host, in QEMU and on a board.
//!
//! ```text
//! | slot 0 | slot 1 | journal unit 0 | journal unit 1 |
//! ```
//! Each slot is half of what the journal's two erase units leave. Slot 0
//! starts at the region's start, so a region flashed whole with one table
//! (a probe, `gwn plan --format hex`) is slot 0 with no record: it boots as
//! before.
//!
//! An update ([`crate::update`]) writes the slot not in force, checks it
//! completely, and only then appends the record that switches to it. At
//! boot the slot in force is opened; if it is refused, the other is, and a
//! record saying so (flag [`journal::FELL_BACK`] and the code) switches
//! back.

pub mod journal;
pub mod ram;

use crate::board::Board;
pub use crate::layout::Layout;
use embedded_storage::nor_flash::NorFlash;
use gwn_runtime::envelope::{self, Opened, PublicKey, Trust};
use gwn_runtime::Code;
use journal::Record;

/// A flash whose contents can also be read in place (memory-mapped), as
/// the loader needs one contiguous slice.
pub trait Mapped {
    fn mapped(&self) -> &[u8];
}

/// How a boot went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Booted {
    pub slot: u8,
    /// The other slot's plan was refused with this code, at this boot or
    /// one before (the journal remembers).
    pub fell_back: Option<Code>,
    pub record: Option<Record>,
}

/// The plan store over a flash `F`, with the keys the controller trusts.
pub struct Store<'k, F> {
    pub flash: F,
    pub layout: Layout,
    pub keys: &'k [PublicKey],
    /// The key region did not decode: trust nothing (every plan is
    /// refused with [`Code::UnknownKey`]) rather than run unsigned plans.
    pub keys_broken: bool,
}

impl<'k, F: NorFlash + Mapped> Store<'k, F> {
    /// The store over `flash`, laid out by [`Layout::split`].
    pub fn new(flash: F, keys: &'k [PublicKey]) -> Option<Store<'k, F>> {
        let layout = Layout::split(flash.capacity() as u32, F::ERASE_SIZE as u32)?;
        Some(Store {
            flash,
            layout,
            keys,
            keys_broken: false,
        })
    }

    pub fn record(&self) -> Option<Record> {
        journal::current(self.flash.mapped(), &self.layout.units).map(|(r, _, _)| r)
    }

    /// The slot in force (0 with no record).
    pub fn active(&self) -> u8 {
        self.record().map_or(0, |r| r.active)
    }

    /// The bytes of `slot`.
    pub fn slot(&self, slot: u8) -> &[u8] {
        let (at, len) = self.layout.slot_at(slot);
        self.flash
            .mapped()
            .get(at as usize..(at + len) as usize)
            .unwrap_or(&[])
    }

    /// What the controller trusts for a plan checked against the plan in
    /// force (`running`: its sequence number, for anti-rollback).
    pub fn trust<'a>(&'a self, board: &'a str, running: Option<u32>) -> Trust<'a> {
        Trust {
            keys: self.keys,
            board,
            running,
        }
    }

    /// Opens `slot` as a controller must before it runs it: the envelope
    /// and signature, board and sequence, the loader, and the board's own
    /// checks ([`crate::boot::check`]). Only the slot's first `len` bytes
    /// count where a record or an update says how many the plan has.
    pub fn open<B: Board>(
        &self,
        slot: u8,
        board: &B,
        running: Option<u32>,
    ) -> Result<Opened<'_>, Code> {
        let len = self
            .record()
            .filter(|r| r.active == slot)
            .map(|r| r.len as usize);
        self.open_len(slot, len, board, running)
    }

    /// [`Store::open`] of the first `len` bytes of `slot` (all of it with
    /// `None`).
    pub fn open_len<B: Board>(
        &self,
        slot: u8,
        len: Option<usize>,
        board: &B,
        running: Option<u32>,
    ) -> Result<Opened<'_>, Code> {
        if self.keys_broken {
            return Err(Code::UnknownKey);
        }
        let bytes = self.slot(slot);
        let bytes = match len {
            Some(n) => bytes.get(..n).ok_or(Code::Truncated)?,
            None => bytes,
        };
        let opened = envelope::open(bytes, &self.trust(board.signed_for(), running))?;
        crate::boot::check(&opened.plan, board)?;
        Ok(opened)
    }

    /// Boots: the slot in force, else the other one (recording the switch
    /// back). `Err` with the first slot's code when neither opens.
    pub fn boot<B: Board>(&mut self, board: &B) -> Result<Booted, Code> {
        let record = self.record();
        let active = record.map_or(0, |r| r.active);
        let first = match self.open(active, board, None) {
            Ok(_) => {
                return Ok(Booted {
                    slot: active,
                    fell_back: record
                        .filter(|r| r.flags & journal::FELL_BACK != 0)
                        .and_then(|r| Code::from_number(r.refused)),
                    record,
                })
            }
            Err(code) => code,
        };
        // Only a slot a record has named holds a plan that was checked.
        let other = 1 - active;
        let Some(r) = record else { return Err(first) };
        let (plan_id, len, sequence) = match self.open(other, board, None) {
            Ok(o) => (o.plan.id(), o.len as u32, o.seal.map_or(0, |s| s.sequence)),
            Err(_) => return Err(first),
        };
        let back = Record {
            counter: r.counter.wrapping_add(1),
            active: other,
            flags: journal::FELL_BACK,
            refused: first.number(),
            sequence,
            plan_id,
            len,
        };
        self.append(&back)?;
        Ok(Booted {
            slot: other,
            fell_back: Some(first),
            record: Some(back),
        })
    }

    /// Appends `record` to the journal (erasing a unit first if need be).
    pub fn append(&mut self, record: &Record) -> Result<(), Code> {
        let (_, at, erase) = journal::next_place(self.flash.mapped(), &self.layout.units);
        let failed = |_| Code::FlashFailed;
        if erase {
            self.flash
                .erase(at, at + self.layout.units.len)
                .map_err(failed)?;
        }
        self.flash.write(at, &record.encode()).map_err(failed)
    }
}
