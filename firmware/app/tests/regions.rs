//! The host's table of PLAN regions (`board::PLAN_REGIONS`), which build.rs
//! reads from each board's `memory.x`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

#[path = "../build/memory_x.rs"]
mod memory_x;

use gwn_firmware::board::PLAN_REGIONS;

#[test]
fn linker_script_regions_parse() {
    let script = "MEMORY\n{\n  FLASH : ORIGIN = 0x08000000, LENGTH = 896K\n  \
                  PLAN  : ORIGIN = 0x080E0000, LENGTH = 128K\n  \
                  PLANB : ORIGIN = 0x1000, LENGTH = 2M\n  RAM : ORIGIN = 0x20000000, LENGTH = 4096\n}\n\
                  __plan_start = ORIGIN(PLAN);\n";
    assert_eq!(
        memory_x::region(script, "PLAN"),
        Some((0x080E_0000, 128 * 1024))
    );
    assert_eq!(memory_x::region(script, "PLANB"), Some((0x1000, 2 << 20)));
    assert_eq!(memory_x::region(script, "RAM"), Some((0x2000_0000, 4096)));
    assert_eq!(memory_x::region(script, "BENCH"), None);
    assert_eq!(
        memory_x::region("PLAN : ORIGIN = zz, LENGTH = 1K", "PLAN"),
        None
    );
}

/// Every board, once; the first is the QEMU board that `gwn emulate` and
/// `gwn image`'s default take.
#[test]
fn plan_regions_are_the_boards() {
    let boards = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../boards");
    let mut names: Vec<String> = std::fs::read_dir(boards)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let listed: Vec<&str> = PLAN_REGIONS.iter().map(|r| r.board).collect();
    assert_eq!(listed, names);
    assert_eq!(PLAN_REGIONS[0].board, "mps2-an386");
}
