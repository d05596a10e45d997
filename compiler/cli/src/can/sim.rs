//! `gwn gripper-sim --can IFACE TASK`: the gripper and the part between
//! its jaws, on a SocketCAN interface. The squeeze domain's mechanics play
//! nature: a true initial orientation (given, or drawn from the seed),
//! each squeeze turning it as the model says, the finger separation read
//! with noise within the task's tolerance. It answers the protocol as a
//! gripper does (`gwn_runtime::gripper::Device`), and can misbehave on
//! purpose (`--fault`).

use super::{node, open, CONTROLLER_NODE, GRIPPER_NODE};
use crate::io::{json, note, outln, Failure, Input};
use embedded_can::Frame as _;
use gwn_domains::squeeze::gripper::SimGripper;
use gwn_domains::squeeze::SqueezeTask;
use gwn_runtime::clock::HostClock;
use gwn_runtime::gripper::frame::Command;
use gwn_runtime::gripper::Device;
use gwn_runtime::Code;
use serde::Serialize;
use socketcan::{CanFrame, CanSocket};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// The SocketCAN interface (vcan0, can0).
    #[arg(long, value_name = "IFACE")]
    can: String,
    /// A squeeze task: its part, friction and sensor tolerance.
    task: PathBuf,
    /// This gripper's node id (1 to 127).
    #[arg(long, default_value_t = GRIPPER_NODE)]
    node: u8,
    /// The controller whose heartbeat it watches.
    #[arg(long, default_value_t = CONTROLLER_NODE)]
    controller: u8,
    /// The part's true orientation at start (degrees; default: drawn from
    /// --seed).
    #[arg(long, value_name = "DEG")]
    orientation: Option<f64>,
    /// Seed of the start orientation (without --orientation), the encoder
    /// noise and the choice between outcomes the model allows.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How long a motion takes (ms): DONE follows ACCEPTED this much later.
    #[arg(long, default_value_t = 20)]
    motion_ms: u32,
    /// Between heartbeats (ms).
    #[arg(long, default_value_t = 50)]
    heartbeat_ms: u32,
    /// Without the controller's heartbeat for this long (ms) once it has
    /// been heard, stop with a fault (0: do not watch).
    #[arg(long, default_value_t = 500)]
    watch_ms: u32,
    /// Exit after this many seconds without a command.
    #[arg(long, default_value_t = 30.0)]
    idle_secs: f64,
    /// Misbehave: drop=K (lose the K-th reply), delay=MS (every reply MS
    /// late), corrupt=K (the K-th reply one byte short), fault=K (a fault
    /// frame after the K-th command), silent-after=K (nothing at all after
    /// the K-th command), no-heartbeat=K (heartbeats stop after the K-th
    /// command; 0: from the start).
    #[arg(long, value_name = "KIND=K")]
    fault: Vec<String>,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Default)]
struct Faults {
    drop: Option<usize>,
    delay_ms: u64,
    corrupt: Option<usize>,
    fault: Option<usize>,
    silent_after: Option<usize>,
    no_heartbeat: Option<usize>,
}

fn faults(specs: &[String]) -> Result<Faults, Failure> {
    let mut f = Faults::default();
    for spec in specs {
        let bad = || {
            Failure::input(format!("--fault {spec}: expected drop=K, delay=MS, corrupt=K, fault=K, silent-after=K or no-heartbeat=K"),
            )
        };
        let (kind, k) = spec.split_once('=').ok_or_else(bad)?;
        let k: usize = k.parse().map_err(|_| bad())?;
        match kind {
            "drop" if k >= 1 => f.drop = Some(k),
            "delay" => f.delay_ms = k as u64,
            "corrupt" if k >= 1 => f.corrupt = Some(k),
            "fault" if k >= 1 => f.fault = Some(k),
            "silent-after" => f.silent_after = Some(k),
            "no-heartbeat" => f.no_heartbeat = Some(k),
            _ => return Err(bad()),
        }
    }
    Ok(f)
}

/// The socket, with the faults that touch what the gripper sends.
struct Faulty {
    socket: CanSocket,
    reply_id: u16,
    replies: usize,
    faults: Faults,
    silent: bool,
}

impl embedded_can::nb::Can for Faulty {
    type Frame = CanFrame;
    type Error = socketcan::Error;

    fn transmit(&mut self, f: &CanFrame) -> nb::Result<Option<CanFrame>, Self::Error> {
        if self.silent {
            return Ok(None);
        }
        let is_reply =
            matches!(f.id(), embedded_can::Id::Standard(s) if s.as_raw() == self.reply_id);
        if !is_reply {
            return self.socket.transmit(f);
        }
        self.replies += 1;
        if self.faults.drop == Some(self.replies) {
            return Ok(None);
        }
        if self.faults.delay_ms > 0 {
            std::thread::sleep(Duration::from_millis(self.faults.delay_ms));
        }
        if self.faults.corrupt == Some(self.replies) {
            let data = f.data();
            let short = &data[..data.len().saturating_sub(1)];
            if let Some(bad) = CanFrame::new(f.id(), short) {
                return self.socket.transmit(&bad);
            }
        }
        self.socket.transmit(f)
    }

