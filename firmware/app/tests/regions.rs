//! The host's table of PLAN regions (`board::PLAN_REGIONS`) says what each
//! board's `memory.x` says.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use gwn_firmware::board::PLAN_REGIONS;
use std::path::PathBuf;

/// `ORIGIN` and `LENGTH` of region `name` in a linker script.
fn region(script: &str, name: &str) -> Option<(u32, u32)> {
    let line = script
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{name} ")))?;
    let field = |key: &str| -> Option<u32> {
        let v = line.split(key).nth(1)?.trim_start_matches([' ', '=']);
        let v = v.split([',', ' ']).next()?;
        match v.strip_suffix('K') {
            Some(k) => k.parse::<u32>().ok().map(|k| k * 1024),
            None => u32::from_str_radix(v.trim_start_matches("0x"), 16).ok(),
        }
    };
    Some((field("ORIGIN")?, field("LENGTH")?))
}

#[test]
fn plan_regions_match_the_boards_memory_maps() {
    let boards = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../boards");
    let mut seen = 0;
    for entry in std::fs::read_dir(&boards).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let script = std::fs::read_to_string(dir.join("memory.x")).unwrap();
        let (start, len) = region(&script, "PLAN").unwrap_or_else(|| panic!("{name}: no PLAN"));
        let r = PLAN_REGIONS
            .iter()
            .find(|r| r.board == name)
            .unwrap_or_else(|| panic!("{name} is missing from PLAN_REGIONS"));
        assert_eq!((r.start, r.len), (start, len), "{name}");
        seen += 1;
    }
    assert_eq!(seen, PLAN_REGIONS.len());
}
