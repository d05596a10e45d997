//! Plans as flash images: the raw table (`bin`), or Intel HEX placed at a
//! board's PLAN address (`hex`), for `gwn plan --format`.

use crate::io::Failure;
use gwn_firmware::board::{PlanRegion, PLAN_REGIONS};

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
        Failure(
            1,
            format!(
                "--base {text}: expected an address (0x00030000) or a board ({})",
                boards.join(", ")
            ),
        )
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
        if table.len() > r.len as usize {
            return Err(Failure(
                1,
                format!(
                    "the plan is {} bytes, more than the {} bytes of {}'s PLAN region",
                    table.len(),
                    r.len,
                    r.board
                ),
            ));
        }
    }
    let end = u64::from(base.address) + table.len() as u64;
    if end > 1 << 32 {
        return Err(Failure(
            1,
            format!(
                "the plan ({} bytes) does not fit below 4 GiB from {:#010x}",
                table.len(),
                base.address
            ),
        ));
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
        .map_err(|e| Failure(1, format!("cannot write Intel HEX: {e}")))?;
    Ok((text + "\n").into_bytes())
}
