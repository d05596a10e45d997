//! The controller firmware for an STM32F407 (STM32F4DISCOVERY, 8 MHz
//! crystal, 168 MHz core): it runs the plan in force in its plan store
//! (PLAN, sectors 8 to 11: two slots and the journal, `gwn_firmware::store`,
//! through the HAL's sector flash; signed by one of the keys built into
//! the image, `GWN_STM32_KEYS`, if any), a tray plan on two hobby servos and four
//! optical-interrupt beams, a squeeze plan on a parallel-jaw gripper over
//! CAN1 (the runtime's `GripperRig` on bxcan, `docs/can-protocol.md`), and
//! logs each step on USART2. After the run it takes plan updates on CAN1
//! as node 0x01 (`gwn upload --can`; `gwn_firmware::cell`) and runs each
//! plan put in force. Pins and flashing: `docs/firmware.md`.
#![no_std]
#![no_main]

use core::cell::Cell;
use cortex_m_rt::entry;
use gwn_firmware::cell::Lent;
use gwn_firmware::store::Store;
use gwn_firmware::update::can::CanServer;
use gwn_runtime::gripper::frame::NodeId;
use gwn_runtime::gripper::{Calibration, GripperRig, Timing};
use gwn_runtime::tray::{TrayConfig, TrayRig};
use gwn_runtime::{Clock, Code, DomainKind, Either};
use stm32f4xx_hal::flash::LockedFlash;
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::serial::Tx;
use stm32f4xx_hal::timer::Counter;
use stm32f4xx_hal::{pac, prelude::*};

/// The servos' PWM frequency: 50 Hz, a 20 ms period.
const SERVO_HZ: u32 = 50;

/// The gripper this board is wired to: its encoder calibration and its
/// wrist's range. A squeeze plan made for another is refused.
const GRIPPER: Calibration = Calibration {
    counts_per_mm: 1000.0,
    max_width_mm: 200.0,
    wrist_min_deg: 0.0,
    wrist_max_deg: 180.0,
};
/// CAN node ids: the gripper's and this controller's (for its heartbeat).
const GRIPPER_NODE: u8 = 0x10;
const CONTROLLER_NODE: u8 = 0x01;

struct Stm32f407;

impl gwn_firmware::Board for Stm32f407 {
    fn name(&self) -> &'static str {
        "stm32f407"
    }
    fn runs(&self, kind: DomainKind) -> bool {
        matches!(kind, DomainKind::Tray | DomainKind::Squeeze)
    }
    /// A tray calibration must suit the 50 Hz servo timer; a gripper
    /// section must be for this gripper.
    fn check_rig(&self, kind: DomainKind, rig: &[u8]) -> Result<(), Code> {
        match kind {
            DomainKind::Tray => match TrayConfig::decode(rig) {
                Some(c) if c.period_us == 1_000_000.0 / SERVO_HZ as f32 => Ok(()),
                _ => Err(Code::BadRigConfig),
            },
            DomainKind::Squeeze => GRIPPER.check(rig),
            DomainKind::Finite => Err(Code::WrongDomain),
        }
    }
}

/// Milliseconds from TIM2 counting at 10 kHz (its prescaler cannot reach
/// 1 kHz from 84 MHz), extended in software so that the millisecond count
/// wraps at 2^32 as the rig's deadlines expect. TIM2 wraps every 5 days,
/// one tick short of 2^32 (its reload is at most 2^32 - 1): the clock must
/// be read within that, and loses 0.1 ms at each wrap.
struct Ticks {
    counter: Counter<pac::TIM2, 10_000>,
    last: Cell<u32>,
    ms: Cell<u32>,
    rest: Cell<u32>,
}

impl Ticks {
    fn start(tim2: pac::TIM2, rcc: &mut stm32f4xx_hal::rcc::Rcc) -> Option<Ticks> {
        let mut counter = tim2.counter::<10_000>(rcc);
        counter
            .start(fugit::TimerDurationU32::from_ticks(u32::MAX))
            .ok()?;
        Some(Ticks {
            counter,
            last: Cell::new(0),
            ms: Cell::new(0),
            rest: Cell::new(0),
        })
    }
}

