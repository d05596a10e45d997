//! `board::PLAN_REGIONS` from each board's `memory.x`, the one place a
//! board's memory map is written: `$OUT_DIR/plan_regions.rs`, boards in
//! the order of their folder names. Cargo watches each `memory.x` (not the
//! folder, which may hold a board's own `target/`): a new board shows up
//! in a fresh build, or after touching this file.

#[path = "build/memory_x.rs"]
mod memory_x;

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").ok_or("no CARGO_MANIFEST_DIR")?;
    let boards = PathBuf::from(manifest).join("../boards");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&boards).map_err(|e| format!("{}: {e}", boards.display()))? {
        let entry = entry.map_err(|e| e.to_string())?;
        if entry.path().join("memory.x").is_file() {
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "/// The boards of `firmware/boards/`, as their `memory.x` lay them out\n\
         /// (made by build.rs).\n\
         pub const PLAN_REGIONS: [PlanRegion; {}] = [",
        names.len()
    );
    for name in &names {
        let path = boards.join(name).join("memory.x");
        println!("cargo:rerun-if-changed={}", path.display());
        let script =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let (start, len) = memory_x::region(&script, "PLAN")
            .ok_or_else(|| format!("{}: no PLAN region", path.display()))?;
        let erase = memory_x::symbol(&script, "__plan_erase").ok_or_else(|| {
            format!(
                "{}: no __plan_erase (the store's erase unit)",
                path.display()
            )
        })?;
        let keys = match memory_x::region(&script, "KEYS") {
            Some((at, len)) => format!("Some(({at:#010x}, {len}))"),
            None => "None".into(),
        };
        let _ = writeln!(
            out,
            "    PlanRegion {{ board: {name:?}, start: {start:#010x}, len: {len}, erase: {erase}, keys: {keys} }},"
        );
    }
    out.push_str("];\n");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/memory_x.rs");
    let dest =
        PathBuf::from(std::env::var_os("OUT_DIR").ok_or("no OUT_DIR")?).join("plan_regions.rs");
    std::fs::write(&dest, out).map_err(|e| format!("{}: {e}", dest.display()))
}
