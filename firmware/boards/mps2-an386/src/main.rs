//! The controller firmware for QEMU's mps2-an386: the plan is whatever was
//! loaded at PLAN (0x00030000); each act and sense goes over UART0 to the
//! host (`gwn emulate`), which plays nature. QEMU's exit status is the
//! firmware's: 0 if every run reached its goal, else a fault code.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use gwn_firmware::link::Link;
use gwn_firmware::Timeouts;
use gwn_mps2_an386 as board;

#[entry]
fn main() -> ! {
    board::paint_stack();
    let Some(cp) = cortex_m::Peripherals::take() else {
        board::exit(255)
    };
    let clock = board::Clock::start(cp.SYST);
    let mut link = Link::new(board::Uart0::new(), clock);
    let status = gwn_firmware::serve(
        board::plan_region(),
        &board::Mps2,
        &mut link,
        &Timeouts::default(),
    );
    board::exit(status)
}

/// Plan data cannot reach this (the application denies panicking code);
/// should a bug, QEMU exits with 255.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    board::exit(255)
}
