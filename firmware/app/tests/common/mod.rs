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

/// A region as a probe flashes it: one image at its start, erased beyond.
pub fn flashed(image: &[u8]) -> Vec<u8> {
    let mut m = vec![0xFF; REGION];
    m[..image.len()].copy_from_slice(image);
    m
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

/// How the operation the power is cut in leaves the flash.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tear {
    /// Not begun.
    None,
    /// The first half of its bytes written or erased, the rest untouched.
    Half,
    /// Every byte of it half done, bit by bit: a write has cleared some of
    /// the bits it clears, an erase has set some of the bits it sets (a
    /// pseudo-random choice from `seed`), as NOR flash cut mid-operation.
    Bits(u64),
}

/// A flash that loses power after `budget` erases and writes: the one
/// after is cut short as `tear` says, and every later one fails.
/// Otherwise it is [`RamFlash`], with its rules.
pub struct CutFlash<'m> {
    pub memory: &'m mut [u8],
    pub budget: usize,
    pub tear: Tear,
    pub ops: usize,
}

impl<'m> CutFlash<'m> {
    pub fn new(memory: &'m mut [u8], budget: usize, tear: Tear) -> Self {
        CutFlash {
            memory,
            budget,
            tear,
            ops: 0,
        }
    }

    /// Whether this operation may go on: `Ok(None)` whole, `Ok(Some(tear))`
    /// cut short, `Err` not at all.
    fn spend(&mut self) -> Result<Option<Tear>, FlashError> {
        self.ops += 1;
        if self.ops <= self.budget {
            Ok(None)
        } else if self.ops == self.budget + 1 && self.tear != Tear::None {
            Ok(Some(self.tear))
        } else {
            Err(FlashError::OutOfBounds)
        }
    }
}

/// A pseudo-random byte stream (xorshift64*).
fn noise(seed: u64) -> impl FnMut() -> u8 {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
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
        let tear = self.spend()?;
        // The rules first: a torn erase is still a valid one.
        let mut check = vec![0u8; self.memory.len()];
        RamFlash::new(&mut check).erase(from, to)?;
        let (from, to) = (from as usize, to as usize);
        match tear {
            None => return RamFlash::new(self.memory).erase(from as u32, to as u32),
            Some(Tear::Half) => self.memory[from..from + (to - from) / 2].fill(0xFF),
            Some(Tear::Bits(seed)) => {
                let mut r = noise(seed);
                self.memory[from..to].iter_mut().for_each(|b| *b |= r());
            }
            Some(Tear::None) => {}
        }
        Err(FlashError::OutOfBounds)
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), FlashError> {
        let Some(tear) = self.spend()? else {
            return RamFlash::new(self.memory).write(offset, bytes);
        };
        // The rules first, on a copy: a torn write is still a valid one.
        let mut check = self.memory.to_vec();
        RamFlash::new(&mut check).write(offset, bytes)?;
        let at = offset as usize;
        match tear {
            Tear::Half => {
                let half = bytes.len() / 2 / WRITE_BYTES * WRITE_BYTES;
                self.memory[at..at + half].copy_from_slice(&bytes[..half]);
            }
            Tear::Bits(seed) => {
                let mut r = noise(seed);
                for (m, b) in self.memory[at..at + bytes.len()].iter_mut().zip(bytes) {
                    *m &= *b | r();
                }
            }
            Tear::None => {}
        }
        Err(FlashError::OutOfBounds)
    }
}

impl Mapped for CutFlash<'_> {
    fn mapped(&self) -> &[u8] {
        self.memory
    }
}
