//! The controller application of gwn, for any board.
//!
//! A board's firmware is a thin binary: it sets up its clocks, pins and
//! serial port, then hands this library the PLAN flash region and its
//! peripherals. The library owns the rest ([`serve`]):
//! - **boot** ([`boot`]): read the plan from its region, validate it with
//!   the runtime's loader, and check that its domain and rig section suit
//!   the board ([`board::Board`]); a refusal carries its stable fault code;
//! - **runs**: the runtime's executor on the board's rig, one log line per
//!   step;
//! - **reports**: each run's outcome or fault, and an exit status;
//! - **the safe state** after any fault.
//!
//! A board drives its rig over a serial link to a host that plays nature
//! (co-simulation: [`link`], [`serve`]), or drives real actuators
//! ([`run_local`]). The link's frames ([`protocol`]) are postcard, CRC-32 and
//! COBS. All buffers are `heapless`, nothing allocates, and plan data
//! cannot reach a panic (the lints deny every panicking construct).
//! Compiled for the host, the same code is `gwn emulate --host`.
#![no_std]

pub mod board;
pub mod boot;
pub mod link;
pub mod local;
pub mod protocol;
pub mod serve;
pub mod text;

pub use board::Board;
pub use boot::boot;
pub use local::run_local;
pub use serve::{serve, Timeouts};
