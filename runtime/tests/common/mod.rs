//! Shared helpers for the runtime's integration tests.
#![allow(dead_code, clippy::unwrap_used)]

pub mod can;

use gwn_runtime::table::{self, Parts};
use std::path::PathBuf;

pub fn plans_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../plans")
}

/// A shipped table (`plans/NAME`): what `gwn plan` writes today, as
/// gwn-cli's tests check.
pub fn shipped(name: &str) -> Vec<u8> {
    std::fs::read(plans_dir().join(name)).unwrap()
}

/// Encodes hand-made table parts.
pub fn write(parts: &Parts<'_>) -> Vec<u8> {
    let mut out = vec![0; table::encoded_len_bound(parts)];
    let len = table::write(parts, &mut out).unwrap();
    out.truncate(len);
    out
}
