//! A controller with its own actuators and sensors: boot, one run on the
//! board's rig, a text log line per step on any `core::fmt::Write` (a
//! UART), and an exit status, as [`crate::serve`] gives one.

use crate::board::Board;
use crate::boot::boot;
use crate::text;
use core::fmt::Write;
use gwn_runtime::envelope::PublicKey;
use gwn_runtime::{Code, Execution, Plan, Rig, Step};

/// Boots the plan in `region` on `board` (signed by one of `keys`, if
/// any), makes the rig for it (from its
/// rig section, say) with `rig`, and runs it once, logging each step to
/// `log`; returns 0 if the run finished (its goal reached, a hopeful end,
/// or a give-up: the log line tells which), else the refusal or fault
/// code. The rig is in its safe state after any fault and any give-up.
pub fn run_local<B: Board, R: Rig, W: Write>(
    region: &[u8],
    board: &B,
    keys: &[PublicKey],
    rig: impl FnOnce(&Plan<'_>) -> Result<R, Code>,
    log: &mut W,
) -> u8 {
    let booted = boot(region, board, keys).and_then(|o| rig(&o.plan).map(|r| (o.plan, r)));
    let (plan, mut rig) = match booted {
        Ok(p) => p,
        Err(code) => {
            let _ = write!(log, "{}: plan refused: {code}\r\n", board.name());
            return code.number();
        }
    };
    let _ = write!(
        log,
        "{}: plan {:08x}, domain {:?}, {} nodes, depth {}\r\n",
        board.name(),
        plan.id(),
        plan.domain(),
        plan.node_count(),
        plan.max_depth()
    );
    let mut exec = Execution::new(&plan);
    loop {
        let node = exec.node();
        match exec.step(&mut rig) {
            Ok(step) => {
                let _ = text::step(log, 0, exec.steps(), node, &step);
                if let Step::Finished(o) = step {
                    let _ = text::held(log, &plan, o.goal);
                }
                let _ = log.write_str("\r\n");
                if let Step::Finished(_) = step {
                    return 0;
                }
            }
            Err(f) => {
                let _ = text::fault(log, 0, node, &f);
                let _ = log.write_str("\r\n");
                return f.code().number();
            }
        }
    }
}
