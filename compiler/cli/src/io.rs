//! What every command shares: failures with their exit codes, reading
//! plans and tasks, writing outputs.

use gwn_domains::{files, registry, task::Task};
use gwn_runtime::Plan;
use std::path::Path;

/// A failure with its exit code.
pub struct Failure(pub u8, pub String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(1, e.to_string())
    }
}

pub fn read(path: &Path) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|e| Failure(1, format!("{}: cannot read: {e}", path.display())))
}

pub fn parse<'a>(path: &Path, bytes: &'a [u8]) -> Result<Plan<'a>, Failure> {
    Plan::parse(bytes).map_err(|e| Failure(1, format!("{}: not a valid plan: {e}", path.display())))
}

pub fn task(path: &Path) -> Result<Box<dyn Task>, Failure> {
    Ok(registry::load(path)?)
}

pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    files::write_atomic(path, bytes)
        .map_err(|e| Failure(1, format!("{}: cannot write: {e}", path.display())))
}

pub fn json(value: &impl serde::Serialize) -> Result<(), Failure> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
