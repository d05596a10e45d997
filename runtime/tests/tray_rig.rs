//! The tray rig on mock hardware (embedded-hal-mock): the duty cycles of
//! the servos' in-step path, the waits and the pin reads a shipped plan
//! must produce.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use embedded_hal_mock::eh1::delay::{CheckedDelay, Transaction as DelayTx};
use embedded_hal_mock::eh1::digital::{Mock as PinMock, State, Transaction as PinTx};
use embedded_hal_mock::eh1::pwm::{Mock as PwmMock, Transaction as PwmTx};
use gwn_runtime::tray::{TrayConfig, TrayRig, DEFAULT_SERVO, STEP_DEG};
use gwn_runtime::{run, Action, Fault, Node, Plan};

/// The duty (of 20,000, so in µs) for an angle, from the default
/// calibration: 1500 µs ± 500 µs per 45°.
fn duty(deg: f64) -> u16 {
    (1500.0 + 500.0 * deg / 45.0).round() as u16
}

/// Gimbal angles (degrees) for a tilt toward `azimuth`, in f64 from the
/// attitude Rx(a)·Ry(b): in-plane gravity (sin b cos a, -sin a).
fn angles(azimuth: f64, tilt_deg: f64) -> (f64, f64) {
    let st = tilt_deg.to_radians().sin();
    let a = (-st * azimuth.sin()).asin();
    let b = (st * azimuth.cos() / a.cos()).asin();
    (a.to_degrees(), b.to_degrees())
}

/// The in-step path's set-points (degrees) from a tilt of `from` to one of
/// `to` toward `azimuth`: one per degree of tilt, the last at `to`.
fn path(azimuth: f64, from: f64, to: f64) -> Vec<(f64, f64)> {
    let n = ((to - from).abs() / f64::from(STEP_DEG)).ceil().max(1.0) as usize;
    (1..=n)
        .map(|k| angles(azimuth, from + (to - from) * k as f64 / n as f64))
        .collect()
}

/// Gravity's azimuth in the tray (radians) at gimbal angles (degrees).
fn azimuth_at(a_deg: f64, b_deg: f64) -> f64 {
    let (a, b) = (a_deg.to_radians(), b_deg.to_radians());
    (-a.sin()).atan2(b.sin() * a.cos())
}

/// The servo and delay transactions of a path: each set-point's duties,
/// then one PWM period's wait (the 1° steps' travel at 300°/s is shorter).
fn drive(
    points: &[(f64, f64)],
    outer: &mut Vec<PwmTx>,
    inner: &mut Vec<PwmTx>,
    delays: &mut Vec<DelayTx>,
) {
    for (a, b) in points {
        outer.extend([
            PwmTx::max_duty_cycle(20_000),
            PwmTx::set_duty_cycle(duty(*a)),
        ]);
        inner.extend([
            PwmTx::max_duty_cycle(20_000),
            PwmTx::set_duty_cycle(duty(*b)),
        ]);
        delays.push(DelayTx::delay_us(20_000));
    }
}

