//! Plans as flash images: the raw table (`bin`), or Intel HEX placed at a
//! board's PLAN address (`hex`), for `gwn plan --format`.

use crate::io::{Failure, Input};
use gwn_firmware::board::{PlanRegion, PLAN_REGIONS};
use gwn_runtime::envelope::{self, PublicKey, Seal};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// The table as it is (load it at the board's PLAN address).
    Bin,
    /// Intel HEX with the PLAN address in it.
    Hex,
}

/// Where the plan goes: an address, or a board's PLAN region.
#[derive(Clone, Copy, Debug)]
pub struct Base {
    pub address: u32,
    /// The board whose region this is, when known.
    pub region: Option<PlanRegion>,
}

/// `--base`: a board name (mps2-an386, stm32f407) or an address (0x… or
/// decimal). An address at the start of a board's PLAN region counts as
/// that board's.
pub fn base(text: Option<&str>) -> Result<Base, Failure> {
    let Some(text) = text else {
        let r = PLAN_REGIONS[0];
        return Ok(Base {
            address: r.start,
            region: Some(r),
        });
    };
    if let Some(r) = PLAN_REGIONS.iter().find(|r| r.board == text) {
        return Ok(Base {
            address: r.start,
            region: Some(*r),
        });
    }
    let parsed = match text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")) {
        Some(hex) => u32::from_str_radix(hex, 16),
        None => text.parse(),
    };
    let boards: Vec<&str> = PLAN_REGIONS.iter().map(|r| r.board).collect();
    let address = parsed.map_err(|_| {
        Failure::input(format!(
            "--base {text}: expected an address (0x00030000) or a board ({})",
            boards.join(", ")
        ))
    })?;
    Ok(Base {
        address,
        region: PLAN_REGIONS.iter().find(|r| r.start == address).copied(),
    })
}

/// The bytes to write for `table`: checked against the board's region,
/// and as HEX records from `base` if asked.
pub fn image(table: &[u8], format: Format, base: &Base) -> Result<Vec<u8>, Failure> {
    if let Some(r) = &base.region {
        if table.len() > r.slot_len() as usize {
            // The board's region is a limit, like the format's (exit 4).
            return Err(Failure::limit(format!(
                    "the plan is {} bytes, more than the {} bytes of a plan slot in {}'s PLAN region (--base ADDR places it elsewhere; nothing was written)",
                    table.len(),
                    r.slot_len(),
                    r.board
                ),
            ));
        }
    }
    let end = u64::from(base.address) + table.len() as u64;
    if end > 1 << 32 {
        return Err(Failure::input(format!(
            "the plan ({} bytes) does not fit below 4 GiB from {:#010x}",
            table.len(),
            base.address
        )));
    }
    match format {
        Format::Bin => Ok(table.to_vec()),
        Format::Hex => hex(table, base.address),
    }
}

fn hex(table: &[u8], base: u32) -> Result<Vec<u8>, Failure> {
    let mut records = Vec::new();
    let mut upper = None;
    for (k, chunk) in table.chunks(16).enumerate() {
        let address = base + (k * 16) as u32;
        let high = (address >> 16) as u16;
        if upper != Some(high) {
            records.push(ihex::Record::ExtendedLinearAddress(high));
            upper = Some(high);
        }
        // A chunk never crosses a 64 KiB boundary when base is 16-aligned;
        // split it where it would.
        let room = 0x1_0000 - (address & 0xFFFF) as usize;
        let (a, b) = chunk.split_at(chunk.len().min(room));
        records.push(ihex::Record::Data {
            offset: address as u16,
            value: a.to_vec(),
        });
        if !b.is_empty() {
            let high = high.wrapping_add(1);
            records.push(ihex::Record::ExtendedLinearAddress(high));
            upper = Some(high);
            records.push(ihex::Record::Data {
                offset: 0,
                value: b.to_vec(),
            });
        }
    }
    records.push(ihex::Record::EndOfFile);
    let text = ihex::create_object_file_representation(&records)
        .map_err(|e| Failure::input(format!("cannot write Intel HEX: {e}")))?;
    Ok((text + "\n").into_bytes())
}

/// A plan file's table: the file as it is, or the data of the Intel HEX
/// image `gwn plan --format hex` writes, with the image's address; for a
/// signed plan, the table inside its envelope.
pub struct Table {
    /// The table.
    pub bytes: Vec<u8>,
    /// What goes into the PLAN region: the envelope of a signed plan, else
    /// the table.
    pub image: Vec<u8>,
    /// A signed plan's envelope fields.
    pub seal: Option<Seal>,
    pub hex_at: Option<u32>,
}

