//! The finite domain's task parser, reached through the registry: the input is
//! the task file after its `domain = "finite"` line.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| gwn_fuzz::task("finite", data));
