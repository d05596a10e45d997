//! The host's side of a co-simulation: it reads the controller's frames,
//! answers each act and sense from the task's nature (a `World`, as `gwn
//! simulate` uses), starts the runs, and gathers the report.

pub use super::report::Refusal;
use crate::io::note;
use gwn_domains::simulate::World;
use gwn_firmware::protocol::{encode, end_of, Down, Frame, Reader, Up, MAX_FRAME};
use gwn_runtime::{Action, Code, End, Outcome, Plan, Sensor};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

/// The `--json` report of `gwn emulate`. Field names are a contract.
#[derive(Clone, Debug, Serialize, Default)]
pub struct EmulationReport {
    pub runs: usize,
    pub successes: usize,
    /// The load fault the controller refused the plan with.
    pub refused: Option<Refusal>,
    /// Fault name to count, over the runs.
    pub faults: BTreeMap<String, usize>,
    pub max_steps: u32,
    pub stated_depth: u32,
    /// QEMU's exit status (null on the host simulation).
    pub qemu_exit: Option<i32>,
    pub seconds: f64,
    /// The status the controller stopped with (0: every run reached its goal).
    pub exit_status: Option<u8>,
    /// Runs that ended at `Done` with the true state outside that goal.
    pub wrong_goal: usize,
    /// Runs that ended at a hopeful leaf (successes too where the claimed
    /// goal held; never failures).
    pub hopeful: usize,
    /// Hopeful ends whose claimed goal truly held.
    pub hopeful_right: usize,
    /// Runs that ended at a give-up leaf (finished, not faults).
    pub gave_up: usize,
    /// The runs covered every initial state and every choice of nature.
    pub exhaustive: bool,
    /// The controller's plan id (`{:08x}`), once it booted the plan.
    pub plan_id: Option<String>,
    pub board: Option<String>,
    /// Bytes of stack the controller used, where it measures that.
    pub stack_used: Option<u32>,
    /// Each fault's run reached the safe state.
    pub safe_after_faults: bool,
    pub first_failure: Option<String>,
    /// For squeeze plans: how the part is held at each goal reached (the
    /// jaws' angle in its frame, degrees), as the controller reports it.
    pub grasps: BTreeMap<u16, f64>,
    /// The runs' mean number of steps.
    pub mean_steps: f64,
    /// With nature `random` (drawn from the task's probabilities): the 95%
    /// intervals of the success rate (Wilson) and of the mean steps.
    pub success_interval: Option<[f64; 2]>,
    pub mean_steps_interval: Option<[f64; 2]>,
    /// Identification and calibration accuracy (the goal the controller
    /// ended at against the true part and calibration).
    #[serde(flatten)]
    pub identified: gwn_domains::report::Identified,
    /// With --upload: the upload's report (as `gwn upload --json`).
    pub upload: Option<super::report::UploadReport>,
    #[serde(skip)]
    pub total_steps: u64,
    #[serde(skip)]
    pub total_squares: f64,
}

impl EmulationReport {
    /// The mean steps, and with nature `random` the 95% intervals.
    pub fn finish(&mut self, random: bool) {
        let n = self.runs.max(1) as f64;
        self.mean_steps = self.total_steps as f64 / n;
        if random && self.runs > 0 {
            self.success_interval = Some(gwn_domains::report::wilson(self.successes, self.runs));
            self.mean_steps_interval = Some(gwn_domains::report::mean_interval(
                self.runs,
                self.total_steps as f64,
                self.total_squares,
            ));
        }
    }
}

/// How one run ended, for the report.
enum RunEnd {
    /// Its goal holds (a certain one, or a hopeful one that came true).
    Success,
    /// Neither success nor failure: a give-up, or a hopeful end whose
    /// goal did not hold.
    Unmet,
    /// A fault or a wrong goal, described.
    Failure(String),
}

/// Faults the host plays, to test the controller.
#[derive(Clone, Copy, Debug, Default)]
pub struct Inject {
    /// Answer this many acts and senses, then nothing at all.
    pub silent_after: Option<usize>,
    /// Answer the k-th sensing (from 1) with a reading the model rules out.
    pub bad_reading: Option<usize>,
}

/// How the session ended badly, apart from what the report says.
#[derive(Debug)]
pub enum SessionError {
    /// The controller said nothing for this long.
    Quiet(Duration),
    Io(std::io::Error),
    /// Nature could not answer (the plan and the task do not match).
    Nature(String),
    /// A frame that does not decode, or a request out of place.
    Protocol(String),
}

