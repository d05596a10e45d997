//! The squeeze domain's task parser, reached through the registry: the input is
//! the task file after its `domain = "squeeze"` line.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| gwn_fuzz::task("squeeze", data));
