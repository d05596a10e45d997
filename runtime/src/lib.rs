//! Runtime for game-with-nature manipulation plans.
//!
//! A plan is a decision table compiled on the host by `gwn-planner`: the
//! robot's winning strategy against nature, as a DAG of `Act`, `Sense` and
//! `Done` nodes. This crate owns the table format ([`table`]), validates a
//! table from untrusted bytes without allocating ([`Plan::parse`]), and runs it
//! against hardware through the [`Rig`] trait ([`exec`]); [`tray`] is the
//! tilting tray's rig over `embedded-hal` servos, pins and delays.
//!
//! It is `#![no_std]`, has no allocator and no `unsafe`, and its panicking
//! paths are denied by lints, so the same code runs on a Cortex-M controller
//! and in the host simulator.
#![no_std]
#![forbid(unsafe_code)]

pub mod exec;
pub mod table;
pub mod tray;

pub use exec::{run, Execution, Fault, Outcome, Rig, Step};
pub use table::{Action, DomainKind, LoadError, Node, Plan, Sensor};