impl std::fmt::Display for SessionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SessionError::Quiet(d) => write!(
                f,
                "the controller said nothing for {:.0} s",
                d.as_secs_f64()
            ),
            SessionError::Io(e) => write!(f, "the link to the controller failed: {e}"),
            SessionError::Nature(e) => write!(f, "{e}"),
            SessionError::Protocol(e) => write!(f, "protocol: {e}"),
        }
    }
}

/// One side of a byte stream with a read timeout (a Unix socket).
pub trait Stream: Read + Write {
    fn set_timeout(&mut self, t: Duration) -> std::io::Result<()>;
}

impl Stream for std::os::unix::net::UnixStream {
    fn set_timeout(&mut self, t: Duration) -> std::io::Result<()> {
        self.set_read_timeout(Some(t))
    }
}

pub struct Session<'a, S: Stream> {
    stream: S,
    reader: Reader,
    buf: Vec<u8>,
    seq: u16,
    /// Longest the controller may be silent.
    pub patience: Duration,
    /// Print the controller's log lines on stderr.
    pub verbose: bool,
    pub inject: Inject,
    answered: usize,
    sensed: usize,
    /// Gone silent (see [`Inject::silent_after`]): nothing more is sent.
    silent: bool,
    world: Option<Box<dyn World + 'a>>,
    /// The controller's last boot message, when something else read it
    /// (an update waits for its answers past it).
    pub(super) booted: Option<Up>,
    /// Bytes put on the wire, and taken from it.
    pub wire_sent: usize,
    pub wire_received: usize,
}

impl<'a, S: Stream> Session<'a, S> {
    pub fn new(stream: S) -> Self {
        Session {
            stream,
            reader: Reader::default(),
            buf: Vec::new(),
            seq: 0,
            patience: Duration::from_secs(20),
            verbose: false,
            inject: Inject::default(),
            answered: 0,
            sensed: 0,
            silent: false,
            world: None,
            booted: None,
            wire_sent: 0,
            wire_received: 0,
        }
    }

    fn send(&mut self, seq: u16, body: Down) -> Result<(), SessionError> {
        if self.silent {
            return Ok(());
        }
        let mut out = [0u8; MAX_FRAME];
        let bytes = encode(&Frame { seq, body }, &mut out)
            .map_err(|c| SessionError::Protocol(format!("cannot encode a frame: {c}")))?;
        self.wire_sent += bytes.len();
        self.stream.write_all(bytes).map_err(SessionError::Io)
    }

    /// Sends `body` with one byte of its frame flipped (`gwn upload
    /// --fault corrupt=K`).
    pub(super) fn send_corrupt(&mut self, body: Down) -> Result<(), SessionError> {
        self.seq = self.seq.wrapping_add(1);
        let mut out = [0u8; MAX_FRAME];
        let frame = Frame {
            seq: self.seq,
            body,
        };
        let bytes = encode(&frame, &mut out)
            .map_err(|c| SessionError::Protocol(format!("cannot encode a frame: {c}")))?;
        let mut bad = bytes.to_vec();
        let mid = bad.len() / 2;
        // Not into a delimiter: the frame stays one frame, its CRC wrong.
        bad[mid] = if bad[mid] == 0x55 { 0xAA } else { 0x55 };
        self.wire_sent += bad.len();
        self.stream.write_all(&bad).map_err(SessionError::Io)
    }

    pub(super) fn request(&mut self, body: Down) -> Result<u16, SessionError> {
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        self.send(seq, body)?;
        Ok(seq)
    }

    fn show(&self, line: &str) {
        if self.verbose {
            note!("controller: {line}");
        }
    }

    /// The next frame; log lines are shown (with `verbose`) and skipped.
    pub(super) fn next(&mut self) -> Result<Frame<Up>, SessionError> {
        let start = Instant::now();
        loop {
            while let Some(b) = self.buf.first().copied() {
                self.buf.remove(0);
                match self.reader.push::<Up>(b) {
                    Some(Ok(Frame {
                        body: Up::Log(line),
                        ..
                    })) => self.show(&line),
                    Some(Ok(f)) => return Ok(f),
                    Some(Err(_)) => {
                        return Err(SessionError::Protocol(
                            "a frame from the controller does not decode".into(),
                        ))
                    }
                    None => {}
                }
            }
            let left = self.patience.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Err(SessionError::Quiet(self.patience));
            }
            self.stream
                .set_timeout(left.max(Duration::from_millis(1)))
                .map_err(SessionError::Io)?;
            let mut chunk = [0u8; 256];
            match self.stream.read(&mut chunk) {
                Ok(0) => {
                    return Err(SessionError::Io(std::io::Error::new(
                        ErrorKind::UnexpectedEof,
                        "the controller closed the link",
                    )))
                }
                Ok(n) => {
                    self.wire_received += n;
                    self.buf.extend_from_slice(&chunk[..n]);
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                Err(e) => return Err(SessionError::Io(e)),
            }
        }
    }

