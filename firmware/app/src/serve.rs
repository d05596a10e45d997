//! The controller's whole life on a co-simulation link: boot, runs on the
//! host's command, reports, and an exit status.
//!
//! The exit status is 0 if every run finished (reached its goal, ended at
//! a hopeful leaf, or gave up as the plan says), the fault code of the
//! first run that faulted, or the code that refused the plan. A run
//! whose act or sense gets no answer within [`Timeouts::reply_ms`] ends in
//! a timeout fault, reported, and the controller stops; if the host says
//! nothing for [`Timeouts::idle_ms`] between runs, it stops with
//! [`Code::Timeout`] too (unless an earlier fault already set the status).
//! Nothing waits forever.
//!
//! Between runs the host may update the plan ([`Down::Begin`], chunks,
//! [`Down::Commit`]: [`crate::update`]); the controller then boots again,
//! into the new plan if it passed every check, else into the old one. A
//! controller whose plan is refused still answers [`Down::Status`] and
//! takes updates: that is how a blank or broken controller gets a plan.

use crate::board::Board;
use crate::link::{Clock, Link, LinkRig};
use crate::protocol::{Down, Up, LOG_LEN};
use crate::store::{Mapped, Store};
use crate::text;
use crate::update::Update;
use core::fmt::Write as _;
use embedded_hal_nb::serial::{Read, Write};
use embedded_storage::nor_flash::NorFlash;
use gwn_runtime::{Code, Execution, Fault, Plan, Step};

/// How long the controller waits for the host.
#[derive(Clone, Copy, Debug)]
pub struct Timeouts {
    /// For the answer to an act or a sense.
    pub reply_ms: u32,
    /// For the next command between runs.
    pub idle_ms: u32,
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts {
            reply_ms: 2_000,
            idle_ms: 10_000,
        }
    }
}

type Line = heapless::String<LOG_LEN>;

/// Sends one log line; a line too long for a frame is cut short.
fn log<S: Read<u8> + Write<u8>, C: Clock>(link: &mut Link<S, C>, f: impl FnOnce(&mut Line)) {
    let mut line = Line::new();
    f(&mut line);
    // A lost log line must not stop the controller.
    let _ = link.send(Up::Log(line));
}

/// What a phase of the controller's life leads to.
enum Next {
    /// Stop with this status.
    Stop(u16, u8),
    /// The host began update `upload` of `size` bytes (request `seq`).
    Update { seq: u16, upload: u32, size: u32 },
}

/// Boots the plan in force in `store` on `board`, then serves runs and
/// updates over `link` until the host shuts it down or goes quiet; after
/// each update, committed or abandoned, it boots again. Returns the exit
/// status.
pub fn serve<B: Board, S: Read<u8> + Write<u8>, C: Clock, F: NorFlash + Mapped>(
    store: &mut Store<'_, F>,
    board: &B,
    link: &mut Link<S, C>,
    timeouts: &Timeouts,
) -> u8 {
    if store.keys_broken {
        log(link, |l| {
            let _ = write!(
                l,
                "{}: the key region does not decode: no plan runs",
                board.name()
            );
        });
    } else if store.keys.is_empty() {
        log(link, |l| {
            let _ = write!(l, "{}: no keys: unsigned plans run", board.name());
        });
    }
    let mut status = 0u8;
    loop {
        let next = match store.boot(board) {
            Ok(booted) => match store.open(booted.slot, board, None) {
                Ok(opened) => {
                    let state = state_of(store, Some(&opened), None, booted.fell_back);
                    status = 0;
                    booted_plan(&opened.plan, board, link, &booted);
                    runs(&opened.plan, &state, link, timeouts, &mut status)
                }
                Err(code) => refused(store, board, link, timeouts, code, &mut status),
            },
            Err(code) => refused(store, board, link, timeouts, code, &mut status),
        };
        match next {
            Next::Stop(seq, status) => return bye(link, board, seq, status),
            Next::Update { seq, upload, size } => {
                if let Some(seq) = update(store, board, link, timeouts, (seq, upload, size)) {
                    // Shut down mid-update: the old plan stays in force.
                    return bye(link, board, seq, status);
                }
            }
        }
    }
}

/// The [`Up::State`] for what is in force.
fn state_of<F: NorFlash + Mapped>(
    store: &Store<'_, F>,
    opened: Option<&gwn_runtime::envelope::Opened<'_>>,
    refused: Option<Code>,
    fell_back: Option<Code>,
) -> Up {
    Up::State {
        slot: store.active(),
        plan_id: opened.map(|o| o.plan.id()),
        sequence: opened.and_then(|o| o.seal).map_or(0, |s| s.sequence),
        refused: refused.map(Code::number),
        fell_back: fell_back.map(Code::number),
        keys: store.keys.len().min(255) as u8,
    }
}

