//! A flash model over memory: what the host, the tests and QEMU's
//! mps2-an386 (whose "flash" is RAM) store plans in. It keeps NOR flash's
//! rules, so that code which breaks them fails here as on a chip: erase
//! works on whole units and sets them to 0xFF; a write is aligned, and only
//! to bytes that are erased.

use super::Mapped;
use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};

/// Erase unit and write granule of the model (those of small NOR parts).
pub const ERASE_BYTES: usize = 4096;
pub const WRITE_BYTES: usize = 4;

pub struct RamFlash<'m> {
    memory: &'m mut [u8],
}

impl<'m> RamFlash<'m> {
    pub fn new(memory: &'m mut [u8]) -> RamFlash<'m> {
        RamFlash { memory }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlashError {
    NotAligned,
    OutOfBounds,
    /// A write to bytes not erased first.
    NotErased,
}

impl NorFlashError for FlashError {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            FlashError::NotAligned => NorFlashErrorKind::NotAligned,
            FlashError::OutOfBounds => NorFlashErrorKind::OutOfBounds,
            FlashError::NotErased => NorFlashErrorKind::Other,
        }
    }
}

impl ErrorType for RamFlash<'_> {
    type Error = FlashError;
}

impl RamFlash<'_> {
    fn range(
        &self,
        at: u32,
        len: usize,
        align: usize,
    ) -> Result<core::ops::Range<usize>, FlashError> {
        let start = at as usize;
        if !start.is_multiple_of(align) || !len.is_multiple_of(align) {
            return Err(FlashError::NotAligned);
        }
        let end = start.checked_add(len).ok_or(FlashError::OutOfBounds)?;
        if end > self.memory.len() {
            return Err(FlashError::OutOfBounds);
        }
        Ok(start..end)
    }
}

impl ReadNorFlash for RamFlash<'_> {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), FlashError> {
        let r = self.range(offset, bytes.len(), 1)?;
        bytes.copy_from_slice(self.memory.get(r).ok_or(FlashError::OutOfBounds)?);
        Ok(())
    }

    fn capacity(&self) -> usize {
        self.memory.len()
    }
}

impl NorFlash for RamFlash<'_> {
    const WRITE_SIZE: usize = WRITE_BYTES;
    const ERASE_SIZE: usize = ERASE_BYTES;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), FlashError> {
        let len = (to as usize)
            .checked_sub(from as usize)
            .ok_or(FlashError::OutOfBounds)?;
        let r = self.range(from, len, ERASE_BYTES)?;
        self.memory
            .get_mut(r)
            .ok_or(FlashError::OutOfBounds)?
            .fill(0xFF);
        Ok(())
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), FlashError> {
        let r = self.range(offset, bytes.len(), WRITE_BYTES)?;
        let target = self.memory.get_mut(r).ok_or(FlashError::OutOfBounds)?;
        if target.iter().any(|b| *b != 0xFF) {
            return Err(FlashError::NotErased);
        }
        target.copy_from_slice(bytes);
        Ok(())
    }
}

impl Mapped for RamFlash<'_> {
    fn mapped(&self) -> &[u8] {
        self.memory
    }
}
