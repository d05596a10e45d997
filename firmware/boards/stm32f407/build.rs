//! Puts this board's memory.x where cortex-m-rt's link.x finds it, and
//! builds the public keys the controller trusts into the image:
//! `GWN_STM32_KEYS` names KEY.pub files (`gwn keygen`), separated by
//! commas; unset or empty, the controller holds no key and runs unsigned
//! plans.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").ok_or("no OUT_DIR")?);
    std::fs::copy("memory.x", out.join("memory.x")).map_err(|e| format!("memory.x: {e}"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=GWN_STM32_KEYS");
    let mut keys = Vec::new();
    let list = std::env::var("GWN_STM32_KEYS").unwrap_or_default();
    for path in list.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        println!("cargo:rerun-if-changed={path}");
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("GWN_STM32_KEYS: {path}: {e}"))?;
        let hex = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("gwn-ed25519-public-key "))
            .map(str::trim)
            .filter(|h| h.len() == 64)
            .ok_or_else(|| {
                format!(
                    "GWN_STM32_KEYS: {path}:1: expected `gwn-ed25519-public-key HEX` (64 digits)"
                )
            })?;
        let mut key = [0u8; 32];
        for (i, b) in key.iter_mut().enumerate() {
            let digits = hex
                .get(2 * i..2 * i + 2)
                .ok_or("GWN_STM32_KEYS: a short key")?;
            *b = u8::from_str_radix(digits, 16)
                .map_err(|e| format!("GWN_STM32_KEYS: {path}:1: {e}"))?;
        }
        keys.push(key);
    }
    if keys.len() > 4 {
        return Err(format!(
            "GWN_STM32_KEYS: {} keys: a controller holds at most 4",
            keys.len()
        ));
    }
    let mut src = format!(
        "/// The keys this image trusts (GWN_STM32_KEYS).\nconst KEYS: [[u8; 32]; {}] = [\n",
        keys.len()
    );
    for k in &keys {
        let _ = writeln!(src, "    {k:?},");
    }
    src.push_str("];\n");
    std::fs::write(out.join("keys.rs"), src).map_err(|e| format!("keys.rs: {e}"))
}
