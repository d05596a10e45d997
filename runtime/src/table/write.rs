//! The writer, for the compiler: sections and header values to a table.

use super::*;
use core::fmt;

/// What the compiler hands to [`write()`]: header values and encoded sections.
#[derive(Clone, Copy, Debug)]
pub struct Parts<'a> {
    pub domain: DomainKind,
    pub goals: u32,
    pub root: u32,
    pub max_depth: u32,
    pub sections: Sections<'a>,
}

/// Why a table could not be written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WriteError {
    Oversize {
        section: Section,
        count: u32,
        max: u32,
    },
    /// `out` is smaller than the table.
    BufferTooSmall,
    /// A promise section the loader would refuse.
    BadPromise,
    /// An identity section the loader would refuse.
    BadIdentity,
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            WriteError::Oversize {
                section,
                count,
                max,
            } => write!(
                f,
                "{section:?}: {count} exceeds the table format's limit of {max}"
            ),
            WriteError::BufferTooSmall => write!(f, "output buffer too small"),
            WriteError::BadPromise => write!(f, "the promise section is invalid"),
            WriteError::BadIdentity => write!(f, "the identity section is invalid"),
        }
    }
}

/// Upper bound on the size of the table for `parts`.
pub fn encoded_len_bound(parts: &Parts<'_>) -> usize {
    let sections = parts.sections.all();
    sections.iter().map(|s| s.len() + 5).sum::<usize>() + 64
}

/// Encodes a table into `out`, returning its length: version 3 when the
/// identity section is not empty (it must be valid), else version 2 when
/// the promise section is not empty (it must decode), else version 1.
pub fn write(parts: &Parts<'_>, out: &mut [u8]) -> Result<usize, WriteError> {
    let s = parts.sections;
    let count = |section, len: usize, width: usize, max: u32| {
        let n = u32::try_from(len / width).unwrap_or(u32::MAX);
        if n > max {
            Err(WriteError::Oversize {
                section,
                count: n,
                max,
            })
        } else {
            Ok(n)
        }
    };
    if !s.promise.is_empty() {
        Promise::decode(s.promise).ok_or(WriteError::BadPromise)?;
    }
    let version = if !s.identity.is_empty() {
        identity::check(s.identity, parts.goals).ok_or(WriteError::BadIdentity)?;
        VERSION_3
    } else if !s.promise.is_empty() {
        VERSION_2
    } else {
        VERSION_1
    };
    let mut wire = Wire {
        header: Header {
            magic: MAGIC,
            version,
            domain: parts.domain.code(),
            total_len: 0,
            actions: count(Section::Actions, s.actions.len(), ACTION_BYTES, MAX_ACTIONS)?,
            sensors: count(Section::Sensors, s.sensors.len(), SENSOR_BYTES, MAX_SENSORS)?,
            nodes: count(Section::Nodes, s.nodes.len(), NODE_BYTES, MAX_NODES)?,
            edges: count(Section::Edges, s.edges.len(), EDGE_BYTES, MAX_EDGES)?,
            goals: count(Section::Goals, parts.goals as usize, 1, MAX_GOALS)?,
            root: parts.root,
            max_depth: parts.max_depth,
        },
        sections: s,
    };
    count(Section::Data, s.data.len(), 1, MAX_DATA)?;
    count(Section::Rig, s.rig.len(), 1, MAX_RIG)?;
    // total_len is a varint inside the header: iterate until it is stable.
    for _ in 0..4 {
        let body = postcard::to_slice(&wire, out)
            .map_err(|_| WriteError::BufferTooSmall)?
            .len();
        let total = body + 4;
        if wire.header.total_len as usize == total {
            let crc = crc32(out.get(..body).ok_or(WriteError::BufferTooSmall)?).to_le_bytes();
            out.get_mut(body..total)
                .ok_or(WriteError::BufferTooSmall)?
                .copy_from_slice(&crc);
            return Ok(total);
        }
        wire.header.total_len = total as u32;
    }
    Err(WriteError::BufferTooSmall)
}
