//! Plan updates over CAN (`docs/can-protocol.md`, "Plan updates"): `gwn
//! upload --can IFACE` (the host, a CANopen-style SDO block download) and
//! `gwn controller --can IFACE` (a cell's controller application compiled
//! for the host, `gwn_firmware::cell`, its flash in a file).

use super::{node, open, CONTROLLER_NODE, GRIPPER_NODE};
use crate::emulate::report::{refusal, Faults, UploadReport};
use crate::io::{note, outln, write, Failure, Input};
use gwn_firmware::cell::Lent;
use gwn_firmware::store::Mapped;
use gwn_firmware::update::can::CanServer;
use gwn_firmware::update::sdo::{self, Request, Response, BLOCK, SEGMENT};
use gwn_runtime::clock::HostClock;
use gwn_runtime::gripper::{Calibration, GripperRig, Timing};
use gwn_runtime::table::crc32;
use socketcan::{CanFrame, CanSocket, EmbeddedFrame, Socket, StandardId};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Tries per message or block before the update is given up.
const TRIES: u32 = 8;
/// Bits of a classic frame with 8 data bytes and an 11-bit identifier,
/// at its worst-case stuffing: 47 + 64 fixed, 24 stuff bits.
const FRAME_BITS: f64 = 135.0;
/// The bus rate the figures assume, bits per second.
pub const CAN_RATE: f64 = 500_000.0;

struct Bus {
    sock: CanSocket,
    node: u8,
    frames: usize,
}

impl Bus {
    fn send(&mut self, r: Request) -> Result<(), String> {
        let id = StandardId::new(sdo::request_id(self.node)).ok_or("bad node id")?;
        let f = CanFrame::new(id, &r.encode()).ok_or("bad frame")?;
        let start = Instant::now();
        loop {
            match self.sock.write_frame(&f) {
                Ok(()) => break,
                // A full transmit queue (a busy bus): wait for room.
                Err(e) if start.elapsed() < Duration::from_secs(2) && is_full(&e) => {
                    std::thread::sleep(Duration::from_micros(200));
                }
                Err(e) => return Err(format!("cannot send: {e}")),
            }
        }
        self.frames += 1;
        Ok(())
    }

