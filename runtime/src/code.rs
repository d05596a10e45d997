//! Stable fault codes: one number and one short name for every way loading
//! or running a plan can fail. Firmware logs, QEMU exit statuses, `gwn
//! emulate` reports and CAN fault frames all use these.
//!
//! | code | name | what |
//! |---|---|---|
//! | 2 | `no-plan` | the plan region is blank (erased flash, or zeros) |
//! | 3 | `truncated` | the bytes end before the table does |
//! | 4 | `bad-magic` | not a gwn plan |
//! | 5 | `unsupported-version` | a table format this runtime does not read |
//! | 6 | `trailing-bytes` | more bytes than the header's length |
//! | 7 | `crc-mismatch` | the stored CRC-32 is not the table's |
//! | 8 | `oversize` | a count above what the format allows |
//! | 9 | `unknown-domain` | a domain code the format does not define |
//! | 10 | `malformed` | the header or section framing does not decode |
//! | 11 | `section-size` | a section's length disagrees with its count |
//! | 12 | `bad-record` | a record with an unknown tag or bad fields |
//! | 13 | `index-out-of-range` | a record points past its table |
//! | 14 | `non-forward-edge` | an edge to a node not after its parent |
//! | 15 | `foreign-record` | a record or section of another domain than the table's |
//! | 16 | `wrong-domain` | a valid plan for a domain this controller cannot run |
//! | 17 | `bad-rig-config` | the plan's rig section does not suit this controller |
//! | 18 | `wrong-calibration` | the plan was made for another encoder calibration |
//! | 19 | `bad-promise` | a version-2 table's promise section is invalid |
//! | 20 | `unsupported-leaf` | a hopeful or give-up leaf, in a controller built without them |
//! | 21 | `bad-identity` | a version-3 table's identity section is invalid |
//! | 22 | `unsigned` | a plan without a signature, on a controller provisioned with keys |
//! | 23 | `unknown-key` | a plan signed by a key this controller does not hold |
//! | 24 | `wrong-board` | a signed plan for another board |
//! | 25 | `rollback` | a plan whose sequence number is below the running plan's |
//! | 26 | `bad-signature` | the signature does not check out: a byte changed, or a forged key id |
//! | 27 | `bad-envelope` | a signed envelope that does not decode (truncated, a size beyond its bytes, an unknown version) |
//! | 28 | `update-busy` | another host's update is in progress |
//! | 29 | `bad-chunk` | an update chunk out of order, or past the size begun or the slot's end |
//! | 30 | `incomplete` | a commit before every chunk of the update arrived |
//! | 31 | `flash-failed` | the plan store's flash refused an erase or a write |
//! | 32 | `unexpected-reading` | a reading the plan's model says cannot occur |
//! | 33 | `depth-exceeded` | more steps than the plan's stated depth |
//! | 34 | `corrupt` | a record could not be read (impossible after loading) |
//! | 35 | `halted` | the run was stepped again after a fault |
//! | 36 | `aborted` | stopped by a watchdog or an emergency stop |
//! | 37 | `unsafe` | a fault, and then the safe state failed too |
//! | 38 | `misused` | the executor was given a result it did not ask for |
//! | 48 | `rig-failed` | the rig failed (no more specific code) |
//! | 49 | `timeout` | the rig's hardware or peer did not answer in time |
//! | 50 | `beyond-limit` | the action would take an actuator beyond its limit |
//! | 51 | `io-error` | a pin, PWM or bus error |
//! | 52 | `bad-frame` | a message from the peer that does not decode |
//! | 53 | `not-for-rig` | a record this rig cannot execute |
//! | 54 | `wrong-sequence` | a reply to a request other than the one pending |
//! | 55 | `wrong-reply` | a reply of another kind than the request asks for |
//! | 56 | `out-of-range` | a reading outside what the hardware can measure |
//! | 57 | `gripper-fault` | the gripper reported a fault, or refused a command |
//! | 58 | `heartbeat-lost` | the peer's heartbeat stopped |
//! | 59 | `no-contact` | a squeeze closed on nothing |
//!
//! Codes 0 and 1 are never used: 0 is success and 1 is what QEMU and most
//! tools exit with on their own errors. 255 is a firmware panic, which plan
//! data cannot cause.

use core::fmt;

/// A stable fault code; see the module doc for the table.
/// Exhaustive on purpose: the workspace matches it without `_` arms, so a
/// new variant makes the compiler list every place it touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Code {
    NoPlan = 2,
    Truncated = 3,
    BadMagic = 4,
    UnsupportedVersion = 5,
    TrailingBytes = 6,
    CrcMismatch = 7,
    Oversize = 8,
    UnknownDomain = 9,
    Malformed = 10,
    SectionSize = 11,
    BadRecord = 12,
    IndexOutOfRange = 13,
    NonForwardEdge = 14,
    ForeignRecord = 15,
    WrongDomain = 16,
    BadRigConfig = 17,
    WrongCalibration = 18,
    BadPromise = 19,
    UnsupportedLeaf = 20,
    BadIdentity = 21,
    Unsigned = 22,
    UnknownKey = 23,
    WrongBoard = 24,
    Rollback = 25,
    BadSignature = 26,
    BadEnvelope = 27,
    UpdateBusy = 28,
    BadChunk = 29,
    Incomplete = 30,
    FlashFailed = 31,
    UnexpectedReading = 32,
    DepthExceeded = 33,
    Corrupt = 34,
    Halted = 35,
    Aborted = 36,
    Unsafe = 37,
    Misused = 38,
    RigFailed = 48,
    Timeout = 49,
    BeyondLimit = 50,
    IoError = 51,
    BadFrame = 52,
    NotForRig = 53,
    WrongSequence = 54,
    WrongReply = 55,
    OutOfRange = 56,
    GripperFault = 57,
    HeartbeatLost = 58,
    NoContact = 59,
}

