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

use crate::board::Board;
use crate::boot::boot;
use crate::link::{Clock, Link, LinkRig};
use crate::protocol::{Down, Frame, Up, LOG_LEN};
use crate::text;
use core::fmt::Write as _;
use embedded_hal_nb::serial::{Read, Write};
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

/// Boots the plan in `region` on `board`, then serves runs over `link`
/// until the host shuts it down or goes quiet. Returns the exit status.
pub fn serve<B: Board, S: Read<u8> + Write<u8>, C: Clock>(
    region: &[u8],
    board: &B,
    link: &mut Link<S, C>,
    timeouts: &Timeouts,
) -> u8 {
    let plan = match boot(region, board) {
        Ok(p) => p,
        Err(code) => {
            log(link, |l| {
                let _ = write!(l, "{}: plan refused: {code}", board.name());
            });
            let _ = link.send(Up::Refused {
                code: code.number(),
            });
            return bye(link, board, 0, code.number());
        }
    };
    let mut name = heapless::String::new();
    let _ = name.push_str(board.name());
    let _ = link.send(Up::Boot {
        board: name,
        plan_id: plan.id(),
        domain: plan.domain().code(),
        nodes: plan.node_count(),
        depth: plan.max_depth(),
    });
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
    let mut status = 0u8;
    loop {
        match link.receive(timeouts.idle_ms) {
            Ok(Some(Frame {
                seq,
                body: Down::Run { run },
            })) => {
                let report = run_once(&plan, link, run, timeouts);
                let lost =
                    matches!(report, Up::Fault { code, .. } if code == Code::Timeout.number());
                if let Up::Fault { code, .. } = report {
                    if status == 0 {
                        status = code;
                    }
                }
                let _ = link.reply(seq, report);
                if lost {
                    // The host stopped answering mid-run: nobody to serve.
                    return bye(link, board, 0, status);
                }
            }
            Ok(Some(Frame {
                seq,
                body: Down::Shutdown,
            })) => return bye(link, board, seq, status),
            // A stray answer, or noise: wait on.
            Ok(Some(_)) | Err(Code::BadFrame) => {}
            Ok(None) | Err(_) => {
                if status == 0 {
                    status = Code::Timeout.number();
                }
                log(link, |l| {
                    let _ = write!(l, "{}: the host went quiet; stopping", board.name());
                });
                return bye(link, board, 0, status);
            }
        }
    }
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