    /// The next response of this controller within `wait` that `fits`.
    fn answer(
        &mut self,
        wait: Duration,
        fits: &dyn Fn(&Response) -> bool,
    ) -> Result<Option<Response>, String> {
        let start = Instant::now();
        let want = sdo::response_id(self.node);
        while start.elapsed() < wait {
            match self.sock.read_frame() {
                Ok(f) => {
                    let ours = matches!(f.id(), socketcan::Id::Standard(s) if s.as_raw() == want);
                    if !ours || f.is_remote_frame() {
                        continue;
                    }
                    self.frames += 1;
                    if let Some(r) = Response::decode(f.data()).filter(|r| fits(r)) {
                        return Ok(Some(r));
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    std::thread::sleep(Duration::from_micros(200));
                }
                Err(e) => return Err(format!("cannot read: {e}")),
            }
        }
        Ok(None)
    }

    /// Sends `r` until it is answered with a response that `fits`.
    fn ask(
        &mut self,
        r: Request,
        wait: Duration,
        fits: &dyn Fn(&Response) -> bool,
        report: &mut UploadReport,
    ) -> Result<Response, String> {
        for k in 0..TRIES {
            if k > 0 {
                report.retries += 1;
            }
            self.send(r)?;
            if let Some(a) = self.answer(wait, fits)? {
                return Ok(a);
            }
        }
        Err(format!(
            "no answer from node {} after {TRIES} tries",
            self.node
        ))
    }
}

fn is_full(e: &std::io::Error) -> bool {
    // ENOBUFS: the interface's transmit queue is full.
    e.kind() == std::io::ErrorKind::WouldBlock || e.raw_os_error() == Some(105)
}

/// The segment at byte `at`, padded with zeros.
fn segment(image: &[u8], at: usize, seq: u8) -> Request {
    let mut data = [0u8; SEGMENT];
    for (i, d) in data.iter_mut().enumerate() {
        *d = image.get(at + i).copied().unwrap_or(0);
    }
    Request::Segment { seq, data }
}

/// Uploads `image` to node `node` on `iface`.
pub fn upload(
    iface: &str,
    node_id: u8,
    image: &[u8],
    faults: &Faults,
    ack_wait: Duration,
    report: &mut UploadReport,
) -> Result<(), String> {
    let start = Instant::now();
    let sock = open(iface).map_err(|f| f.message)?;
    let mut bus = Bus {
        sock,
        node: node_id,
        frames: 0,
    };
    let token = rand::random::<u8>().max(1);
    let size = u32::try_from(image.len())
        .ok()
        .filter(|s| *s < 1 << 24)
        .ok_or("a plan of 16 MiB or more")?;
    report.bytes = image.len();
    let r = transfer(&mut bus, image, (size, token), faults, ack_wait, report);
    report.frames = bus.frames;
    report.wire_bytes = bus.frames * 8;
    report.link_seconds = bus.frames as f64 * FRAME_BITS / CAN_RATE;
    report.seconds = start.elapsed().as_secs_f64();
    r?;
    if faults.cut.is_some() && report.slot.is_none() && report.refused.is_none() {
        return Ok(());
    }
    let state = bus.ask(
        Request::Status,
        Duration::from_secs(1),
        &|r| matches!(r, Response::State { .. }),
        report,
    );
    match state {
        Ok(Response::State {
            slot,
            plan_id,
            fell_back,
            ..
        }) => {
            // DONE does not say which slot: STATUS does.
            if report.slot.is_some() {
                report.slot = Some(slot);
            }
            report.running = (plan_id != 0).then(|| format!("{plan_id:08x}"));
            report.fell_back = (fell_back != 0).then(|| refusal(fell_back));
        }
        // A cell's controller runs the new plan at once and answers only
        // after the run: DONE has said which plan is in force.
        Err(e) if report.running.is_some() => {
            note!("gwn upload: {e} to STATUS (running a plan?); DONE named the plan in force");
        }
        Err(e) => return Err(e),
        Ok(_) => {}
    }
    report.frames = bus.frames;
    report.wire_bytes = bus.frames * 8;
    report.link_seconds = bus.frames as f64 * FRAME_BITS / CAN_RATE;
    Ok(())
}

fn transfer(
    bus: &mut Bus,
    image: &[u8],
    (size, token): (u32, u8),
    faults: &Faults,
    ack_wait: Duration,
    report: &mut UploadReport,
) -> Result<(), String> {
    let mine = move |r: &Response| match r {
        Response::Ready { token: t, .. }
        | Response::BlockAck { token: t, .. }
        | Response::Done { token: t, .. }
        | Response::Aborted { token: t, .. } => *t == token,
        Response::State { .. } => false,
    };
    let ready = bus.ask(
        Request::Initiate { size, token },
        ack_wait * 20,
        &mine,
        report,
    )?;
    if let Response::Aborted { code, .. } = ready {
        report.refused = Some(refusal(code));
        return Ok(());
    }
    let mut faults = faults.clone();
    let mut offset = 0usize;
    let mut sent_segments = 0usize;
    let mut tries = 0;
    while offset < image.len() {
        let n = (image.len() - offset)
            .div_ceil(SEGMENT)
            .min(usize::from(BLOCK));
        let block = offset / (SEGMENT * usize::from(BLOCK));
        if faults.interleave.take_if(|k| *k == block).is_some() {
            interleave(bus, size, token, report)?;
        }
        if send_block(
            bus,
            image,
            (offset, n),
            &mut faults,
            &mut sent_segments,
            report,
        )? {
            return Ok(());
        }
        match bus.answer(ack_wait, &mine)? {
            Some(Response::BlockAck { next, .. }) => {
                let next = next as usize;
                if next < offset + n * SEGMENT && next < image.len() {
                    report.retries += 1;
                }
                offset = next;
                tries = 0;
            }
            Some(Response::Aborted { code, .. }) => {
                report.refused = Some(refusal(code));
                return Ok(());
            }
            Some(other) => return Err(format!("an answer out of place: {other:?}")),
            None => {
                // The block's answer lost, or its last segment: again.
                report.retries += 1;
                tries += 1;
                if tries >= TRIES {
                    return Err(format!("no block answer after {TRIES} tries"));
                }
            }
        }
    }
    let end = Request::End {
        crc: crc32(image),
        token,
    };
    match bus.ask(end, ack_wait * 40, &mine, report)? {
        Response::Done { plan_id, .. } => {
            report.slot = Some(0);
            report.running = Some(format!("{plan_id:08x}"));
            Ok(())
        }
        Response::Aborted { code, .. } => {
            report.refused = Some(refusal(code));
            Ok(())
        }
        other => Err(format!("the end was answered {other:?}")),
    }
}

/// Sends the `n` segments of the block at `offset`, with the faults asked
/// for; true when `cut` stopped it.
fn send_block(
    bus: &mut Bus,
    image: &[u8],
    (offset, n): (usize, usize),
    faults: &mut Faults,
    sent: &mut usize,
    report: &mut UploadReport,
) -> Result<bool, String> {
    for seq in 1..=n {
        let k = *sent;
        *sent += 1;
        report.chunks += 1;
        let at = offset + (seq - 1) * SEGMENT;
        let mut seg = segment(image, at, seq as u8);
        if faults.lose.take_if(|f| *f == k).is_some() {
            continue;
        }
        if faults.corrupt.take_if(|f| *f == k).is_some() {
            if let Request::Segment { data, .. } = &mut seg {
                data[0] ^= 0x55;
            }
        }
        if faults.reorder.take_if(|f| *f == k).is_some() && seq < n {
            bus.send(segment(image, at + SEGMENT, seq as u8 + 1))?;
        }
        bus.send(seg)?;
        if faults.repeat.take_if(|f| *f == k).is_some() {
            bus.send(seg)?;
        }
        if faults.cut == Some(k) {
            return Ok(true);
        }
    }
    Ok(false)
}

/// A second host's initiate: it must be refused as busy.
fn interleave(
    bus: &mut Bus,
    size: u32,
    token: u8,
    report: &mut UploadReport,
) -> Result<(), String> {
    let other = token.wrapping_add(1).max(1);
    let theirs = move |r: &Response| matches!(r, Response::Aborted { token: t, .. } | Response::Ready { token: t, .. } if *t == other);
    match bus.ask(
        Request::Initiate { size, token: other },
        Duration::from_secs(1),
        &theirs,
        report,
    )? {
        Response::Aborted { code, .. } if code == gwn_runtime::Code::UpdateBusy.number() => Ok(()),
        r => Err(format!(
            "a second host's initiate was answered {r:?}, not update-busy"
        )),
    }
}

#[derive(clap::Args)]
pub struct ControllerArgs {
    /// The SocketCAN interface (vcan0, can0).
    #[arg(long, value_name = "IFACE")]
    can: String,
    /// Its node id (updates on 0x600 + id, answers on 0x580 + id; its
    /// heartbeat, with --run, on 0x700 + id).
    #[arg(long, default_value_t = CONTROLLER_NODE)]
    node: u8,
    /// Its PLAN region (`gwn upload --emulated --flash`'s format), read
    /// first (blank if the file does not exist) and written after each
    /// update put in force.
    #[arg(long, value_name = "FILE")]
    flash: PathBuf,
    /// A public key it trusts (repeat for several); without, it takes
    /// unsigned plans.
    #[arg(long, value_name = "KEY.pub")]
    key: Vec<PathBuf>,
    /// Run the plan in force at start and after each update put in force,
    /// as a cell's controller does (the STM32F407 firmware's loop): a
    /// squeeze plan on the gripper at --gripper over the same bus (`gwn
    /// gripper-sim`, say). Without, it only logs the plan it would run.
    #[arg(long)]
    run: bool,
    /// With --run: the gripper's node id.
    #[arg(long, default_value_t = GRIPPER_NODE)]
    gripper: u8,
    /// With --run: the gripper's encoder calibration (a plan made for
    /// another is refused).
    #[arg(long, default_value_t = 1000.0)]
    counts_per_mm: f32,
    /// With --run: the widest the jaws open (mm).
    #[arg(long, default_value_t = 200.0)]
    max_width_mm: f32,
    /// Stop after this many seconds (default: on Ctrl-C only).
    #[arg(long, value_name = "SECS")]
    r#for: Option<f64>,
    /// Stop once this many updates have ended (put in force or not) and
    /// the bus has been quiet for a second.
    #[arg(long, value_name = "N")]
    updates: Option<usize>,
}

/// The controller's log lines (the firmware's, ending in CR LF) on stderr.
struct Log;

impl std::fmt::Write for Log {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        use std::io::Write as _;
        let _ = std::io::stderr().write_all(s.replace('\r', "").as_bytes());
        Ok(())
    }
}

