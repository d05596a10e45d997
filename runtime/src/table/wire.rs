//! The encoded layout: a header and the byte sections its version has.
//!
//! Postcard writes a struct's fields in line, without names or counts, so
//! a version-1 table is the header and six sections and a version-2 table
//! the header and seven. [`Wire`]'s serde impls write and read the count
//! the header's version names, from the one list in [`Sections::all`].

use super::{VERSION_1, VERSION_2, VERSION_3};
use core::fmt;
use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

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

/// The byte sections, in their order on the wire. Version 1 has the first
/// six, version 2 adds `promise`, version 3 `identity`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sections<'a> {
    pub actions: &'a [u8],
    pub sensors: &'a [u8],
    pub nodes: &'a [u8],
    pub edges: &'a [u8],
    pub data: &'a [u8],
    pub rig: &'a [u8],
    pub promise: &'a [u8],
    pub identity: &'a [u8],
}

/// Sections of the newest version.
pub const SECTIONS: usize = 8;

impl<'a> Sections<'a> {
    /// Every section, in wire order.
    pub fn all(&self) -> [&'a [u8]; SECTIONS] {
        [
            self.actions,
            self.sensors,
            self.nodes,
            self.edges,
            self.data,
            self.rig,
            self.promise,
            self.identity,
        ]
    }

    /// The sections in wire order, the inverse of [`Sections::all`].
    pub fn from_all(s: [&'a [u8]; SECTIONS]) -> Self {
        let [actions, sensors, nodes, edges, data, rig, promise, identity] = s;
        Sections {
            actions,
            sensors,
            nodes,
            edges,
            data,
            rig,
            promise,
            identity,
        }
    }

    /// How many sections a table of `version` has on the wire; `None` for
    /// a version this runtime does not read.
    pub fn count(version: u16) -> Option<usize> {
        match version {
            VERSION_1 => Some(6),
            VERSION_2 => Some(7),
            VERSION_3 => Some(SECTIONS),
            _ => None,
        }
    }
}

/// A whole table before its CRC; see the module doc of [`super`].
#[derive(Clone, Copy, Debug)]
pub struct Wire<'a> {
    pub header: Header,
    /// A wire writes the sections its version has: the others must be
    /// empty (the writer picks the lowest version that keeps them).
    pub sections: Sections<'a>,
}

impl Serialize for Wire<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let n = Sections::count(self.header.version)
            .ok_or_else(|| serde::ser::Error::custom("unknown table version"))?;
        let mut t = s.serialize_tuple(1 + n)?;
        t.serialize_element(&self.header)?;
        for section in self.sections.all().iter().take(n) {
            t.serialize_element(section)?;
        }
        t.end()
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for Wire<'a> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_tuple(1 + SECTIONS, WireVisitor)
    }
}

struct WireVisitor;

impl<'de> Visitor<'de> for WireVisitor {
    type Value = Wire<'de>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a table header and its sections")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Wire<'de>, A::Error> {
        let header: Header = seq
            .next_element()?
            .ok_or_else(|| de::Error::invalid_length(0, &self))?;
        let n = Sections::count(header.version)
            .ok_or_else(|| de::Error::custom("unknown table version"))?;
        let mut all: [&'de [u8]; SECTIONS] = [&[]; SECTIONS];
        for (i, slot) in all.iter_mut().take(n).enumerate() {
            *slot = seq
                .next_element()?
                .ok_or_else(|| de::Error::invalid_length(i + 1, &self))?;
        }
        Ok(Wire {
            header,
            sections: Sections::from_all(all),
        })
    }
}
