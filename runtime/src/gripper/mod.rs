//! The parallel-jaw gripper over CAN: the protocol (`docs/can-protocol.md`),
//! a squeeze plan's gripper section, and (feature `gripper`) the
//! controller's rig and the gripper's side of the protocol.
//!
//! - [`frame`]: the frames on CANopen's predefined identifiers (command
//!   `0x200 + n`, reply `0x180 + n`, emergency `0x080 + n`, heartbeat
//!   `0x700 + n`), encoded and decoded by total functions;
//! - [`config`]: the rig section of a squeeze plan (calibration, wrist
//!   range, the grasp at each goal);
//! - `rig`: [`GripperRig`], the runtime's `Rig` for squeeze plans;
//! - `device`: [`Device`], the gripper's side, for simulators and tests.

pub mod config;
pub mod frame;

#[cfg(feature = "gripper")]
mod device;
#[cfg(feature = "gripper")]
mod rig;

pub use config::GripperConfig;
#[cfg(feature = "gripper")]
pub use device::{Device, Mechanism};
#[cfg(feature = "gripper")]
pub use rig::{Calibration, GripperError, GripperRig, Timing};
