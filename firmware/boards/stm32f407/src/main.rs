//! The controller firmware for an STM32F407 (STM32F4DISCOVERY, 8 MHz
//! crystal, 168 MHz core): it runs a tray plan flashed to its own sector
//! (PLAN, sector 11) on two hobby servos and four optical-interrupt beams,
//! and logs each step on USART2. CAN1 is set up for the gripper rig (the
//! next rig to come) and otherwise unused. Pins and flashing: README,
//! section "STM32F407".
#![no_std]
#![no_main]
#![deny(unsafe_code)]

use cortex_m_rt::entry;
use gwn_runtime::tray::{TrayConfig, TrayRig};
use gwn_runtime::{Code, DomainKind};
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::{pac, prelude::*};

/// The servos' PWM frequency: 50 Hz, a 20 ms period.
const SERVO_HZ: u32 = 50;

struct Stm32f407;

impl gwn_firmware::Board for Stm32f407 {
    fn name(&self) -> &'static str {
        "stm32f407"
    }
    /// Tray plans; squeeze plans once the CAN gripper rig is in.
    fn runs(&self, kind: DomainKind) -> bool {
        kind == DomainKind::Tray
    }
    /// The calibration must decode and suit the 50 Hz servo timer.
    fn check_rig(&self, kind: DomainKind, rig: &[u8]) -> Result<(), Code> {
        match TrayConfig::decode(rig) {
            Some(c) if kind == DomainKind::Tray && c.period_us == 1_000_000.0 / SERVO_HZ as f32 => {
                Ok(())
            }
            _ => Err(Code::BadRigConfig),
        }
    }
}

extern "C" {
    static __plan_start: u8;
    static __plan_end: u8;
}

/// The PLAN flash sector, whatever it holds.
fn plan_region() -> &'static [u8] {
    let start = core::ptr::addr_of!(__plan_start);
    let end = core::ptr::addr_of!(__plan_end);
    // SAFETY: the linker script delimits PLAN (flash sector 11); the
    // firmware never writes it, and any byte pattern is a valid `u8`.
    #[allow(unsafe_code)]
    unsafe {
        core::slice::from_raw_parts(start, (end as usize).saturating_sub(start as usize))
    }
}

/// CAN1 on PD0 (RX) and PD1 (TX) at 500 kbit/s, accepting every frame:
/// the seam the gripper rig plugs into. APB1 is 42 MHz: prescaler 6, 14
/// time quanta (11 + 2 + sync), sample point 86%.
fn gripper_bus(
    can1: pac::CAN1,
    tx: stm32f4xx_hal::gpio::PD1,
    rx: stm32f4xx_hal::gpio::PD0,
    rcc: &mut stm32f4xx_hal::rcc::Rcc,
) -> impl embedded_can::nb::Can {
    let mut can = bxcan::Can::builder(can1.can((tx, rx), rcc))
        .set_bit_timing(0x001a_0005)
        .enable();
    can.modify_filters()
        .enable_bank(0, bxcan::Fifo::Fifo0, bxcan::filter::Mask32::accept_all());
    can
}

/// Writes nowhere, when USART2 cannot be set up.
struct NoLog;

impl core::fmt::Write for NoLog {
    fn write_str(&mut self, _: &str) -> core::fmt::Result {
        Ok(())
    }
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        park()
    };
    let mut rcc = dp.RCC.freeze(Config::hse(8.MHz()).sysclk(168.MHz()));
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);
    let gpiod = dp.GPIOD.split(&mut rcc);
    let gpioe = dp.GPIOE.split(&mut rcc);
    let (_, (outer, inner, ..)) = dp.TIM3.pwm_hz(SERVO_HZ.Hz(), &mut rcc);
    // PB4 comes up as JTAG's NJTRST (SWD does not need it).
    let mut outer = outer.with(gpiob.pb4.into_floating_input());
    let mut inner = inner.with(gpiob.pb5);
    outer.enable();
    inner.enable();
    let beams = [
        gpioe.pe7.into_pull_up_input().erase(),
        gpioe.pe8.into_pull_up_input().erase(),
        gpioe.pe9.into_pull_up_input().erase(),
        gpioe.pe10.into_pull_up_input().erase(),
    ];
    let delay = cp.SYST.delay(&rcc.clocks);
    let _gripper = gripper_bus(dp.CAN1, gpiod.pd1, gpiod.pd0, &mut rcc);
    let rig = |plan: &gwn_runtime::Plan<'_>| match TrayConfig::decode(plan.rig_config()) {
        Some(config) => Ok(TrayRig {
            outer,
            inner,
            beams,
            delay,
            config,
        }),
        None => Err(Code::BadRigConfig),
    };
    match dp.USART2.tx(gpioa.pa2, 115_200.bps(), &mut rcc) {
        Ok(mut log) => {
            let s = gwn_firmware::run_local(plan_region(), &Stm32f407, rig, &mut log);
            let _ = core::fmt::Write::write_fmt(&mut log, format_args!("exit status {s}\r\n"));
        }
        Err(_) => {
            gwn_firmware::run_local(plan_region(), &Stm32f407, rig, &mut NoLog);
        }
    }
    park()
}

/// Done (or failed): the tray rests where the plan left it, or level after
/// a fault.
fn park() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// Plan data cannot reach this (the application denies panicking code).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    park()
}