fn booted_plan<B: Board, S: Read<u8> + Write<u8>, C: Clock>(
    plan: &Plan<'_>,
    board: &B,
    link: &mut Link<S, C>,
    booted: &crate::store::Booted,
) {
    let mut name = heapless::String::new();
    let _ = name.push_str(board.name());
    let _ = link.send(Up::Boot {
        board: name,
        plan_id: plan.id(),
        domain: plan.domain().code(),
        nodes: plan.node_count(),
        depth: plan.max_depth(),
    });
    if let Some(code) = booted.fell_back {
        log(link, |l| {
            let _ = write!(
                l,
                "{}: the other slot's plan was refused: {code}; slot {} runs",
                board.name(),
                booted.slot
            );
        });
    }
    log(link, |l| {
        let _ = write!(
            l,
            "{}: plan {:08x}, domain {:?}, {} nodes, depth {}",
            board.name(),
            plan.id(),
            plan.domain(),
            plan.node_count(),
            plan.max_depth()
        );
    });
}

/// Runs on the host's command, until it stops or begins an update.
fn runs<S: Read<u8> + Write<u8>, C: Clock>(
    plan: &Plan<'_>,
    state: &Up,
    link: &mut Link<S, C>,
    timeouts: &Timeouts,
    status: &mut u8,
) -> Next {
    loop {
        let frame = match link.receive(timeouts.idle_ms) {
            Ok(Some(f)) => f,
            // Noise: wait on.
            Err(Code::BadFrame) => continue,
            Ok(None) | Err(_) => return quiet(link, status),
        };
        match frame.body {
            Down::Run { run } => {
                let report = run_once(plan, link, run, timeouts);
                let lost =
                    matches!(report, Up::Fault { code, .. } if code == Code::Timeout.number());
                if let Up::Fault { code, .. } = report {
                    if *status == 0 {
                        *status = code;
                    }
                }
                let _ = link.reply(frame.seq, report);
                if lost {
                    // The host stopped answering mid-run: nobody to serve.
                    return Next::Stop(0, *status);
                }
            }
            other => {
                if let Some(next) = common(link, frame.seq, other, state, *status) {
                    return next;
                }
            }
        }
    }
}

/// A controller whose plan was refused: it says so, and serves status
/// requests and updates (the way to a plan) until the host stops.
fn refused<B: Board, S: Read<u8> + Write<u8>, C: Clock, F: NorFlash + Mapped>(
    store: &Store<'_, F>,
    board: &B,
    link: &mut Link<S, C>,
    timeouts: &Timeouts,
    code: Code,
    status: &mut u8,
) -> Next {
    *status = code.number();
    log(link, |l| {
        let _ = write!(l, "{}: plan refused: {code}", board.name());
    });
    let _ = link.send(Up::Refused {
        code: code.number(),
    });
    let state = state_of(store, None, Some(code), None);
    loop {
        let frame = match link.receive(timeouts.idle_ms) {
            Ok(Some(f)) => f,
            Err(Code::BadFrame) => continue,
            Ok(None) | Err(_) => return quiet(link, status),
        };
        let body = match frame.body {
            Down::Run { .. } => {
                let _ = link.reply(frame.seq, Up::Refused { code: *status });
                continue;
            }
            other => other,
        };
        if let Some(next) = common(link, frame.seq, body, &state, *status) {
            return next;
        }
    }
}

/// The commands every phase but an update answers alike.
fn common<S: Read<u8> + Write<u8>, C: Clock>(
    link: &mut Link<S, C>,
    seq: u16,
    body: Down,
    state: &Up,
    status: u8,
) -> Option<Next> {
    match body {
        Down::Shutdown => Some(Next::Stop(seq, status)),
        Down::Begin { upload, size } => Some(Next::Update { seq, upload, size }),
        Down::Status => {
            let _ = link.reply(seq, state.clone());
            None
        }
        Down::Chunk { upload, .. } | Down::Commit { upload } => {
            // No update of that id is in progress.
            let code = Code::BadChunk.number();
            let _ = link.reply(seq, Up::Abandoned { upload, code });
            None
        }
        // A stray answer: wait on.
        Down::Run { .. } | Down::Acted | Down::Reading { .. } => None,
    }
}

fn quiet<S: Read<u8> + Write<u8>, C: Clock>(link: &mut Link<S, C>, status: &mut u8) -> Next {
    if *status == 0 {
        *status = Code::Timeout.number();
    }
    log(link, |l| {
        let _ = l.push_str("the host went quiet; stopping");
    });
    Next::Stop(0, *status)
}

