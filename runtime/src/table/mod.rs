//! The decision-table format (version 1) and its loader.
//!
//! A table is the postcard encoding of [`Wire`] followed by a little-endian
//! CRC-32 (ISO-HDLC, as in zlib) of every byte before it. [`Wire`] is a
//! [`Header`] and six byte [`Sections`]:
//!
//! | section   | record                 | bytes |
//! |-----------|------------------------|-------|
//! | `actions` | [`Action`]             | 8     |
//! | `sensors` | [`Sensor`]             | 8     |
//! | `nodes`   | [`Node`]               | 4     |
//! | `edges`   | child index of a branch| 2     |
//! | `data`    | separation thresholds: `i32` counts, `f32` mm | 8 |
//! | `rig`     | rig configuration (calibration); empty in finite plans | - |
//!
//! Records inside a section have a fixed width, unlike postcard's varints, so
//! that the executor reaches node `i` in O(1) with no index and no allocation.
//! Little-endian throughout.
//!
//! Node word: `kind << 14 | arg` then a `u16` link. Kinds: 0 `Done(goal=arg)`
//! (link 0), 1 `Act(action=arg, next=link)`, 2 `Sense(sensor=arg,
//! first_edge=link)`; a sense node owns `sensor.branches()` consecutive edges.
//! An edge of [`NO_BRANCH`] marks a reading the model says cannot occur there.
//! Every child index is greater than its parent's, so every run ends.

mod load;
mod record;
#[cfg(test)]
mod tests;
mod write;

pub use load::{LoadError, Plan};
pub use record::{encode_threshold, Action, Node, Reading, Sensor, THRESHOLD_BYTES};
pub use write::{encoded_len_bound, write, Parts, WriteError};

use serde::{Deserialize, Serialize};

pub const MAGIC: [u8; 4] = *b"GWNP";
pub const VERSION: u16 = 1;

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

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    pub magic: [u8; 4],
    pub version: u16,
    pub domain: u8,
    /// Length of the whole table, CRC included.
    pub total_len: u32,
    pub actions: u32,
    pub sensors: u32,
    pub nodes: u32,
    pub edges: u32,
    pub goals: u32,
    pub root: u32,
    /// Worst-case number of steps (actions plus sensings) from the root.
    pub max_depth: u32,
}

/// The encoded layout; see the module doc.
#[derive(Serialize, Deserialize, Clone, Copy, Debug)]
pub struct Wire<'a> {
    pub header: Header,
    #[serde(borrow)]
    pub sections: Sections<'a>,
}

/// The six byte sections, in their order on the wire (postcard writes a
/// nested struct's fields in line, so this is the only list of them).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default)]
pub struct Sections<'a> {
    pub actions: &'a [u8],
    pub sensors: &'a [u8],
    pub nodes: &'a [u8],
    pub edges: &'a [u8],
    pub data: &'a [u8],
    pub rig: &'a [u8],
}

impl<'a> Sections<'a> {
    /// Every section, in wire order.
    pub fn all(&self) -> [&'a [u8]; 6] {
        [
            self.actions,
            self.sensors,
            self.nodes,
            self.edges,
            self.data,
            self.rig,
        ]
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
}
