//! The gripper over CAN on an in-memory bus of our own (an `embedded_can`
//! implementation with any number of nodes): a squeeze plan run by the
//! runtime's `GripperRig` against a `Device` whose mechanism is the
//! squeeze model, and the faults the protocol defines, with impostors,
//! babblers and a lossy bus. Property tests check that decoding is total.

use embedded_can::{Frame as _, StandardId};
use gwn_domains::squeeze::check::goal_orientations;
use gwn_domains::squeeze::gripper::SimGripper;
use gwn_domains::squeeze::mechanics::wrap;
use gwn_domains::squeeze::SqueezeTask;
use gwn_runtime::clock::HostClock;
use gwn_runtime::gripper::frame::{self, Command, DecodeError, Message, NodeId, Reply};
use gwn_runtime::gripper::{Calibration, Device, GripperError, GripperRig, Timing};
use gwn_runtime::{run, Code, Fault, Plan};
use proptest::prelude::*;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

mod common;

use common::can::{NoError, TestFrame};

/// Every node sees every frame the others send. `drop_next` loses that
/// many of the next frames sent (to test retries).
#[derive(Default)]
struct Bus {
    queues: Mutex<Vec<VecDeque<TestFrame>>>,
    drop_next: AtomicUsize,
    log: Mutex<Vec<TestFrame>>,
}

struct Port {
    bus: Arc<Bus>,
    me: usize,
}

impl Bus {
    fn port(self: &Arc<Self>) -> Port {
        let mut q = self.queues.lock().unwrap();
        q.push(VecDeque::new());
        Port {
            bus: self.clone(),
            me: q.len() - 1,
        }
    }
}

impl embedded_can::nb::Can for Port {
    type Frame = TestFrame;
    type Error = NoError;
    fn transmit(&mut self, f: &TestFrame) -> nb::Result<Option<TestFrame>, NoError> {
        let lost = self
            .bus
            .drop_next
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
            .is_ok();
        if !lost {
            self.bus.log.lock().unwrap().push(f.clone());
            for (k, q) in self.bus.queues.lock().unwrap().iter_mut().enumerate() {
                if k != self.me {
                    q.push_back(f.clone());
                }
            }
        }
        Ok(None)
    }
    fn receive(&mut self) -> nb::Result<TestFrame, NoError> {
        self.bus.queues.lock().unwrap()[self.me]
            .pop_front()
            .ok_or(nb::Error::WouldBlock)
    }
}

const GRIPPER: u8 = 0x10;
const CONTROLLER: u8 = 0x01;

fn node(id: u8) -> NodeId {
    NodeId::new(id).unwrap()
}

fn task() -> SqueezeTask {
    common::load_as("squeeze-sensing.toml")
}

fn calibration(t: &SqueezeTask) -> Calibration {
    Calibration {
        counts_per_mm: t.sensor.as_ref().unwrap().counts_per_mm as f32,
        max_width_mm: 200.0,
        wrist_min_deg: 0.0,
        wrist_max_deg: 180.0,
    }
}

/// What to do to the gripper during a run.
#[derive(Clone, Copy, Default)]
struct Mischief {
    /// Stop answering after this many commands.
    silent_after: Option<usize>,
    /// Raise this fault after this many commands.
    fault_after: Option<(usize, Code)>,
    mute_heartbeat: bool,
    /// Read this instead of the true separation.
    bad_counts: Option<i32>,
}

/// The gripper in a thread; returns the squeezes it performed, and the
/// orientation it ends with, once `stop` is set.
fn gripper(
    bus: &Arc<Bus>,
    t: SqueezeTask,
    theta: f64,
    m: Mischief,
    stop: Arc<AtomicBool>,
) -> std::thread::JoinHandle<(usize, f64)> {
    let port = bus.port();
    std::thread::spawn(move || {
        struct Liar<'t>(SimGripper<'t>, Option<i32>);
        impl gwn_runtime::gripper::Mechanism for Liar<'_> {
            fn squeeze(&mut self, r: f32) -> bool {
                self.0.squeeze(r)
            }
            fn open(&mut self) {
                self.0.open()
            }
            fn separation(&mut self) -> Option<i32> {
                self.1.or_else(|| self.0.separation())
            }
        }
        let clock = HostClock::start();
        let mut d = Device::new(
            port,
            clock,
            node(GRIPPER),
            node(CONTROLLER),
            Liar(SimGripper::new(&t, theta, 7), m.bad_counts),
            50,
            None,
        );
        d.mute_heartbeat = m.mute_heartbeat;
        let mut commands = 0;
        while !stop.load(Ordering::SeqCst) {
            if m.silent_after.is_some_and(|k| commands >= k) {
                std::thread::sleep(Duration::from_millis(1));
                continue;
            }
            if d.poll().unwrap().is_some() {
                commands += 1;
                if let Some((k, code)) = m.fault_after {
                    if commands == k {
                        d.raise(code).unwrap();
                    }
                }
            } else {
                std::thread::sleep(Duration::from_micros(100));
            }
        }
        (d.mechanism.0.squeezes, d.mechanism.0.theta)
    })
}

