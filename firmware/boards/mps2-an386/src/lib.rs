//! The mps2-an386 board as QEMU emulates it: CMSDK UART0, SysTick as the
//! millisecond clock, the PLAN region, semihosting exit and a painted stack
//! to measure its high-water mark. The only `unsafe` code of the firmware
//! is here, each block saying why it is sound.
#![no_std]

use core::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::{NVIC, SYST};
use cortex_m_rt::exception;
use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{ErrorType, Read, Write};
use gwn_runtime::{Code, DomainKind};

/// The board, as the application sees it.
pub struct Mps2;

impl gwn_firmware::Board for Mps2 {
    fn name(&self) -> &'static str {
        "mps2-an386"
    }
    fn runs(&self, kind: DomainKind) -> bool {
        gwn_firmware::board::built_for(kind)
    }
    fn check_rig(&self, kind: DomainKind, rig: &[u8]) -> Result<(), Code> {
        gwn_firmware::board::check_rig_section(kind, rig)
    }
    fn stack_used(&self) -> Option<u32> {
        Some(stack_used())
    }
}

const UART0: usize = 0x4000_4000;
const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const INTCLEAR: usize = 0x0C;
const BAUDDIV: usize = 0x10;
const TX_FULL: u32 = 1;
const RX_FULL: u32 = 2;
/// UART0's receive interrupt.
const UART0_RX_IRQ: u16 = 0;

fn uart_read(reg: usize) -> u32 {
    // SAFETY: a CMSDK UART0 register of this board's memory map; reads
    // have no side effect but DATA's, which takes the byte received.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile((UART0 + reg) as *const u32)
    }
}

fn uart_write(reg: usize, value: u32) {
    // SAFETY: as in `uart_read`; the firmware is the only user of UART0.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::write_volatile((UART0 + reg) as *mut u32, value)
    }
}

/// CMSDK UART0, over embedded-hal-nb's serial traits.
pub struct Uart0;

#[derive(Debug)]
pub struct UartError;

impl embedded_hal_nb::serial::Error for UartError {
    fn kind(&self) -> embedded_hal_nb::serial::ErrorKind {
        embedded_hal_nb::serial::ErrorKind::Other
    }
}

#[derive(Clone, Copy)]
struct Irq(u16);

// SAFETY: `Irq` only carries UART0_RX_IRQ, a valid interrupt number of
// this board.
#[allow(unsafe_code)]
unsafe impl cortex_m::interrupt::InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0
    }
}

impl Uart0 {
    /// Enables transmit and receive, and the receive interrupt so that an
    /// idle controller sleeps until a byte comes.
    pub fn new() -> Uart0 {
        uart_write(BAUDDIV, 16);
        uart_write(CTRL, 0b1011);
        // The first byte arrives late without one read after enabling.
        let _ = uart_read(DATA);
        // SAFETY: the receive interrupt's handler (DefaultHandler below)
        // only clears the interrupt; unmasking it breaks no critical section.
        #[allow(unsafe_code)]
        unsafe {
            NVIC::unmask(Irq(UART0_RX_IRQ));
        }
        Uart0
    }
}

impl Default for Uart0 {
    fn default() -> Self {
        Uart0::new()
    }
}

impl ErrorType for Uart0 {
    type Error = UartError;
}

impl Read<u8> for Uart0 {
    fn read(&mut self) -> nb::Result<u8, UartError> {
        if uart_read(STATE) & RX_FULL == 0 {
            return Err(nb::Error::WouldBlock);
        }
        Ok(uart_read(DATA) as u8)
    }
}

impl Write<u8> for Uart0 {
    fn write(&mut self, byte: u8) -> nb::Result<(), UartError> {
        if uart_read(STATE) & TX_FULL != 0 {
            return Err(nb::Error::WouldBlock);
        }
        uart_write(DATA, u32::from(byte));
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), UartError> {
        Ok(())
    }
}

static TICKS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    TICKS.fetch_add(1, Ordering::Relaxed);
}

#[exception]
#[allow(unsafe_code)]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == UART0_RX_IRQ as i16 {
        uart_write(INTCLEAR, RX_FULL);
    }
}