#[test]
fn the_rectangle_plan_drives_servos_and_reads_the_west_beam() {
    let bytes = common::shipped("tray-rectangle.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let config = TrayConfig::decode(plan.rig_config()).expect("a tray plan carries its rig");
    assert_eq!(config, TrayConfig::new(10.0, 500, DEFAULT_SERVO));
    let Some(Node::Act { action, next }) = plan.node(plan.root()) else {
        panic!("the plan starts with a tilt");
    };
    let Some(Action::Tilt { azimuth }) = plan.action(action) else {
        panic!("not a tilt");
    };
    let Some(Node::Sense { first_edge, .. }) = plan.node(next) else {
        panic!("then a sensing");
    };
    // A broken beam (pin low) reads 0: branch 0.
    let Some(Node::Done { goal }) = plan.child(first_edge, 0).and_then(|c| plan.node(c)) else {
        panic!("branch 0 ends the plan");
    };
    let (mut outer, mut inner, mut delays) = (vec![], vec![], vec![]);
    drive(
        &path(f64::from(azimuth), 0.0, 10.0),
        &mut outer,
        &mut inner,
        &mut delays,
    );
    delays.push(DelayTx::delay_ms(500));
    let (outer, inner) = (PwmMock::new(&outer), PwmMock::new(&inner));
    let south = PinMock::new(&[]);
    let west = PinMock::new(&[PinTx::get(State::Low)]);
    let delay = CheckedDelay::new(&delays);
    let mut rig = TrayRig::new(outer, inner, [south, west], delay, config);
    let outcome = run(&plan, &mut rig).unwrap();
    assert_eq!(outcome.goal, goal);
    assert_eq!(outcome.steps, 2);
    rig.outer.done();
    rig.inner.done();
    for b in &mut rig.beams {
        b.done();
    }
    rig.delay.done();
}

#[test]
fn a_tilt_beyond_the_servo_limit_is_refused_and_the_tray_levelled() {
    let bytes = common::shipped("tray-rectangle.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut servo = DEFAULT_SERVO;
    servo.limit_deg = 3.0;
    // Neither servo moves for the tilt; both go to 1500 µs (level) after.
    let level = [PwmTx::max_duty_cycle(20_000), PwmTx::set_duty_cycle(1500)];
    let mut rig = TrayRig::new(
        PwmMock::new(&level),
        PwmMock::new(&level),
        [PinMock::new(&[]), PinMock::new(&[])],
        CheckedDelay::new(&[]),
        TrayConfig::new(10.0, 500, servo),
    );
    let fault = run(&plan, &mut rig).unwrap_err();
    assert!(matches!(fault, Fault::Rig { .. }), "{fault:?}");
    rig.outer.done();
    rig.inner.done();
    for b in &mut rig.beams {
        b.done();
    }
    rig.delay.done();
}

/// Each tilt moves the servos in step, along set-points that keep
/// gravity's azimuth; between two tilts the rig levels the tray the same
/// way and waits: each tilt starts from level. The trapezoid's sensorless
/// plan tilts nine times.
#[test]
fn the_rig_levels_the_tray_between_tilts() {
    let bytes = common::shipped("tray-trapezoid.blind.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let config = TrayConfig::decode(plan.rig_config()).unwrap();
    let mut tilts = Vec::new();
    let mut at = plan.root();
    while let Some(Node::Act { action, next }) = plan.node(at) {
        let Some(Action::Tilt { azimuth }) = plan.action(action) else {
            panic!("not a tilt");
        };
        tilts.push(f64::from(azimuth));
        at = next;
    }
    assert_eq!(tilts.len(), 9);
    let (mut outer, mut inner, mut delays) = (vec![], vec![], vec![]);
    let tilt = f64::from(config.tilt_deg);
    for (k, azimuth) in tilts.iter().enumerate() {
        if k > 0 {
            let down = path(tilts[k - 1], tilt, 0.0);
            assert_eq!(down.last(), Some(&(0.0, 0.0)));
            drive(&down, &mut outer, &mut inner, &mut delays);
            delays.push(DelayTx::delay_ms(config.settle_ms));
        }
        let up = path(*azimuth, 0.0, tilt);
        assert_eq!(up.len(), 10);
        // Servos in step: at every set-point gravity points at the
        // commanded azimuth (within 0.001°), only the tilt grows.
        for (a, b) in &up {
            let off = (azimuth_at(*a, *b) - azimuth).rem_euclid(std::f64::consts::TAU);
            let off = off.min(std::f64::consts::TAU - off);
            assert!(off.to_degrees() < 1e-3, "{azimuth} {a} {b}");
        }
        drive(&up, &mut outer, &mut inner, &mut delays);
        delays.push(DelayTx::delay_ms(config.settle_ms));
    }
    let mut rig = TrayRig::new(
        PwmMock::new(&outer),
        PwmMock::new(&inner),
        [PinMock::new(&[])],
        CheckedDelay::new(&delays),
        config,
    );
    let outcome = run(&plan, &mut rig).unwrap();
    assert_eq!(outcome.steps, 9);
    rig.outer.done();
    rig.inner.done();
    rig.beams[0].done();
    rig.delay.done();
}

/// Records the moves a plan asks of a beam stage.
#[derive(Default)]
struct Stage(Vec<(u16, f32)>);

impl gwn_runtime::tray::BeamStage for Stage {
    fn move_beam(
        &mut self,
        beam: u16,
        distance_mm: f32,
    ) -> Result<(), gwn_runtime::tray::TrayError> {
        self.0.push((beam, distance_mm));
        Ok(())
    }
}

/// A `MoveBeam` goes to the rig's stage and moves no servo; a rig with
/// fixed beams, or without the beam, refuses it as not for this rig.
#[test]
fn a_beam_move_goes_to_the_stage_and_fixed_beams_refuse_it() {
    use gwn_runtime::tray::TrayError;
    use gwn_runtime::Rig;
    let config = TrayConfig::new(10.0, 500, DEFAULT_SERVO);
    let new = || {
        TrayRig::new(
            PwmMock::new(&[]),
            PwmMock::new(&[]),
            [PinMock::new(&[])],
            CheckedDelay::new(&[]),
            config,
        )
    };
    let move_to = |beam, distance_mm| Action::MoveBeam { beam, distance_mm };
    let mut fixed = new();
    assert_eq!(fixed.act(move_to(0, 20.0)), Err(TrayError::NotATrayRecord));
    let mut staged = new().with_stage(Stage::default());
    staged.act(move_to(0, 42.0)).unwrap();
    assert_eq!(staged.act(move_to(1, 42.0)), Err(TrayError::NoSuchBeam(1)));
    assert_eq!(staged.stage.0, vec![(0, 42.0)]);
    for rig in [&mut fixed.outer, &mut staged.outer] {
        rig.done();
    }
    for rig in [&mut fixed.inner, &mut staged.inner] {
        rig.done();
    }
    fixed.beams[0].done();
    staged.beams[0].done();
    fixed.delay.done();
    staged.delay.done();
}
