//! The decision-table format (versions 1, 2 and 3) and its loader.
//!
//! A table is the postcard encoding of [`Wire`] followed by a little-endian
//! CRC-32 (ISO-HDLC, as in zlib) of every byte before it. [`Wire`] is a
//! [`Header`] and byte [`Sections`]: six in a version-1 table, seven in a
//! version-2 one, eight in a version-3 one. The writer writes the lowest
//! version that holds the plan: 1 (byte for byte as before later versions
//! existed) unless the plan has a promise (2) or names parts or
//! calibrations (3); the loader reads all three.
//!
//! | section   | record                 | bytes | versions |
//! |-----------|------------------------|-------|----------|
//! | `actions` | [`Action`]             | 8     | 1, 2 |
//! | `sensors` | [`Sensor`]             | 8     | 1, 2 |
//! | `nodes`   | [`Node`]               | 4     | 1, 2 |
//! | `edges`   | child index of a branch| 2     | 1, 2 |
//! | `data`    | separation thresholds: `i32` counts, `f32` mm | 8 | 1, 2 |
//! | `rig`     | rig configuration (calibration); empty in finite plans | - | 1, 2 |
//! | `promise` | [`Promise`] (32 bytes), then one `f64` per hopeful leaf ([`promise`]) | 32 + 8k | 2 (never empty), 3 (may be empty) |
//! | `identity`| part names, then a [`GoalInfo`] per goal ([`identity`]) | 4 + 32p + 12g | 3, never empty |
//!
//! Records inside a section have a fixed width, unlike postcard's varints, so
//! that the executor reaches node `i` in O(1) with no index and no allocation.
//! Little-endian throughout.
//!
//! Node word: `kind << 14 | arg` then a `u16` link. Kinds: 0 `Done(goal=arg)`
//! (link 0), 1 `Act(action=arg, next=link)`, 2 `Sense(sensor=arg,
//! first_edge=link)`; a sense node owns `sensor.branches()` consecutive edges.
//! Kind 3, in version-2 tables only, ends a stochastic plan:
//! `Hopeful(goal=arg, leaf=link)` with `arg < 0x3FFF` claims the goal with
//! the promise's probability number `leaf`, and `GiveUp` (`arg = 0x3FFF`,
//! link `0xFFFF`) ends knowing the goal is out of reach. A controller built
//! without the feature `hopeful` refuses both ([`LoadError::UnsupportedLeaf`]).
//! An edge of [`NO_BRANCH`] marks a reading the model says cannot occur there.
//! Every child index is greater than its parent's, so every run ends.

mod error;
pub mod identity;
mod load;
pub mod promise;
mod record;
#[cfg(test)]
mod tests;
mod wire;
mod write;

pub use error::LoadError;
pub use identity::{Calibration, GoalInfo, NAME_BYTES, NO_PART};
pub use load::Plan;
pub use promise::{scaled, Objective, Promise, LEAF_BYTES, MAX_LEAVES, PROMISE_BYTES};
pub use record::{encode_threshold, Action, Node, Reading, Sensor, THRESHOLD_BYTES};
pub use wire::{Header, Sections, Wire, SECTIONS};
pub use write::{encoded_len_bound, write, Parts, WriteError};

pub const MAGIC: [u8; 4] = *b"GWNP";
/// Six sections, certain leaves only.
pub const VERSION_1: u16 = 1;
/// Seven sections: the seventh, `promise`, backs hopeful leaves.
pub const VERSION_2: u16 = 2;
/// Eight sections: the eighth, `identity`, names the parts a plan tells
/// apart and what each goal holds and calibrated.
pub const VERSION_3: u16 = 3;
/// The newest version this runtime reads (it reads every older one too).
pub const VERSION: u16 = VERSION_3;

pub const NODE_BYTES: usize = 4;
pub const EDGE_BYTES: usize = 2;
pub const ACTION_BYTES: usize = 8;
pub const SENSOR_BYTES: usize = 8;

pub const MAX_NODES: u32 = 0xFFFE;
pub const MAX_EDGES: u32 = 0xFFFF;
pub const MAX_ACTIONS: u32 = 0x3FFF;
pub const MAX_SENSORS: u32 = 0x3FFF;
pub const MAX_GOALS: u32 = 0x3FFF;
pub const MAX_DATA: u32 = 0xFFFF;
pub const MAX_RIG: u32 = 0x1000;
/// A squeeze table's rig section (the gripper's) starts with these bytes;
/// the loader tells the domains' sections apart by them.
pub const GRIPPER_MAGIC: [u8; 4] = *b"GRP1";
/// Edge value for a reading that has no branch.
pub const NO_BRANCH: u16 = 0xFFFF;

const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// CRC-32 (ISO-HDLC) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    CRC.checksum(bytes)
}

/// Which task domain a plan was compiled for.
/// Exhaustive on purpose: the workspace matches it without `_` arms, so a
/// new variant makes the compiler list every place it touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DomainKind {
    Finite,
    Squeeze,
    Tray,
}

impl DomainKind {
    pub fn code(self) -> u8 {
        match self {
            DomainKind::Finite => 0,
            DomainKind::Squeeze => 1,
            DomainKind::Tray => 2,
        }
    }
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(DomainKind::Finite),
            1 => Some(DomainKind::Squeeze),
            2 => Some(DomainKind::Tray),
            _ => None,
        }
    }
}

/// The table sections, for diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    Actions,
    Sensors,
    Nodes,
    Edges,
    Goals,
    Data,
    Rig,
    /// The promise section (version 2), or one of its leaves.
    Promise,
    /// The identity section (version 3).
    Identity,
}
