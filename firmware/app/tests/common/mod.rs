//! Shared by the store and update tests: a board, signing as the host
//! does it, shipped plans, and a flash that loses power.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use ed25519_dalek::{Signer, SigningKey};
use embedded_storage::nor_flash::{ErrorType, NorFlash, ReadNorFlash};
use gwn_firmware::board::CoSim;
use gwn_firmware::store::ram::{FlashError, RamFlash, ERASE_BYTES, WRITE_BYTES};
use gwn_firmware::store::Mapped;
use gwn_runtime::envelope::{self, PublicKey};

/// The emulated board, as the host build of the application is.
pub const MPS2: CoSim = CoSim {
    name: "mps2-an386",
    signed_for: "mps2-an386",
};

/// The PLAN region's size on mps2-an386.
pub const REGION: usize = 64 * 1024;

pub fn key(n: u8) -> SigningKey {
    SigningKey::from_bytes(&[n; 32])
}

pub fn public(k: &SigningKey) -> PublicKey {
    k.verifying_key().to_bytes()
}

/// `table` signed by `key` for `board` with `sequence`, as `gwn sign`
/// writes it.
pub fn sign(table: &[u8], key: &SigningKey, sequence: u32, board: &str) -> Vec<u8> {
    let mut out = envelope::header(&public(key), sequence, board, table.len())
        .unwrap()
        .to_vec();
    out.extend_from_slice(table);
    let sig = key.sign(&out);
    out.extend_from_slice(&sig.to_bytes());
    out
}

/// A shipped plan's table.
pub fn plan(name: &str) -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The id of a table.
pub fn id(table: &[u8]) -> u32 {
    gwn_runtime::Plan::parse(table).unwrap().id()
}

/// A flash that loses power after `budget` erases and writes: the one
/// after is cut short (`torn`: the first half of its bytes written or
/// erased) or not done at all, and every later one fails. Otherwise it is
/// [`RamFlash`], with its rules.
pub struct CutFlash<'m> {
    pub memory: &'m mut [u8],
    pub budget: usize,
    pub torn: bool,
    pub ops: usize,
}

impl<'m> CutFlash<'m> {
    pub fn new(memory: &'m mut [u8], budget: usize, torn: bool) -> Self {
        CutFlash {
            memory,
            budget,
            torn,
            ops: 0,
        }
    }

    /// Whether this operation may go on: `Ok(true)` whole, `Ok(false)`
    /// torn, `Err` not at all.
    fn spend(&mut self) -> Result<bool, FlashError> {
        self.ops += 1;
        if self.ops <= self.budget {
            Ok(true)
        } else if self.ops == self.budget + 1 && self.torn {
            Ok(false)
        } else {
            Err(FlashError::OutOfBounds)
        }
    }
}

impl ErrorType for CutFlash<'_> {
    type Error = FlashError;
}

impl ReadNorFlash for CutFlash<'_> {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), FlashError> {
        RamFlash::new(self.memory).read(offset, bytes)
    }
    fn capacity(&self) -> usize {
        self.memory.len()
    }
}

impl NorFlash for CutFlash<'_> {
    const WRITE_SIZE: usize = WRITE_BYTES;
    const ERASE_SIZE: usize = ERASE_BYTES;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), FlashError> {
        let whole = self.spend()?;
        // The rules first: a torn erase is still a valid one.
        let mut check = vec![0u8; self.memory.len()];
        RamFlash::new(&mut check).erase(from, to)?;
        if whole {
            return RamFlash::new(self.memory).erase(from, to);
        }
        let (from, to) = (from as usize, to as usize);
        self.memory[from..from + (to - from) / 2].fill(0xFF);
        Err(FlashError::OutOfBounds)
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), FlashError> {
        if self.spend()? {
            return RamFlash::new(self.memory).write(offset, bytes);
        }
        let half = bytes.len() / 2 / WRITE_BYTES * WRITE_BYTES;
        if half > 0 {
            RamFlash::new(self.memory).write(offset, &bytes[..half])?;
        }
        Err(FlashError::OutOfBounds)
    }
}

impl Mapped for CutFlash<'_> {
    fn mapped(&self) -> &[u8] {
        self.memory
    }
}