fn rig(bus: &Arc<Bus>, t: &SqueezeTask) -> GripperRig<Port, HostClock> {
    let timing = Timing {
        answer_ms: 60,
        retries: 2,
        motion_ms: 500,
        heartbeat_ms: 20,
        heartbeat_timeout_ms: 300,
    };
    GripperRig::new(
        bus.port(),
        HostClock::start(),
        node(GRIPPER),
        node(CONTROLLER),
        calibration(t),
        timing,
    )
}

fn plan_bytes() -> Vec<u8> {
    common::table("squeeze-sensing.toml")
}

/// Runs the shipped sensing plan from `theta` with `m` and `setup` on the
/// bus; the result, the gripper's squeezes and its final orientation.
fn run_plan(
    theta: f64,
    m: Mischief,
    setup: impl FnOnce(&Arc<Bus>),
) -> (
    Result<gwn_runtime::Outcome, Fault<GripperError>>,
    usize,
    f64,
) {
    let t = task();
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    let bus = Arc::new(Bus::default());
    let stop = Arc::new(AtomicBool::new(false));
    let g = gripper(&bus, t.clone(), theta, m, stop.clone());
    let mut r = rig(&bus, &t);
    setup(&bus);
    calibration(&t).check(plan.rig_config()).unwrap();
    let result = run(&plan, &mut r);
    stop.store(true, Ordering::SeqCst);
    let (squeezes, end) = g.join().unwrap();
    (result, squeezes, end)
}

#[test]
fn the_plan_ends_in_the_promised_grasp_from_any_orientation() {
    let t = task();
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    let goals = goal_orientations(&t, &plan);
    for k in 0..8 {
        let theta = (k as f64 + 0.3) / 8.0 * t.period;
        let (result, squeezes, end) = run_plan(theta, Mischief::default(), |_| {});
        let o = result.unwrap_or_else(|f| panic!("from {theta}: {f:?}"));
        assert!(o.steps <= plan.max_depth(), "{o:?}");
        // The node the run ended at promised `end`.
        let promised: Vec<f64> = goals.iter().flatten().copied().collect();
        assert!(
            promised.iter().any(|g| {
                let d = wrap(g - end, t.period);
                d.min(t.period - d) < 1e-3
            }),
            "from {theta}: ended at {end}, promised {promised:?}"
        );
        assert_eq!(squeezes, 2);
    }
}

/// A lost command is sent again with the same number; a repeated number is
/// answered again without squeezing twice.
#[test]
fn a_lost_frame_is_retried_and_not_acted_on_twice() {
    let (result, squeezes, _) = run_plan(0.4, Mischief::default(), |bus| {
        bus.drop_next.store(1, Ordering::SeqCst);
    });
    assert!(result.is_ok(), "{result:?}");
    assert_eq!(squeezes, 2);
}

/// Heartbeats, other nodes' replies and unrelated traffic are ignored.
#[test]
fn a_babbler_is_ignored() {
    let t = task();
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    let bus = Arc::new(Bus::default());
    let stop = Arc::new(AtomicBool::new(false));
    let g = gripper(&bus, t.clone(), 1.0, Mischief::default(), stop.clone());
    let mut babbler = bus.port();
    let s = stop.clone();
    let b = std::thread::spawn(move || {
        use embedded_can::nb::Can;
        let mut k = 0u8;
        while !s.load(Ordering::SeqCst) {
            for (id, data) in [
                (0x123, vec![k, 1, 2]),
                (node(0x11).reply(), vec![frame::SQUEEZE, k, frame::DONE, 1]),
                (node(0x11).heartbeat(), vec![frame::OPERATIONAL]),
                (0x7FF, vec![]),
            ] {
                babbler
                    .transmit(&TestFrame::new(StandardId::new(id).unwrap(), &data).unwrap())
                    .unwrap();
            }
            k = k.wrapping_add(1);
            // Four frames a millisecond: as much as 500 kbit/s carries.
            std::thread::sleep(Duration::from_millis(1));
        }
    });
    let mut r = rig(&bus, &t);
    let result = run(&plan, &mut r);
    stop.store(true, Ordering::SeqCst);
    g.join().unwrap();
    b.join().unwrap();
    assert!(result.is_ok(), "{result:?}");
}

