//! Executor cost on the Cortex-M4: runs the plan at PLAN as many times as
//! the word at BENCH says, against an in-firmware rig that does no I/O
//! (reading `k mod branches` at the k-th sensing, as the host benchmark
//! does), prints the steps taken over semihosting and exits. Counting the
//! instructions of two run counts and dividing their difference by the
//! difference in steps gives instructions per step
//! (`scripts/firmware-bench`).
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use gwn_mps2_an386 as board;
use gwn_runtime::{Action, Execution, Plan, Rig, Sensor, Step};

struct Cycle(u32);

impl Rig for Cycle {
    type Error = ();
    fn act(&mut self, action: Action) -> Result<(), ()> {
        black_box(action);
        Ok(())
    }
    fn sense(&mut self, sensor: Sensor) -> Result<i32, ()> {
        self.0 = self.0.wrapping_add(1);
        Ok((self.0 % u32::from(sensor.branches().max(1))) as i32)
    }
    fn safe_state(&mut self) -> Result<(), ()> {
        Ok(())
    }
}

#[entry]
fn main() -> ! {
    let plan = match Plan::from_region(board::plan_region()) {
        Ok(p) => p,
        Err(e) => board::exit(e.code().number()),
    };
    let mut rig = Cycle(0);
    let mut steps = 0u32;
    for _ in 0..board::bench_runs() {
        let mut exec = Execution::new(black_box(&plan));
        while let Ok(step) = exec.step(&mut rig) {
            if let Step::Finished(_) = step {
                break;
            }
            steps += 1;
        }
    }
    cortex_m_semihosting::hprintln!("steps {}", steps);
    board::exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    board::exit(255)
}
