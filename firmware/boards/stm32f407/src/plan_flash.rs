//! The PLAN sectors (8 to 11) as the plan store's flash: the HAL's
//! `NorFlash` on the whole flash, offset to the region, unlocked only for
//! each erase and write, and read in place through the HAL's memory-mapped
//! view.

use embedded_storage::nor_flash::{ErrorType, NorFlash, ReadNorFlash};
use gwn_firmware::store::Mapped;
use stm32f4xx_hal::flash::{Error, FlashExt, LockedFlash, UnlockedFlash};

pub struct PlanFlash {
    flash: LockedFlash,
    /// The region's offset in the flash, and its length.
    base: u32,
    len: u32,
}

impl PlanFlash {
    /// The region `[start, start + len)` (addresses) of `flash`; `None`
    /// when it is not inside it.
    pub fn new(flash: LockedFlash, start: u32, len: u32) -> Option<PlanFlash> {
        let base = start.checked_sub(flash.address() as u32)?;
        let end = base.checked_add(len)? as usize;
        (end <= flash.len()).then_some(PlanFlash { flash, base, len })
    }
}

impl ErrorType for PlanFlash {
    type Error = Error;
}

impl ReadNorFlash for PlanFlash {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Error> {
        let at = offset as usize;
        let src = self
            .mapped()
            .get(at..at + bytes.len())
            .ok_or(Error::ProgrammingAlignment)?;
        bytes.copy_from_slice(src);
        Ok(())
    }

    fn capacity(&self) -> usize {
        self.len as usize
    }
}

impl NorFlash for PlanFlash {
    const WRITE_SIZE: usize = <UnlockedFlash<'static> as NorFlash>::WRITE_SIZE;
    const ERASE_SIZE: usize = <UnlockedFlash<'static> as NorFlash>::ERASE_SIZE;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), Error> {
        if to > self.len || from > to {
            return Err(Error::ProgrammingAlignment);
        }
        let mut unlocked = self.flash.unlocked();
        NorFlash::erase(&mut unlocked, self.base + from, self.base + to)
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Error> {
        let end = offset as usize + bytes.len();
        if end > self.len as usize {
            return Err(Error::ProgrammingAlignment);
        }
        let mut unlocked = self.flash.unlocked();
        NorFlash::write(&mut unlocked, self.base + offset, bytes)
    }
}

impl Mapped for PlanFlash {
    fn mapped(&self) -> &[u8] {
        let (at, len) = (self.base as usize, self.len as usize);
        self.flash.read().get(at..at + len).unwrap_or(&[])
    }
}
