//! Runtime for game-with-nature manipulation plans.
//!
//! A plan is a decision table compiled on the host by `gwn-planner`: the
//! robot's winning strategy against nature, as a DAG of `Act`, `Sense` and
//! `Done` nodes (and, for stochastic plans, `Hopeful` and `GiveUp` leaves
//! backed by a promise section). This crate owns the table format ([`table`]), validates a
//! table from untrusted bytes or a flash region without allocating
//! ([`Plan::parse`], [`Plan::from_region`]), gives every failure a stable
//! fault code ([`code`]), and runs a plan through a sans-IO executor
//! ([`exec`]) with blocking and (feature `async`) async wrappers. [`tray`]
//! holds the tilting tray's calibration, and with feature `tray` its rig
//! over `embedded-hal` servos, pins and delays; [`gripper`] the gripper's
//! CAN protocol and calibration, and with feature `gripper` its rig over
//! `embedded-can`. [`envelope`] holds signed plans: the envelope around a
//! table and the checks a controller makes before it runs one.
//!
//! It is `#![no_std]`, has no allocator and no `unsafe`, and its panicking
//! paths are denied by lints, so the same code runs on a Cortex-M controller
//! and in the host simulator.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "async")]
pub mod asynch;
pub mod clock;
pub mod code;
pub mod either;
pub mod envelope;
pub mod exec;
pub mod gripper;
pub mod table;
pub mod tray;

pub use clock::Clock;
pub use code::{Code, RigError};
pub use either::Either;
pub use exec::{run, Command, End, Execution, Fault, Outcome, Rig, Step};
pub use table::{Action, DomainKind, LoadError, Node, Objective, Plan, Promise, Sensor};