/// What the controller does with the plan in force: runs it on the
/// gripper (--run) or names it.
struct Runner<'k> {
    run: bool,
    keys: &'k [gwn_runtime::envelope::PublicKey],
    calibration: Calibration,
    gripper: gwn_runtime::gripper::frame::NodeId,
    controller: gwn_runtime::gripper::frame::NodeId,
}

impl Runner<'_> {
    fn run(&self, region: &[u8], can: &mut CanSocket, clock: &HostClock, log: &mut Log) -> u8 {
        let board = crate::emulate::host::HOST_BOARD;
        if !self.run {
            return name_plan(region, &board, self.keys, log);
        }
        // The bus lent to the gripper rig for this run only.
        let rig = |plan: &gwn_runtime::Plan<'_>| {
            if plan.domain() != gwn_runtime::DomainKind::Squeeze {
                return Err(gwn_runtime::Code::WrongDomain);
            }
            self.calibration.check(plan.rig_config())?;
            let (timing, can) = (Timing::default(), can);
            Ok(GripperRig::new(
                Lent(can),
                clock,
                self.gripper,
                self.controller,
                self.calibration,
                timing,
            ))
        };
        gwn_firmware::run_local(region, &board, self.keys, rig, log)
    }
}

/// `gwn controller --can`: the controller application's cell loop on a
/// host ([`gwn_firmware::cell`]): the plan in force run (with --run) or
/// named, then updates served, and again after each one put in force.
pub fn controller(a: ControllerArgs, input: Input) -> Result<(), Failure> {
    let keys = crate::keys::read_public(&a.key, input)?;
    let mut region = crate::emulate::host::read_flash(Some(&a.flash), input)?;
    let node_id = node(a.node, "--node")?;
    let runner = Runner {
        run: a.run,
        keys: &keys,
        calibration: Calibration {
            counts_per_mm: a.counts_per_mm,
            max_width_mm: a.max_width_mm,
            wrist_min_deg: 0.0,
            wrist_max_deg: 180.0,
        },
        gripper: node(a.gripper, "--gripper")?,
        controller: node_id,
    };
    let mut sock = open(&a.can)?;
    let until = a
        .r#for
        .map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0)));
    let mut ended = 0usize;
    let mut server = CanServer::new(node_id.id());
    // With a gripper on the bus, the controller beats between runs too.
    server.heartbeat_ms = a.run.then_some(Timing::default().heartbeat_ms);
    let mut saved = Ok(());
    {
        let mut store = gwn_firmware::store::Store::new(
            gwn_firmware::store::ram::RamFlash::new(&mut region),
            &keys,
        )
        .ok_or_else(|| Failure::input("the PLAN region is too small for a store".into()))?;
        note!(
            "controller: node {} on {}, {} keys; serving updates",
            node_id.id(),
            a.can,
            keys.len()
        );
        let flash = &a.flash;
        let busy = gwn_runtime::Code::UpdateBusy.number();
        // The last answer or run: the quiet second is counted from it.
        let last = std::cell::Cell::new(Instant::now());
        let served = gwn_firmware::cell::cell(
            &mut store,
            &crate::emulate::host::HOST_BOARD,
            (&mut sock, &mut server),
            &mut HostClock::start(),
            &mut Log,
            |region, can, clock, log| {
                let status = runner.run(region, can, clock, log);
                last.set(Instant::now());
                status
            },
            |store, answer| {
                if answer.is_some() {
                    last.set(Instant::now());
                }
                match answer {
                    Some(Response::Done { .. }) => {
                        if saved.is_ok() {
                            saved = write(flash, store.flash.mapped(), &[]);
                        }
                        ended += 1;
                    }
                    Some(Response::Aborted { code, .. }) if code != busy => ended += 1,
                    _ => {}
                }
                // After the last update, a second for the host's status request.
                let done = a.updates.is_some_and(|n| ended >= n)
                    && last.get().elapsed() > Duration::from_secs(1);
                until.is_some_and(|t| Instant::now() >= t) || done
            },
        );
        served.map_err(|c| Failure::input(format!("--can {}: {c}", a.can)))?;
    }
    saved?;
    write(&a.flash, &region, &[])?;
    outln!("controller: {ended} updates ended")?;
    Ok(())
}

/// Without --run: the plan the controller would run, or its refusal; the
/// status a run would start from.
fn name_plan(
    region: &[u8],
    board: &gwn_firmware::board::CoSim,
    keys: &[gwn_runtime::envelope::PublicKey],
    log: &mut Log,
) -> u8 {
    use std::fmt::Write as _;
    match gwn_firmware::boot(region, board, keys) {
        Ok(o) => {
            let p = o.plan;
            let _ = write!(
                log,
                "host: plan {:08x}, domain {:?}, {} nodes (not run: no --run)\r\n",
                p.id(),
                p.domain(),
                p.node_count()
            );
            0
        }
        Err(code) => {
            let _ = write!(log, "host: plan refused: {code}\r\n");
            code.number()
        }
    }
}