    /// Waits for the controller to boot its plan; then, if it accepted,
    /// plays up to `runs` runs with nature from `world` (made from the
    /// plan, which the host reads but leaves the controller to judge), and
    /// shuts it down.
    pub fn play(
        &mut self,
        plan: Option<&Plan<'_>>,
        world: Option<Box<dyn World + 'a>>,
        runs: usize,
        report: &mut EmulationReport,
    ) -> Result<(), SessionError> {
        report.safe_after_faults = true;
        let boot = match self.booted.take() {
            Some(b) => b,
            None => self.next()?.body,
        };
        match boot {
            Up::Refused { code } => {
                report.refused = Some(Refusal::of(code));
                // A refusing controller waits for updates: stop it.
                let seq = self.request(Down::Shutdown)?;
                return self.bye(seq, report);
            }
            Up::Boot {
                board,
                plan_id,
                depth,
                ..
            } => {
                report.board = Some(board.to_string());
                report.plan_id = Some(format!("{plan_id:08x}"));
                report.stated_depth = depth;
            }
            other => {
                return Err(SessionError::Protocol(format!(
                    "expected the controller to boot, got {other:?}"
                )))
            }
        }
        let (Some(plan), Some(world)) = (plan, world) else {
            return Err(SessionError::Protocol(
                "the controller accepted a plan the host cannot read".into(),
            ));
        };
        if report.plan_id.as_deref() != Some(&format!("{:08x}", plan.id())) {
            return Err(SessionError::Protocol(format!(
                "the controller runs plan {}, not {:08x}",
                report.plan_id.as_deref().unwrap_or("?"),
                plan.id()
            )));
        }
        self.world = Some(world);
        while report.runs < runs {
            let Some(start) = self.world_mut()?.begin().map_err(nature)? else {
                break;
            };
            let run = report.runs as u16;
            report.runs += 1;
            let seq = self.request(Down::Run { run })?;
            let (steps, end) = self.serve_run(seq, plan, report)?;
            report.max_steps = report.max_steps.max(steps);
            report.total_steps += u64::from(steps);
            report.total_squares += f64::from(steps) * f64::from(steps);
            match end {
                RunEnd::Success => report.successes += 1,
                RunEnd::Unmet => {}
                RunEnd::Failure(why) if report.first_failure.is_none() => {
                    report.first_failure = Some(format!("run {run}, starting {start}: {why}"));
                }
                RunEnd::Failure(_) => {}
            }
            if self.silent {
                // The controller gives up on a silent host by itself.
                return self.bye(0, report);
            }
        }
        report.exhaustive = self.world.as_ref().is_some_and(|w| w.exhausted());
        let seq = self.request(Down::Shutdown)?;
        self.bye(seq, report)
    }

    /// The faults asked for that the runs never reached, and why.
    pub fn unplayed(&self) -> Option<String> {
        let mut missed = Vec::new();
        if let Some(k) = self.inject.bad_reading.filter(|k| *k > self.sensed) {
            missed.push(format!(
                "bad-reading={k} was never injected (the runs made {} sensings)",
                self.sensed
            ));
        }
        if let Some(k) = self.inject.silent_after.filter(|_| !self.silent) {
            missed.push(format!(
                "silent-after={k} was never injected (the runs asked for {} answers)",
                self.answered
            ));
        }
        (!missed.is_empty()).then(|| missed.join(", "))
    }

    fn world_mut(&mut self) -> Result<&mut (dyn World + 'a), SessionError> {
        match self.world.as_deref_mut() {
            Some(w) => Ok(w),
            None => Err(SessionError::Protocol("no nature".into())),
        }
    }

