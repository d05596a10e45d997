//! The tray domain's task parser, reached through the registry: the input is
//! the task file after its `domain = "tray"` line.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| gwn_fuzz::task("tray", data));