/// Milliseconds from SysTick (the core runs at 25 MHz).
pub struct Clock;

impl Clock {
    pub fn start(mut syst: SYST) -> Clock {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(25_000 - 1);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        Clock
    }
}

impl gwn_firmware::link::Clock for Clock {
    fn now_ms(&self) -> u32 {
        TICKS.load(Ordering::Relaxed)
    }
    fn idle(&mut self) {
        cortex_m::asm::wfi();
    }
}

extern "C" {
    static mut __plan_start: u8;
    static __plan_end: u8;
    static __keys_start: u8;
    static __keys_end: u8;
    static __bench_config: u32;
    static __sheap: u32;
    static _stack_start: u32;
}

static PLAN_TAKEN: AtomicBool = AtomicBool::new(false);

/// The PLAN region (the plan store), once: QEMU's mps2-an386 has RAM
/// where a chip has flash, so the store writes it through a flash model
/// (`gwn_firmware::store::ram::RamFlash`) that keeps flash's rules.
pub fn take_plan_region() -> Option<&'static mut [u8]> {
    if PLAN_TAKEN.swap(true, Ordering::AcqRel) {
        return None;
    }
    // SAFETY: the linker script delimits PLAN, which nothing else in the
    // firmware names; the flag above hands it out once, so this is the
    // only reference to it; any byte pattern is a valid `u8`.
    #[allow(unsafe_code)]
    unsafe {
        let start = core::ptr::addr_of_mut!(__plan_start);
        let end = core::ptr::addr_of!(__plan_end);
        let len = (end as usize).saturating_sub(start as usize);
        Some(core::slice::from_raw_parts_mut(start, len))
    }
}

/// The KEYS region: the public keys the controller trusts, written once
/// (`gwn_firmware::keyring`).
pub fn key_region() -> &'static [u8] {
    // SAFETY: the linker script delimits KEYS; the firmware never writes
    // it, and any byte pattern is a valid `u8`.
    #[allow(unsafe_code)]
    unsafe {
        let start = core::ptr::addr_of!(__keys_start);
        let end = core::ptr::addr_of!(__keys_end);
        core::slice::from_raw_parts(start, (end as usize).saturating_sub(start as usize))
    }
}

/// The benchmark firmware's run count.
pub fn bench_runs() -> u32 {
    // SAFETY: BENCH is a word-aligned region of the memory map, read only.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile(core::ptr::addr_of!(__bench_config))
    }
}

const PAINT: u32 = 0x5A5A_A5A5;

/// cortex-m-rt's end of static RAM, and top of stack.
fn stack_bounds() -> (usize, usize) {
    (
        core::ptr::addr_of!(__sheap) as usize,
        core::ptr::addr_of!(_stack_start) as usize,
    )
}

/// Fills the free stack, from the end of static RAM to just below the
/// live frames, with a pattern; [`stack_used`] then finds how deep the
/// stack went. Call first thing in `main`.
pub fn paint_stack() {
    let (bottom, _) = stack_bounds();
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = bottom;
    while p + 64 < sp {
        // SAFETY: [bottom, sp - 64) is RAM between the statics and the live
        // stack; no heap uses it, and nothing has run there yet.
        #[allow(unsafe_code)]
        unsafe {
            core::ptr::write_volatile(p as *mut u32, PAINT)
        };
        p += 4;
    }
}

/// Bytes of stack ever used: from the top to the deepest overwritten word.
pub fn stack_used() -> u32 {
    let (bottom, top) = stack_bounds();
    let mut p = bottom;
    // SAFETY: reads of the painted RAM only.
    #[allow(unsafe_code)]
    while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    (top - p) as u32
}

/// Ends the emulation with `status` as QEMU's exit status.
pub fn exit(status: u8) -> ! {
    // ADP_Stopped_ApplicationExit with an exit code.
    let block = [0x20026u32, u32::from(status)];
    // SAFETY: semihosting SYS_EXIT_EXTENDED (0x20), whose argument is the
    // two-word block above; QEMU is the debugger that answers it.
    #[allow(unsafe_code)]
    unsafe {
        cortex_m_semihosting::syscall(0x20, &block);
    }
    loop {
        cortex_m::asm::wfi();
    }
}
