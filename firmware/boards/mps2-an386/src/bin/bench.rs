//! Executor cost on the Cortex-M4: runs the plan at PLAN as many times as
//! the word at BENCH says, against an in-firmware rig that does no I/O
//! (the host benchmark's, runtime/examples/common/cycle.rs), prints the
//! steps taken over semihosting and exits. Counting the instructions of
//! two run counts and dividing their difference by the difference in
//! steps gives instructions per step (`scripts/firmware-bench`).
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use gwn_mps2_an386 as board;
use gwn_runtime::{Execution, Plan, Step};

// The host benchmark's rig, compiled here as this binary's own code.
#[path = "../../../../../runtime/examples/common/cycle.rs"]
mod cycle;
use cycle::Cycle;

#[entry]
fn main() -> ! {
    let Some(region) = board::take_plan_region() else {
        board::exit(255)
    };
    let plan = match Plan::from_region(region) {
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
