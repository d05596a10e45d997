//! Cost on the Cortex-M4, counted by a TCG plugin over two run counts
//! (`scripts/firmware-bench`, `scripts/verify-bench`): with a table at
//! PLAN, runs it as many times as the word at BENCH says, against an
//! in-firmware rig that does no I/O (the host benchmark's,
//! runtime/examples/common/cycle.rs), and prints the steps taken; with a
//! signed plan there, checks its signature that many times against the
//! first key of KEYS and prints how many checked out. Counting the
//! instructions of two run counts and dividing their difference by the
//! difference in steps (or checks) gives instructions per step (or per
//! signature check).
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use gwn_mps2_an386 as board;
use gwn_runtime::envelope::{self, Envelope};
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
    if envelope::is_envelope(region) {
        verify(region)
    }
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

fn verify(region: &[u8]) -> ! {
    let env = match Envelope::parse(region) {
        Ok(e) => e,
        Err(c) => board::exit(c.number()),
    };
    let Ok(keys) = gwn_firmware::keyring::decode(board::key_region()) else {
        board::exit(gwn_runtime::Code::UnknownKey.number())
    };
    let Some(key) = keys.first() else {
        board::exit(gwn_runtime::Code::UnknownKey.number())
    };
    let mut ok = 0u32;
    for _ in 0..board::bench_runs() {
        if black_box(&env).verify(black_box(key)) {
            ok += 1;
        }
    }
    cortex_m_semihosting::hprintln!("verified {} of {} bytes", ok, env.len());
    board::exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    board::exit(255)
}
