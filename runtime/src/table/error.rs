//! Why a table was rejected: the loader's errors and their fault codes.

use super::{Section, VERSION, VERSION_1};
use crate::code::Code;
use core::fmt;

/// Why a table was rejected. [`LoadError::code`] gives each its stable
/// fault code ([`crate::code`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadError {
    /// The region holds no plan: it is blank (erased flash reads 0xFF,
    /// an unloaded emulated region 0x00).
    NoPlan,
    /// The bytes end before the table does.
    Truncated {
        expected: Option<u32>,
        got: usize,
    },
    BadMagic,
    UnsupportedVersion(u16),
    /// More bytes than the header's length.
    TrailingBytes {
        expected: u32,
        got: usize,
    },
    CrcMismatch {
        stored: u32,
        computed: u32,
    },
    /// A count above what the format allows.
    Oversize {
        section: Section,
        count: u32,
        max: u32,
    },
    UnknownDomain(u8),
    /// The header or section framing does not decode.
    Malformed,
    /// A section's length disagrees with the header's count.
    SectionSize {
        section: Section,
        len: usize,
        expected: usize,
    },
    /// A record with an unknown tag or non-zero reserved bits.
    BadRecord {
        section: Section,
        index: u32,
    },
    /// An index (`what`) in node `node` that points past its table.
    IndexOutOfRange {
        node: u32,
        what: Section,
        index: u32,
        count: u32,
    },
    /// An edge from `from` to a node that is not after it.
    NonForwardEdge {
        from: u32,
        to: u32,
    },
    /// Record `index` of `section` (an action or sensor) is of another
    /// domain than the header's.
    ForeignRecord {
        section: Section,
        index: u32,
    },
    /// A data or rig section the header's domain does not have, or the
    /// rig section of another domain.
    ForeignSection {
        section: Section,
    },
    /// A version-2 table whose promise section does not decode, or has a
    /// value out of range ([`super::promise`]).
    BadPromise,
    /// A version-3 table whose identity section is invalid
    /// ([`super::identity`]).
    BadIdentity,
    /// A hopeful or give-up node in a controller built without the feature
    /// `hopeful`.
    UnsupportedLeaf {
        node: u32,
    },
}

impl LoadError {
    pub fn code(&self) -> Code {
        match self {
            LoadError::NoPlan => Code::NoPlan,
            LoadError::Truncated { .. } => Code::Truncated,
            LoadError::BadMagic => Code::BadMagic,
            LoadError::UnsupportedVersion(_) => Code::UnsupportedVersion,
            LoadError::TrailingBytes { .. } => Code::TrailingBytes,
            LoadError::CrcMismatch { .. } => Code::CrcMismatch,
            LoadError::Oversize { .. } => Code::Oversize,
            LoadError::UnknownDomain(_) => Code::UnknownDomain,
            LoadError::Malformed => Code::Malformed,
            LoadError::SectionSize { .. } => Code::SectionSize,
            LoadError::BadRecord { .. } => Code::BadRecord,
            LoadError::IndexOutOfRange { .. } => Code::IndexOutOfRange,
            LoadError::NonForwardEdge { .. } => Code::NonForwardEdge,
            LoadError::ForeignRecord { .. } | LoadError::ForeignSection { .. } => {
                Code::ForeignRecord
            }
            LoadError::BadPromise => Code::BadPromise,
            LoadError::BadIdentity => Code::BadIdentity,
            LoadError::UnsupportedLeaf { .. } => Code::UnsupportedLeaf,
        }
    }
}

impl core::error::Error for LoadError {}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            LoadError::NoPlan => write!(f, "no plan: the region is blank"),
            LoadError::Truncated {
                expected: Some(e),
                got,
            } => write!(f, "table truncated: {got} of {e} bytes"),
            LoadError::Truncated {
                expected: None,
                got,
            } => {
                write!(f, "table truncated: {got} bytes end inside the header")
            }
            LoadError::BadMagic => write!(f, "not a gwn plan (wrong magic bytes)"),
            LoadError::UnsupportedVersion(v) => {
                write!(
                    f,
                    "table format version {v} is not supported (this runtime reads {VERSION_1} to {VERSION})"
                )
            }
            LoadError::TrailingBytes { expected, got } => {
                write!(f, "{got} bytes where the header says {expected}")
            }
            LoadError::CrcMismatch { stored, computed } => {
                write!(
                    f,
                    "CRC mismatch: stored {stored:08x}, computed {computed:08x}"
                )
            }
            LoadError::Oversize {
                section,
                count,
                max,
            } => write!(f, "{section:?}: count {count} exceeds the limit {max}"),
            LoadError::UnknownDomain(d) => write!(f, "unknown domain kind {d}"),
            LoadError::Malformed => write!(f, "table sections do not decode"),
            LoadError::SectionSize {
                section,
                len,
                expected,
            } => write!(
                f,
                "{section:?} section is {len} bytes, header implies {expected}"
            ),
            LoadError::BadRecord { section, index } => {
                write!(f, "{section:?} record {index} is invalid")
            }
            LoadError::IndexOutOfRange {
                node,
                what,
                index,
                count,
            } => write!(
                f,
                "node {node}: {what:?} index {index} out of range (count {count})"
            ),
            LoadError::NonForwardEdge { from, to } => {
                write!(f, "node {from} links back to node {to}")
            }
            LoadError::ForeignRecord { section, index } => {
                write!(
                    f,
                    "{section:?} record {index} belongs to another domain than the table's"
                )
            }
            LoadError::ForeignSection { section } => {
                write!(
                    f,
                    "the {section:?} section belongs to another domain than the table's"
                )
            }
            LoadError::BadPromise => write!(f, "the promise section is invalid"),
            LoadError::BadIdentity => write!(f, "the identity section is invalid"),
            LoadError::UnsupportedLeaf { node } => write!(
                f,
                "node {node} is a hopeful or give-up leaf, which this controller does not run"
            ),
        }
    }
}