/// Update `upload` of `size` bytes, begun by request `seq`: chunks until a
/// commit, a refusal, or silence. Any end but a commit leaves the plan in
/// force as it was. `Some(seq)` when the host asked to shut down.
fn update<B: Board, S: Read<u8> + Write<u8>, C: Clock, F: NorFlash + Mapped>(
    store: &mut Store<'_, F>,
    board: &B,
    link: &mut Link<S, C>,
    timeouts: &Timeouts,
    (seq, upload, size): (u16, u32, u32),
) -> Option<u16> {
    let mut u = match Update::begin(store, upload, size) {
        Ok(u) => u,
        Err(code) => {
            abandon(link, board, seq, upload, code);
            return None;
        }
    };
    let _ = link.reply(seq, Up::Ack { upload, next: 0 });
    loop {
        let frame = match link.receive(timeouts.idle_ms) {
            Ok(Some(f)) => f,
            Err(Code::BadFrame) => continue,
            Ok(None) | Err(_) => {
                abandon(link, board, 0, upload, Code::Timeout);
                return None;
            }
        };
        let seq = frame.seq;
        match frame.body {
            Down::Chunk {
                upload: id,
                offset,
                data,
            } if id == upload => match u.chunk(store, offset, &data) {
                Ok(next) => {
                    let _ = link.reply(seq, Up::Ack { upload, next });
                }
                Err(code) => {
                    abandon(link, board, seq, upload, code);
                    return None;
                }
            },
            Down::Commit { upload: id } if id == upload => {
                let result = u.commit(store, board);
                committed(link, board, (seq, upload), result);
                return None;
            }
            Down::Shutdown => {
                log(link, |l| {
                    let _ = write!(
                        l,
                        "{}: update {upload:08x} abandoned: shut down",
                        board.name()
                    );
                });
                return Some(seq);
            }
            // The same begin again (its answer was lost): where to go on.
            Down::Begin {
                upload: id,
                size: n,
            } if id == upload && n == size => {
                let _ = link.reply(
                    seq,
                    Up::Ack {
                        upload,
                        next: u.received,
                    },
                );
            }
            // Another host, or a run asked for mid-update.
            Down::Begin { upload: id, .. }
            | Down::Chunk { upload: id, .. }
            | Down::Commit { upload: id } => {
                let code = Code::UpdateBusy.number();
                let _ = link.reply(seq, Up::Abandoned { upload: id, code });
            }
            Down::Run { .. } | Down::Status => {
                let code = Code::UpdateBusy.number();
                let _ = link.reply(seq, Up::Abandoned { upload, code });
            }
            Down::Acted | Down::Reading { .. } => {}
        }
    }
}

/// Tells the host how commit `(seq, upload)` went.
fn committed<B: Board, S: Read<u8> + Write<u8>, C: Clock>(
    link: &mut Link<S, C>,
    board: &B,
    (seq, upload): (u16, u32),
    result: Result<crate::update::Switched, Code>,
) {
    match result {
        Ok(s) => {
            let body = Up::Committed {
                upload,
                slot: s.slot,
                plan_id: s.plan_id,
                sequence: s.sequence,
            };
            let _ = link.reply(seq, body);
            log(link, |l| {
                let (name, id, slot) = (board.name(), s.plan_id, s.slot);
                let _ = write!(l, "{name}: plan {id:08x} in force in slot {slot}");
            });
        }
        Err(code) => abandon(link, board, seq, upload, code),
    }
}

fn abandon<B: Board, S: Read<u8> + Write<u8>, C: Clock>(
    link: &mut Link<S, C>,
    board: &B,
    seq: u16,
    upload: u32,
    code: Code,
) {
    let _ = link.reply(
        seq,
        Up::Abandoned {
            upload,
            code: code.number(),
        },
    );
    log(link, |l| {
        let _ = write!(l, "{}: update {upload:08x} abandoned: {code}", board.name());
    });
}

fn bye<B: Board, S: Read<u8> + Write<u8>, C: Clock>(
    link: &mut Link<S, C>,
    board: &B,
    seq: u16,
    status: u8,
) -> u8 {
    let _ = link.reply(
        seq,
        Up::Bye {
            status,
            stack_used: board.stack_used(),
        },
    );
    status
}

/// One run from the root, with a log line per step; its report.
fn run_once<S: Read<u8> + Write<u8>, C: Clock>(
    plan: &Plan<'_>,
    link: &mut Link<S, C>,
    run: u16,
    timeouts: &Timeouts,
) -> Up {
    let mut exec = Execution::new(plan);
    loop {
        let node = exec.node();
        let mut rig = LinkRig {
            link: &mut *link,
            run,
            node,
            reply_ms: timeouts.reply_ms,
        };
        let step = exec.step(&mut rig);
        let steps = exec.steps();
        match step {
            Ok(step) => {
                log(link, |l| {
                    let _ = text::step(l, run, steps, node, &step);
                    if let Step::Finished(o) = step {
                        let _ = text::held(l, plan, o.goal);
                    }
                });
                if let Step::Finished(o) = step {
                    let (end, ppm) = crate::protocol::end_fields(o.end);
                    return Up::Finished {
                        run,
                        node,
                        goal: o.goal,
                        steps: o.steps,
                        grasp: text::grasp(plan, o.goal),
                        end,
                        ppm,
                    };
                }
            }
            Err(f) => {
                log(link, |l| {
                    let _ = text::fault(l, run, node, &f);
                });
                return Up::Fault {
                    run,
                    node: f.node().unwrap_or(node),
                    steps,
                    code: f.code().number(),
                    safe: !matches!(f, Fault::Unsafe { .. }),
                };
            }
        }
    }
}
