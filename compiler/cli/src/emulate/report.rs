//! What an update reports (`gwn upload --json`, `gwn emulate --upload`'s
//! `upload` field), and the faults a host may put into its own side of
//! one to test the controller: shared by the serial link's transfer and
//! the CAN one.

use gwn_runtime::Code;
use serde::Serialize;

/// A fault code the controller reported, by number and name.
#[derive(Clone, Debug, Serialize)]
pub struct Refusal {
    pub code: u8,
    pub name: String,
}

impl Refusal {
    pub fn of(code: u8) -> Refusal {
        Refusal {
            code,
            name: Code::from_number(code).map_or("unknown", Code::name).into(),
        }
    }
}

/// The `--json` report of `gwn upload`. Field names are a contract.
#[derive(Clone, Debug, Serialize, Default)]
pub struct UploadReport {
    /// The id of the plan uploaded (`{:08x}`).
    pub plan_id: String,
    /// Its sequence number (null: unsigned).
    pub sequence: Option<u32>,
    /// The slot it went to (null: refused before it was in force).
    pub slot: Option<u8>,
    pub bytes: usize,
    pub chunks: usize,
    /// Messages sent again (an answer lost or late, or a chunk refused
    /// for its place).
    pub retries: u32,
    pub seconds: f64,
    /// Why the controller refused the update (null: it is in force).
    pub refused: Option<Refusal>,
    /// The plan id the controller runs afterwards (null: none).
    pub running: Option<String>,
    /// The slot the controller fell back from, and why, if it did.
    pub fell_back: Option<Refusal>,
    /// Serial: bytes on the wire both ways (frames, delimiters, the
    /// controller's log lines and boot messages too); CAN: data bytes.
    pub wire_bytes: usize,
    /// CAN frames both ways (0 on serial).
    pub frames: usize,
    /// What the wire alone takes: serial at 115,200 baud 8N1 (10 bits a
    /// byte); CAN at 500 kbit/s with every frame at its worst-case bit
    /// stuffing. Without the controller's flash and check time.
    pub link_seconds: f64,
}

/// Faults the host puts into its own side of an update, to test the
/// controller's recovery (`gwn upload --fault`): each names the chunk, by
/// its number from 0, that it applies to once.
#[derive(Clone, Debug, Default)]
pub struct Faults {
    /// Not sent the first time.
    pub lose: Option<usize>,
    /// Sent twice.
    pub repeat: Option<usize>,
    /// One byte of its frame flipped.
    pub corrupt: Option<usize>,
    /// Sent after the chunk that follows it.
    pub reorder: Option<usize>,
    /// Another host begins its own update before this chunk.
    pub interleave: Option<usize>,
    /// The host stops once this chunk is answered, the update unfinished
    /// (a power cut, with the controller's memory kept).
    pub cut: Option<usize>,
}

/// A refusal as reports carry it.
pub fn refusal(code: u8) -> Refusal {
    Refusal::of(code)
}
