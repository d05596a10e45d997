//! The mps2-an386 board's memory map, for cortex-m-rt's link.x.

use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let out = PathBuf::from(
        std::env::var_os("OUT_DIR").ok_or_else(|| std::io::Error::other("no OUT_DIR"))?,
    );
    std::fs::copy("../../boards/mps2-an386/memory.x", out.join("memory.x"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=../../boards/mps2-an386/memory.x");
    Ok(())
}
