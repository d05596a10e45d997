//! The rig both executor benchmarks run against (`exec_steps` on the host,
//! the mps2-an386 board's `bench` binary in QEMU, which includes this file
//! by path so that each compiles it as its own code): it reads `k mod
//! branches` on the k-th sensing, so runs take every branch, and does no
//! I/O, so the cost measured is the executor's.

use core::hint::black_box;
use gwn_runtime::{Action, Rig, Sensor};

pub struct Cycle(pub u32);

impl Rig for Cycle {
    type Error = ();
    fn act(&mut self, action: Action) -> Result<(), ()> {
        black_box(action);
        Ok(())
    }
    fn sense(&mut self, sensor: Sensor) -> Result<i32, ()> {
        self.0 = self.0.wrapping_add(1);
        // A sensor of no branches does not load; the guard keeps the
        // division total anyway.
        Ok((self.0 % u32::from(sensor.branches().max(1))) as i32)
    }
    fn safe_state(&mut self) -> Result<(), ()> {
        Ok(())
    }
}
