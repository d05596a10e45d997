//! Runs a plan many times against a trivial rig, for counting the
//! executor's instructions per step with callgrind (`scripts/bench-executor`).
//!
//! Usage: `exec_steps PLAN RUNS`; prints the total number of steps.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

#[path = "common/cycle.rs"]
mod cycle;

use cycle::Cycle;
use gwn_runtime::{Execution, Plan, Step};
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).expect("read plan");
    let runs: u64 = args[2].parse().expect("runs");
    let plan = Plan::parse(&bytes).expect("valid plan");
    let mut rig = Cycle(0);
    let mut steps = 0u64;
    for _ in 0..runs {
        let mut exec = Execution::new(black_box(&plan));
        while let Ok(step) = exec.step(&mut rig) {
            if let Step::Finished(_) = step {
                break;
            }
            steps += 1;
        }
    }
    println!("{steps}");
}