/// Reads the plan at `path`: a file whose first character is `:` is Intel
/// HEX, whose records must check out and hold one run of bytes; a file
/// (or HEX data) starting `GWNS` is a signed plan, whose envelope must
/// decode (its signature is checked where a key is given: `gwn verify
/// --key`).
pub fn read_plan(input: Input, path: &std::path::Path) -> Result<Table, Failure> {
    let bytes = input.read(path)?;
    let (image, hex_at) = if bytes.first() == Some(&b':') {
        let (table, at) = from_hex(&bytes).map_err(|(line, why)| {
            Failure::input(format!("{}:{line}:1: Intel HEX: {why}", path.display()))
        })?;
        (table, Some(at))
    } else {
        (bytes, None)
    };
    if !envelope::is_envelope(&image) {
        return Ok(Table {
            bytes: image.clone(),
            image,
            seal: None,
            hex_at,
        });
    }
    let env = envelope::Envelope::parse(&image).map_err(|c| {
        Failure::input(format!(
            "{}: a signed plan whose envelope does not decode: {c} (truncated, or a length beyond its {} bytes)",
            path.display(),
            image.len()
        ))
        .in_file(path)
    })?;
    if env.len() != image.len() {
        return Err(Failure::input(format!(
            "{}: {} bytes after the signed plan's {}",
            path.display(),
            image.len() - env.len(),
            env.len()
        ))
        .in_file(path));
    }
    Ok(Table {
        bytes: env.table.to_vec(),
        seal: Some(env.seal),
        hex_at,
        image,
    })
}

/// Checks a signed plan's signature against `key`: `Ok` with the key id,
/// else why not (an unsigned plan, another key, a bad signature).
pub fn check_signature(table: &Table, key: &PublicKey) -> Result<(), String> {
    let Some(seal) = table.seal else {
        return Err("the plan is not signed".into());
    };
    if seal.key_id != envelope::key_id(key) {
        return Err(format!(
            "signed by key {}, not by the key given ({})",
            hex::encode(seal.key_id),
            hex::encode(envelope::key_id(key))
        ));
    }
    match envelope::Envelope::parse(&table.image) {
        Ok(env) if env.verify(key) => Ok(()),
        _ => Err(format!(
            "the signature does not check out under key {}: a byte of the envelope changed",
            hex::encode(seal.key_id)
        )),
    }
}

/// The data of an Intel HEX image and its first address; else the line
/// (from 1) and what is wrong there.
fn from_hex(text: &[u8]) -> Result<(Vec<u8>, u32), (usize, String)> {
    let text = std::str::from_utf8(text).map_err(|e| {
        let line = 1 + text[..e.valid_up_to()]
            .iter()
            .filter(|b| **b == b'\n')
            .count();
        (line, "not text".to_string())
    })?;
    let mut data = Vec::new();
    let mut start = None;
    let mut upper = 0u32;
    let mut ended = false;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let record = raw.trim_end_matches('\r');
        if record.trim().is_empty() {
            continue;
        }
        if ended {
            return Err((line, "a record after the end-of-file record".into()));
        }
        let shown: String = record.chars().take(24).collect();
        let r = ihex::Record::from_record_string(record)
            .map_err(|e| (line, format!("record `{shown}`: {e}")))?;
        match r {
            ihex::Record::Data { offset, value } => {
                let address = upper + u32::from(offset);
                let next = start.map(|s: u32| u64::from(s) + data.len() as u64);
                if next.is_some_and(|n| n != u64::from(address)) {
                    return Err((
                        line,
                        format!(
                            "data at {address:#010x}, expected {:#010x}: a plan is one run of bytes",
                            next.unwrap_or(0)
                        ),
                    ));
                }
                start.get_or_insert(address);
                data.extend_from_slice(&value);
            }
            ihex::Record::ExtendedLinearAddress(high) => upper = u32::from(high) << 16,
            ihex::Record::ExtendedSegmentAddress(segment) => upper = u32::from(segment) << 4,
            ihex::Record::StartLinearAddress(_) | ihex::Record::StartSegmentAddress { .. } => {}
            ihex::Record::EndOfFile => ended = true,
        }
    }
    let lines = text.lines().count().max(1);
    if !ended {
        return Err((lines, "no end-of-file record (:00000001FF)".into()));
    }
    match start {
        Some(at) => Ok((data, at)),
        None => Err((lines, "no data records".into())),
    }
}
