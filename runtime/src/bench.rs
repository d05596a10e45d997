//! A rig for measuring the executor alone, on the host
//! (`scripts/bench-executor`) and on the Cortex-M4 (`scripts/firmware-bench`).

use crate::exec::Rig;
use crate::table::{Action, Reading, Sensor};
use core::hint::black_box;

/// Does no I/O and reads `k mod branches` at the k-th sensing, so that
/// runs take every branch.
#[derive(Clone, Copy, Debug, Default)]
pub struct CycleRig(u32);

impl Rig for CycleRig {
    type Error = ();
    #[inline]
    fn act(&mut self, action: Action) -> Result<(), ()> {
        black_box(action);
        Ok(())
    }
    #[inline]
    fn sense(&mut self, sensor: Sensor) -> Result<Reading, ()> {
        self.0 = self.0.wrapping_add(1);
        // A sensor record with no branches fails to load; the guard keeps a
        // division by zero out of the measurement all the same.
        Ok((self.0 % u32::from(sensor.branches().max(1))) as Reading)
    }
    #[inline]
    fn safe_state(&mut self) -> Result<(), ()> {
        Ok(())
    }
}
