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
        memory_x::symbol(
            "__plan_start = ORIGIN(PLAN);\n__plan_erase = 128K;\n",
            "__plan_erase"
        ),
        Some(128 * 1024)
    );
    assert_eq!(memory_x::symbol(script, "__plan_erase"), None);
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

/// The store's layout as each board's region gives it, and the host's
/// (its flash model's erase unit) the same as mps2-an386's.
#[test]
fn each_region_holds_two_slots() {
    use gwn_firmware::store::{ram, Layout};
    let mps2 = PLAN_REGIONS[0];
    assert_eq!(mps2.erase as usize, ram::ERASE_BYTES);
    assert_eq!(mps2.slot_len(), 28 * 1024);
    for r in PLAN_REGIONS {
        let l = Layout::split(r.len, r.erase).unwrap();
        assert!(l.slot_len() >= r.erase, "{}", r.board);
        assert!(l.units.at[1] + l.units.len <= r.len, "{}", r.board);
    }
    let stm = PLAN_REGIONS
        .iter()
        .find(|r| r.board == "stm32f407")
        .unwrap();
    assert_eq!((stm.start, stm.slot_len()), (0x0808_0000, 128 * 1024));
}