    fn receive(&mut self) -> nb::Result<CanFrame, Self::Error> {
        self.socket.receive()
    }
}

#[derive(Serialize)]
struct Summary {
    commands: usize,
    squeezes: usize,
    start_deg: f64,
    end_deg: f64,
    /// The jaws' angle in the part's frame at the last squeeze, to compare
    /// with `gwn run`'s `grasp_deg`; modulo `period_deg`.
    grasp_deg: Option<f64>,
    period_deg: f64,
    fault: Option<&'static str>,
}

fn describe(c: &Command) -> String {
    match *c {
        Command::Squeeze { seq, angle_mdeg } => {
            format!("SQUEEZE {:.3}° (seq {seq})", f64::from(angle_mdeg) / 1000.0)
        }
        Command::Open { seq } => format!("OPEN (seq {seq})"),
        Command::Read { seq } => format!("READ (seq {seq})"),
        Command::Stop { seq } => format!("STOP (seq {seq})"),
        Command::Clear { seq } => format!("CLEAR (seq {seq})"),
    }
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let t = input.task(&a.task)?;
    let Some(t) = t.as_any().downcast_ref::<SqueezeTask>() else {
        return Err(Failure::input(format!(
            "{}: gripper-sim needs a squeeze task",
            a.task.display()
        )));
    };
    let f = faults(&a.fault)?;
    let gripper = node(a.node, "--node")?;
    let controller = node(a.controller, "--controller")?;
    let start = match a.orientation {
        Some(d) if d.is_finite() => d.to_radians(),
        Some(d) => return Err(Failure::input(format!("--orientation {d}: give degrees"))),
        None => {
            use rand::{Rng, SeedableRng};
            rand_chacha::ChaCha8Rng::seed_from_u64(a.seed).random_range(0.0..t.period)
        }
    };
    let socket = Faulty {
        socket: open(&a.can)?,
        reply_id: gripper.reply(),
        replies: 0,
        faults: f,
        silent: false,
    };
    let clock = HostClock::start();
    let watch = (a.watch_ms > 0).then_some(a.watch_ms);
    let mechanism = SimGripper::new(t, start, a.seed);
    let mut d = Device::new(
        socket,
        clock,
        gripper,
        controller,
        mechanism,
        a.heartbeat_ms,
        watch,
    );
    d.motion_ms = a.motion_ms;
    d.mute_heartbeat = f.no_heartbeat == Some(0);
    note!(
        "gripper-sim: node {} on {}, part at {:.3}°",
        gripper.id(),
        a.can,
        d.mechanism.theta.to_degrees()
    );
    let commands = serve(&mut d, &a, f)?;
    let s = Summary {
        commands,
        squeezes: d.mechanism.squeezes,
        start_deg: start.to_degrees(),
        end_deg: d.mechanism.theta.to_degrees(),
        grasp_deg: d.mechanism.grasp().map(f64::to_degrees),
        period_deg: t.period.to_degrees(),
        fault: d.fault().map(Code::name),
    };
    if a.json {
        json(&s)
    } else {
        print(&s)
    }
}

/// The gripper, answering commands until none came for --idle-secs, with
/// the faults asked for; the number of commands answered.
fn serve(
    d: &mut Device<Faulty, HostClock, SimGripper<'_>>,
    a: &Args,
    f: Faults,
) -> Result<usize, Failure> {
    let (mut commands, mut last) = (0usize, Instant::now());
    while last.elapsed().as_secs_f64() < a.idle_secs {
        let c = d
            .poll()
            .map_err(|e| Failure::input(format!("--can {}: {e}", a.can)))?;
        let Some(c) = c else {
            std::thread::sleep(Duration::from_micros(200));
            continue;
        };
        commands += 1;
        last = Instant::now();
        note!(
            "gripper-sim: {} -> part at {:.3}°",
            describe(&c),
            d.mechanism.theta.to_degrees()
        );
        if f.fault == Some(commands) {
            note!("gripper-sim: raising a fault");
            d.raise(Code::RigFailed)
                .map_err(|e| Failure::input(format!("--can {}: {e}", a.can)))?;
        }
        if f.no_heartbeat == Some(commands) {
            note!("gripper-sim: heartbeats stop");
            d.mute_heartbeat = true;
        }
        if f.silent_after == Some(commands) {
            note!("gripper-sim: silent from now on");
            set_silent(d);
        }
    }
    Ok(commands)
}

fn print(s: &Summary) -> Result<(), Failure> {
    outln!(
        "gripper-sim: {} commands, {} squeezes; the part went from {:.3}° to {:.3}°{}{}",
        s.commands,
        s.squeezes,
        s.start_deg,
        s.end_deg,
        s.grasp_deg
            .map(|g| format!(", held with the jaws at {g:.2}° in its frame"))
            .unwrap_or_default(),
        s.fault.map(|f| format!("; fault {f}")).unwrap_or_default()
    )
}

fn set_silent<K: gwn_runtime::Clock, M: gwn_runtime::gripper::Mechanism>(
    d: &mut Device<Faulty, K, M>,
) {
    d.can_mut().silent = true;
}