    /// Answers one run's requests until its report; its steps and end.
    fn serve_run(
        &mut self,
        run_seq: u16,
        plan: &Plan<'_>,
        report: &mut EmulationReport,
    ) -> Result<(u32, RunEnd), SessionError> {
        loop {
            let f = self.next()?;
            match f.body {
                Up::Act { node, action, .. } => {
                    let a = Action::decode(action).ok_or_else(|| {
                        SessionError::Protocol(format!(
                            "an action record that does not decode: {action:?}"
                        ))
                    })?;
                    self.world_mut()?.act(node, a).map_err(nature)?;
                    self.answer(f.seq, Down::Acted)?;
                }
                Up::Sense { node, sensor, .. } => {
                    let s = Sensor::decode(sensor).ok_or_else(|| {
                        SessionError::Protocol(format!(
                            "a sensor record that does not decode: {sensor:?}"
                        ))
                    })?;
                    let mut value = self.world_mut()?.sense(node, s).map_err(nature)?;
                    self.sensed += 1;
                    if self.inject.bad_reading == Some(self.sensed) {
                        value = outside(s);
                    }
                    self.answer(f.seq, Down::Reading { value })?;
                }
                Up::Safe { .. } => self.world_mut()?.safe(),
                Up::Finished {
                    node,
                    goal,
                    steps,
                    grasp,
                    end,
                    ppm,
                    ..
                } if f.seq == run_seq => {
                    let end = end_of(end, ppm).ok_or_else(|| {
                        SessionError::Protocol(format!("a run's end of unknown kind {end}"))
                    })?;
                    if let (Some(g), End::Certain | End::Hopeful { .. }) = (grasp, end) {
                        report.grasps.insert(goal, f64::from(g).to_degrees());
                    }
                    let o = Outcome { goal, steps, end };
                    let truth = self.world_mut()?.truth();
                    report.identified.count(plan, &o, &truth);
                    return Ok((steps, self.finished(node, &o, report)?));
                }
                Up::Fault {
                    node,
                    steps,
                    code,
                    safe,
                    ..
                } if f.seq == run_seq => {
                    let name = Code::from_number(code).map_or("unknown", Code::name);
                    *report.faults.entry(name.to_string()).or_default() += 1;
                    report.safe_after_faults &= safe;
                    let safe = if safe {
                        ""
                    } else {
                        ", and the safe state failed"
                    };
                    return Ok((
                        steps,
                        RunEnd::Failure(format!("fault {name} ({code}) at node {node}{safe}")),
                    ));
                }
                other => {
                    return Err(SessionError::Protocol(format!(
                        "unexpected during a run: {other:?}"
                    )))
                }
            }
        }
    }

    /// Counts a finished run by how it ended, judged by nature where it
    /// claims a goal.
    fn finished(
        &mut self,
        node: u16,
        o: &Outcome,
        report: &mut EmulationReport,
    ) -> Result<RunEnd, SessionError> {
        Ok(match o.end {
            End::Certain => match self.world_mut()?.judge(node, o) {
                Some(why) => {
                    report.wrong_goal += 1;
                    RunEnd::Failure(why)
                }
                None => RunEnd::Success,
            },
            End::Hopeful { .. } => {
                report.hopeful += 1;
                if self.world_mut()?.judge(node, o).is_none() {
                    report.hopeful_right += 1;
                    RunEnd::Success
                } else {
                    RunEnd::Unmet
                }
            }
            End::GiveUp => {
                report.gave_up += 1;
                RunEnd::Unmet
            }
        })
    }

    /// Answers a request, unless the host has been told to go silent.
    fn answer(&mut self, seq: u16, body: Down) -> Result<(), SessionError> {
        self.answered += 1;
        if self.inject.silent_after.is_some_and(|k| self.answered > k) {
            self.silent = true;
        }
        self.send(seq, body)
    }

    /// Stops the controller; its exit status.
    pub fn shutdown(&mut self) -> Result<u8, SessionError> {
        let seq = self.request(Down::Shutdown)?;
        let mut report = EmulationReport::default();
        self.bye(seq, &mut report)?;
        Ok(report.exit_status.unwrap_or(0))
    }

    fn bye(&mut self, seq: u16, report: &mut EmulationReport) -> Result<(), SessionError> {
        loop {
            let f = self.next()?;
            if let Up::Bye { status, stack_used } = f.body {
                if seq == 0 || f.seq == seq {
                    report.exit_status = Some(status);
                    report.stack_used = stack_used;
                    return Ok(());
                }
            }
        }
    }
}

fn nature(e: gwn_domains::simulate::SimError) -> SessionError {
    SessionError::Nature(e.to_string())
}

/// A reading no branch of `s` takes: past the last reading of a finite
/// sensor or a beam; for the separation sensor, which has a branch for
/// every count, one the plan has no branch for is not always possible, so
/// it reads the lowest count (the model rules out a part that thin).
fn outside(s: Sensor) -> i32 {
    match s {
        Sensor::Separation { .. } => i32::MIN,
        Sensor::Finite { .. } | Sensor::Beam { .. } => i32::from(s.branches()),
    }
}