impl Code {
    /// Every code, in increasing order.
    pub const ALL: [Code; 49] = [
        Code::NoPlan,
        Code::Truncated,
        Code::BadMagic,
        Code::UnsupportedVersion,
        Code::TrailingBytes,
        Code::CrcMismatch,
        Code::Oversize,
        Code::UnknownDomain,
        Code::Malformed,
        Code::SectionSize,
        Code::BadRecord,
        Code::IndexOutOfRange,
        Code::NonForwardEdge,
        Code::ForeignRecord,
        Code::WrongDomain,
        Code::BadRigConfig,
        Code::WrongCalibration,
        Code::BadPromise,
        Code::UnsupportedLeaf,
        Code::BadIdentity,
        Code::Unsigned,
        Code::UnknownKey,
        Code::WrongBoard,
        Code::Rollback,
        Code::BadSignature,
        Code::BadEnvelope,
        Code::UpdateBusy,
        Code::BadChunk,
        Code::Incomplete,
        Code::FlashFailed,
        Code::UnexpectedReading,
        Code::DepthExceeded,
        Code::Corrupt,
        Code::Halted,
        Code::Aborted,
        Code::Unsafe,
        Code::Misused,
        Code::RigFailed,
        Code::Timeout,
        Code::BeyondLimit,
        Code::IoError,
        Code::BadFrame,
        Code::NotForRig,
        Code::WrongSequence,
        Code::WrongReply,
        Code::OutOfRange,
        Code::GripperFault,
        Code::HeartbeatLost,
        Code::NoContact,
    ];

    pub fn number(self) -> u8 {
        self as u8
    }

    /// The code with this number, if there is one.
    pub fn from_number(n: u8) -> Option<Code> {
        Code::ALL.into_iter().find(|c| c.number() == n)
    }

    pub fn name(self) -> &'static str {
        match self {
            Code::NoPlan => "no-plan",
            Code::Truncated => "truncated",
            Code::BadMagic => "bad-magic",
            Code::UnsupportedVersion => "unsupported-version",
            Code::TrailingBytes => "trailing-bytes",
            Code::CrcMismatch => "crc-mismatch",
            Code::Oversize => "oversize",
            Code::UnknownDomain => "unknown-domain",
            Code::Malformed => "malformed",
            Code::SectionSize => "section-size",
            Code::BadRecord => "bad-record",
            Code::IndexOutOfRange => "index-out-of-range",
            Code::NonForwardEdge => "non-forward-edge",
            Code::ForeignRecord => "foreign-record",
            Code::WrongDomain => "wrong-domain",
            Code::BadRigConfig => "bad-rig-config",
            Code::WrongCalibration => "wrong-calibration",
            Code::BadPromise => "bad-promise",
            Code::UnsupportedLeaf => "unsupported-leaf",
            Code::BadIdentity => "bad-identity",
            Code::Unsigned => "unsigned",
            Code::UnknownKey => "unknown-key",
            Code::WrongBoard => "wrong-board",
            Code::Rollback => "rollback",
            Code::BadSignature => "bad-signature",
            Code::BadEnvelope => "bad-envelope",
            Code::UpdateBusy => "update-busy",
            Code::BadChunk => "bad-chunk",
            Code::Incomplete => "incomplete",
            Code::FlashFailed => "flash-failed",
            Code::UnexpectedReading => "unexpected-reading",
            Code::DepthExceeded => "depth-exceeded",
            Code::Corrupt => "corrupt",
            Code::Halted => "halted",
            Code::Aborted => "aborted",
            Code::Unsafe => "unsafe",
            Code::Misused => "misused",
            Code::RigFailed => "rig-failed",
            Code::Timeout => "timeout",
            Code::BeyondLimit => "beyond-limit",
            Code::IoError => "io-error",
            Code::BadFrame => "bad-frame",
            Code::NotForRig => "not-for-rig",
            Code::WrongSequence => "wrong-sequence",
            Code::WrongReply => "wrong-reply",
            Code::OutOfRange => "out-of-range",
            Code::GripperFault => "gripper-fault",
            Code::HeartbeatLost => "heartbeat-lost",
            Code::NoContact => "no-contact",
        }
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.name(), self.number())
    }
}

/// How a rig's error is reported: its fault code. Rigs with nothing more
/// specific to say keep the default, [`Code::RigFailed`].
pub trait RigError {
    fn code(&self) -> Code {
        Code::RigFailed
    }
}

/// Rigs that cannot fail, and hand-made test rigs, report the default.
impl RigError for core::convert::Infallible {}
impl RigError for () {}
impl RigError for &'static str {}
