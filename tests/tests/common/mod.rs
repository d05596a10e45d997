//! Shared helpers for the end-to-end tests.
#![allow(dead_code)]

// The runtime's tests own the CAN test frame; the gripper tests here share it.
#[path = "../../../runtime/tests/common/can.rs"]
pub mod can;

use gwn_domains::registry;
use gwn_domains::task::Task;
use gwn_planner::compile::Compiled;
use gwn_planner::search::Options;
use gwn_runtime::table::{self, Parts};
use std::path::PathBuf;

pub fn plans_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../plans")
}

pub fn load(name: &str) -> Box<dyn Task> {
    registry::load(&plans_dir().join(name)).unwrap()
}

/// A shipped task of domain type `T`.
pub fn load_as<T: Clone + 'static>(name: &str) -> T {
    load(name).as_any().downcast_ref::<T>().unwrap().clone()
}

/// Plans a task without progress output.
pub fn compile(task: &dyn Task, options: &Options) -> Compiled {
    task.compile(options, &mut |_| {}).unwrap()
}

/// The table `gwn plan` writes for a shipped task.
pub fn table(name: &str) -> Vec<u8> {
    compile(&*load(name), &Options::default()).table.unwrap()
}

/// Encodes hand-made table parts.
pub fn write(parts: &Parts<'_>) -> Vec<u8> {
    let mut out = vec![0; table::encoded_len_bound(parts)];
    let len = table::write(parts, &mut out).unwrap();
    out.truncate(len);
    out
}