impl Clock for Ticks {
    fn now_ms(&self) -> u32 {
        let t = self.counter.now().ticks();
        let d = t
            .wrapping_sub(self.last.replace(t))
            .wrapping_add(self.rest.get());
        self.rest.set(d % 10);
        self.ms.set(self.ms.get().wrapping_add(d / 10));
        self.ms.get()
    }
}

mod plan_flash;

// The public keys built into the image (build.rs, from GWN_STM32_KEYS).
include!(concat!(env!("OUT_DIR"), "/keys.rs"));

extern "C" {
    static __plan_start: u8;
    static __plan_end: u8;
}

/// The PLAN region's start and length, from the linker script.
fn plan_region() -> (u32, u32) {
    let start = core::ptr::addr_of!(__plan_start) as u32;
    let end = core::ptr::addr_of!(__plan_end) as u32;
    (start, end.saturating_sub(start))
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

/// The log on USART2, or nowhere when it cannot be set up.
struct Log(Option<Tx<pac::USART2>>);

impl core::fmt::Write for Log {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        match &mut self.0 {
            Some(tx) => tx.write_str(s),
            None => Ok(()),
        }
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
    let mut beams = [
        gpioe.pe7.into_pull_up_input().erase(),
        gpioe.pe8.into_pull_up_input().erase(),
        gpioe.pe9.into_pull_up_input().erase(),
        gpioe.pe10.into_pull_up_input().erase(),
    ];
    let mut delay = cp.SYST.delay(&rcc.clocks);
    let mut can = gripper_bus(dp.CAN1, gpiod.pd1, gpiod.pd0, &mut rcc);
    let Some(mut clock) = Ticks::start(dp.TIM2, &mut rcc) else {
        park()
    };
    let (Some(gripper), Some(controller)) =
        (NodeId::new(GRIPPER_NODE), NodeId::new(CONTROLLER_NODE))
    else {
        park()
    };
    let (start, len) = plan_region();
    let Some(flash) = plan_flash::PlanFlash::new(LockedFlash::new(dp.FLASH), start, len) else {
        park()
    };
    let Some(mut store) = Store::new(flash, &KEYS) else {
        park()
    };
    let mut log = Log(dp.USART2.tx(gpioa.pa2, 115_200.bps(), &mut rcc).ok());
    // One run of the plan in force on the rig its domain needs, the rig
    // made of borrowed parts (the bus lent), so that the next plan has
    // them again. The boot checks have accepted its domain and rig section.
    let run = |region: &[u8], can: &mut _, clock: &Ticks, log: &mut Log| {
        let (outer, inner, delay) = (&mut outer, &mut inner, &mut delay);
        let beams = beams.each_mut();
        let rig = |plan: &gwn_runtime::Plan<'_>| match plan.domain() {
            DomainKind::Tray => match TrayConfig::decode(plan.rig_config()) {
                Some(config) => Ok(Either::Left(TrayRig::new(
                    outer, inner, beams, delay, config,
                ))),
                None => Err(Code::BadRigConfig),
            },
            DomainKind::Squeeze => {
                let can = can;
                Ok(Either::Right(GripperRig::new(
                    Lent(can),
                    clock,
                    gripper,
                    controller,
                    GRIPPER,
                    Timing::default(),
                )))
            }
            DomainKind::Finite => Err(Code::WrongDomain),
        };
        gwn_firmware::run_local(region, &Stm32f407, &KEYS, rig, log)
    };
    let mut server = CanServer::new(CONTROLLER_NODE);
    // The gripper watches this node's heartbeat between runs too.
    server.heartbeat_ms = Some(Timing::default().heartbeat_ms);
    let bus = (&mut can, &mut server);
    // Never stops: only a failed bus ends the loop.
    let _ = gwn_firmware::cell::cell(
        &mut store,
        &Stm32f407,
        bus,
        &mut clock,
        &mut log,
        run,
        |_, _| false,
    );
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
