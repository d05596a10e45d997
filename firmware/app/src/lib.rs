//! The controller application of gwn, for any board.
//!
//! A board's firmware is a thin binary: it sets up its clocks, pins and
//! serial port, then hands this library the PLAN flash region and its
//! peripherals. The library owns the rest ([`serve`]):
//! - **boot** ([`boot`], [`store`]): open the plan in force (a signed
//!   envelope checked against the controller's keys, [`gwn_runtime::envelope`]), validate it with
//!   the runtime's loader, and check that its domain and rig section suit
//!   the board ([`board::Board`]); a refusal carries its stable fault code;
//! - **runs**: the runtime's executor on the board's rig, one log line per
//!   step;
//! - **reports**: each run's outcome or fault, and an exit status;
//! - **the safe state** after any fault;
//! - **updates** ([`update`]): a new plan written to the slot not in force,
//!   checked, then switched to by one journaled record, so that a power
//!   cut leaves the old plan or the new one, never none.
//!
//! A board drives its rig over a serial link to a host that plays nature
//! (co-simulation: [`link`], [`serve`]), or drives real actuators
//! ([`run_local`]), and then takes updates over CAN between runs
//! ([`cell`]). The link's frames ([`protocol`]) are postcard, CRC-32 and
//! COBS. All buffers are `heapless`, nothing allocates, and plan data
//! cannot reach a panic (the lints deny every panicking construct).
//! Compiled for the host, the same code is `gwn emulate --host`.
#![no_std]

pub mod board;
pub mod boot;
pub mod cell;
pub mod keyring;
pub mod layout;
pub mod link;
pub mod local;
pub mod protocol;
pub mod serve;
pub mod store;
pub mod text;
pub mod update;

pub use board::Board;
pub use boot::boot;
pub use local::run_local;
pub use serve::{serve, Timeouts};
