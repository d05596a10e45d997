//! Where a PLAN region's plan store keeps its two slots and its journal
//! (`crate::store`), from the region's length and its flash's erase unit
//! alone, so that the host (a plan's size against a board's slot) and the
//! controller agree.

/// Where the journal's units are in the flash, and each unit's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Units {
    pub at: [u32; 2],
    pub len: u32,
}

/// Where the slots and the journal are, in bytes from the flash's start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub slots: [(u32, u32); 2],
    pub units: Units,
}

impl Layout {
    /// Two slots and two journal units of `erase` bytes in `len` bytes;
    /// `None` if that leaves a slot under one erase unit.
    pub fn split(len: u32, erase: u32) -> Option<Layout> {
        let units = Units {
            at: [len.checked_sub(2 * erase)?, len.checked_sub(erase)?],
            len: erase,
        };
        let slot = units.at[0] / 2 / erase * erase;
        (slot >= erase).then_some(Layout {
            slots: [(0, slot), (slot, slot)],
            units,
        })
    }

    pub fn slot_len(&self) -> u32 {
        self.slots[0].1
    }

    /// Where slot `slot` (0 or 1; odd numbers are 1) starts, and its length.
    pub fn slot_at(&self, slot: u8) -> (u32, u32) {
        if slot & 1 == 0 {
            self.slots[0]
        } else {
            self.slots[1]
        }
    }
}