/// An impostor answering on the gripper's reply identifier with another
/// sequence number: a wrong-sequence fault, then the safe state.
#[test]
fn an_impostor_with_a_wrong_sequence_number_is_a_fault() {
    let t = task();
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    let bus = Arc::new(Bus::default());
    let stop = Arc::new(AtomicBool::new(false));
    // The real gripper stays silent after the heartbeat so the impostor
    // answers first.
    let g = gripper(
        &bus,
        t.clone(),
        1.0,
        Mischief {
            silent_after: Some(0),
            ..Mischief::default()
        },
        stop.clone(),
    );
    let mut impostor = bus.port();
    let s = stop.clone();
    let i = std::thread::spawn(move || {
        use embedded_can::nb::Can;
        while !s.load(Ordering::SeqCst) {
            if let Ok(f) = impostor.receive() {
                if let Ok(Message::Command(c)) = frame::decode(node(GRIPPER), f.id, &f.data) {
                    let r = Message::Reply(Reply::Accepted {
                        op: c.op(),
                        seq: c.seq().wrapping_add(7),
                    });
                    let (id, data) = frame::encode(node(GRIPPER), &r);
                    impostor
                        .transmit(&TestFrame::new(StandardId::new(id).unwrap(), &data).unwrap())
                        .unwrap();
                }
                let beat = Message::Heartbeat {
                    node: GRIPPER,
                    state: frame::OPERATIONAL,
                };
                let (id, data) = frame::encode(node(GRIPPER), &beat);
                impostor
                    .transmit(&TestFrame::new(StandardId::new(id).unwrap(), &data).unwrap())
                    .unwrap();
            }
            std::thread::sleep(Duration::from_micros(100));
        }
    });
    let mut r = rig(&bus, &t);
    let result = run(&plan, &mut r);
    stop.store(true, Ordering::SeqCst);
    g.join().unwrap();
    i.join().unwrap();
    let f = result.unwrap_err();
    let cause = match f {
        Fault::Unsafe { cause, .. } => cause,
        f => f.code(),
    };
    assert_eq!(cause, Code::WrongSequence, "{f:?}");
}

fn fault_of(m: Mischief) -> (Code, Fault<GripperError>) {
    let (result, _, _) = run_plan(0.7, m, |_| {});
    let f = result.unwrap_err();
    let cause = match f {
        Fault::Unsafe { cause, .. } => cause,
        f => f.code(),
    };
    (cause, f)
}

#[test]
fn a_fault_frame_from_the_gripper_is_a_gripper_fault() {
    let (code, f) = fault_of(Mischief {
        fault_after: Some((1, Code::BeyondLimit)),
        ..Mischief::default()
    });
    assert_eq!(code, Code::GripperFault, "{f:?}");
    // The gripper still answers STOP: the safe state holds.
    assert!(!matches!(f, Fault::Unsafe { .. }), "{f:?}");
}

#[test]
fn silence_is_a_timeout() {
    let (code, f) = fault_of(Mischief {
        silent_after: Some(1),
        ..Mischief::default()
    });
    assert_eq!(code, Code::Timeout, "{f:?}");
}

#[test]
fn a_lost_heartbeat_is_a_fault() {
    let (code, f) = fault_of(Mischief {
        mute_heartbeat: true,
        ..Mischief::default()
    });
    assert_eq!(code, Code::HeartbeatLost, "{f:?}");
}

#[test]
fn an_out_of_range_encoder_value_is_a_fault() {
    let (code, f) = fault_of(Mischief {
        bad_counts: Some(-5),
        ..Mischief::default()
    });
    assert_eq!(code, Code::OutOfRange, "{f:?}");
}

/// A plan made for another encoder calibration is refused.
#[test]
fn a_plan_for_another_calibration_is_refused() {
    let t = task();
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    let mut other = calibration(&t);
    other.counts_per_mm *= 2.0;
    assert_eq!(other.check(plan.rig_config()), Err(Code::WrongCalibration));
    assert_eq!(other.check(&[]), Err(Code::BadRigConfig));
    let mut short = calibration(&t);
    short.wrist_max_deg = 10.0;
    assert_eq!(short.check(plan.rig_config()), Err(Code::BadRigConfig));
}

