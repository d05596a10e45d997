//! The controller firmware for QEMU's mps2-an386: the plan store is the
//! PLAN region (0x00030000: two slots and the journal; a plan loaded
//! there whole boots as slot 0), the keys it trusts are in KEYS
//! (0x00041000, blank: unsigned plans run); each act and sense goes over
//! UART0 to the host (`gwn emulate`), which plays nature, and plans are
//! updated over the same link (`gwn upload`). QEMU's exit status is the
//! firmware's: 0 if every run reached its goal, else a fault code.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use gwn_firmware::keyring::{self, Keys};
use gwn_firmware::link::Link;
use gwn_firmware::store::ram::RamFlash;
use gwn_firmware::store::Store;
use gwn_firmware::Timeouts;
use gwn_mps2_an386 as board;
use gwn_runtime::Code;

#[entry]
fn main() -> ! {
    board::paint_stack();
    let Some(cp) = cortex_m::Peripherals::take() else {
        board::exit(255)
    };
    let clock = board::Clock::start(cp.SYST);
    let mut link = Link::new(board::Uart0::new(), clock);
    let Some(region) = board::take_plan_region() else {
        board::exit(255)
    };
    // A key region that does not decode trusts nothing.
    let (keys, broken) = match keyring::decode(board::key_region()) {
        Ok(k) => (k, false),
        Err(_) => (Keys::new(), true),
    };
    let Some(mut store) = Store::new(RamFlash::new(region), &keys) else {
        board::exit(Code::Oversize.number())
    };
    store.keys_broken = broken;
    let status = gwn_firmware::serve(&mut store, &board::Mps2, &mut link, &Timeouts::default());
    board::exit(status)
}

/// Plan data cannot reach this (the application denies panicking code);
/// should a bug, QEMU exits with 255.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    board::exit(255)
}