/// The gripper's watch on the controller: without its heartbeat it stops
/// with a fault of its own, on the emergency identifier.
#[test]
fn the_gripper_faults_when_the_controller_goes_quiet() {
    let t = task();
    let bus = Arc::new(Bus::default());
    let mut listener = bus.port();
    let mut d = Device::new(
        bus.port(),
        HostClock::start(),
        node(GRIPPER),
        node(CONTROLLER),
        SimGripper::new(&t, 0.0, 1),
        20,
        Some(50),
    );
    let mut controller = bus.port();
    let beat = Message::Heartbeat {
        node: CONTROLLER,
        state: frame::OPERATIONAL,
    };
    let (id, data) = frame::encode(node(GRIPPER), &beat);
    use embedded_can::nb::Can;
    controller
        .transmit(&TestFrame::new(StandardId::new(id).unwrap(), &data).unwrap())
        .unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(200) {
        d.poll().unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(d.fault(), Some(Code::HeartbeatLost));
    let mut emergency = None;
    while let Ok(f) = listener.receive() {
        if let Ok(Message::Fault { code }) = frame::decode(node(GRIPPER), f.id, &f.data) {
            emergency = Some(code);
        }
    }
    assert_eq!(emergency, Some(Code::HeartbeatLost.number()));
}

fn message() -> impl Strategy<Value = Message> {
    let seq = any::<u8>();
    prop_oneof![
        (seq, 0u32..180_000)
            .prop_map(|(seq, angle_mdeg)| Message::Command(Command::Squeeze { seq, angle_mdeg })),
        seq.prop_map(|seq| Message::Command(Command::Open { seq })),
        seq.prop_map(|seq| Message::Command(Command::Read { seq })),
        seq.prop_map(|seq| Message::Command(Command::Stop { seq })),
        seq.prop_map(|seq| Message::Command(Command::Clear { seq })),
        (prop::sample::select(vec![frame::SQUEEZE, frame::OPEN]), seq)
            .prop_map(|(op, seq)| Message::Reply(Reply::Accepted { op, seq })),
        (
            prop::sample::select(vec![frame::SQUEEZE, frame::OPEN, frame::STOP, frame::CLEAR]),
            seq,
            any::<bool>()
        )
            .prop_map(|(op, seq, contact)| Message::Reply(Reply::Done {
                op,
                seq,
                contact
            })),
        (seq, any::<bool>(), any::<i32>()).prop_map(|(seq, valid, counts)| Message::Reply(
            Reply::Separation { seq, valid, counts }
        )),
        (1u8..=5, seq, any::<u8>()).prop_map(|(op, seq, code)| Message::Reply(Reply::Rejected {
            op,
            seq,
            code
        })),
        any::<u8>().prop_map(|code| Message::Fault { code }),
        (1u8..=127, prop::sample::select(vec![0u8, 4, 5, 0x7F]))
            .prop_map(|(node, state)| Message::Heartbeat { node, state }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// Any frame at all decodes to a message or a typed error, and a
    /// message decodes back to itself.
    #[test]
    fn decoding_is_total(id in 0u16..0x800, data in prop::collection::vec(any::<u8>(), 0..=8)) {
        let n = node(GRIPPER);
        match frame::decode(n, id, &data) {
            Ok(m) => {
                let (id2, data2) = frame::encode(n, &m);
                prop_assert_eq!(id2, id);
                // An emergency's manufacturer bytes are not kept.
                if !matches!(m, Message::Fault { .. }) {
                    prop_assert_eq!(&data2[..], &data[..]);
                }
                prop_assert_eq!(frame::decode(n, id2, &data2), Ok(m));
            }
            Err(DecodeError::Unrelated) => prop_assert!(
                ![n.command(), n.reply(), n.fault()].contains(&id)
                    && !(0x701..=0x77F).contains(&id)
            ),
            Err(DecodeError::BadDlc { id: i, .. } | DecodeError::BadField { id: i }) => {
                prop_assert_eq!(i, id)
            }
        }
    }

    #[test]
    fn messages_round_trip(m in message()) {
        let n = node(GRIPPER);
        let (id, data) = frame::encode(n, &m);
        prop_assert!(data.len() <= 8);
        prop_assert_eq!(frame::decode(n, id, &data), Ok(m));
    }
}
