//! Host simulation: the real executor (`gwn_runtime::Execution`) drives a
//! simulated rig whose nature is the task model (each domain's `sim`
//! module).
//!
//! The rig holds one true world state. Each action moves it to one of the
//! outcomes the model allows and each sensing returns one of the readings the
//! model allows in it; which one is nature's choice:
//! - `random`: uniform over the allowed choices (and over initial states);
//! - `adversarial`: the choice that makes the rest of the run longest, or
//!   makes it fail if the plan has a hole, with ties broken at random;
//! - `script:FILE`: choices read from a file, in order (see [`Script`]).

use crate::source::TaskError;
use gwn_runtime::{Execution, Fault, Plan, Rig, Step};
use std::path::Path;

#[derive(Clone, Debug)]
pub enum Nature {
    Adversarial,
    Random,
    Script(Script),
}

/// Nature's moves, one per line: `state NAME` once first (the initial
/// state), then `outcome NAME` for each action and `reading NAME` for each
/// sensing, in the order the run needs them. `#` starts a comment.
#[derive(Clone, Debug)]
pub struct Script {
    pub(crate) file: std::path::PathBuf,
    pub(crate) moves: Vec<(usize, ScriptMove, String)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ScriptMove {
    State,
    Outcome,
    Reading,
}

impl Script {
    pub fn load(path: &Path) -> Result<Script, TaskError> {
        Script::parse(path, &crate::source::read_text(path)?)
    }

    pub fn parse(path: &Path, text: &str) -> Result<Script, TaskError> {
        let err = |line: usize, message: String| TaskError {
            file: path.to_path_buf(),
            line,
            column: 1,
            message,
        };
        let mut moves = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let mut words = line.split_whitespace();
            let kind = match words.next() {
                Some("state") => ScriptMove::State,
                Some("outcome") => ScriptMove::Outcome,
                Some("reading") => ScriptMove::Reading,
                Some(w) => {
                    return Err(err(
                        k + 1,
                        format!("unknown move \"{w}\"; expected state, outcome or reading"),
                    ))
                }
                None => continue,
            };
            let (Some(name), None) = (words.next(), words.next()) else {
                return Err(err(k + 1, "expected a move and one name".into()));
            };
            if (kind == ScriptMove::State) != moves.is_empty() {
                return Err(err(
                    k + 1,
                    "the script must start with exactly one `state NAME` line".into(),
                ));
            }
            moves.push((k + 1, kind, name.to_string()));
        }
        if moves.is_empty() {
            return Err(err(
                1,
                "empty script: it needs at least `state NAME`".into(),
            ));
        }
        Ok(Script {
            file: path.to_path_buf(),
            moves,
        })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("{0}")]
    Script(TaskError),
    #[error("the plan does not match the task: {0}")]
    Mismatch(String),
}

/// Runs the executor to its end, telling the rig (through `at`) which node
/// each step executes, since simulated natures look ahead in the plan.
/// Returns the result, the steps taken and the node it ended at.
pub fn run_telling_node<R: Rig>(
    plan: &Plan<'_>,
    rig: &mut R,
    at: impl Fn(&mut R, u16),
) -> (Result<gwn_runtime::Outcome, Fault<R::Error>>, u32, u16) {
    let mut exec = Execution::new(plan);
    let result = loop {
        at(rig, exec.node());
        match exec.step(rig) {
            Ok(Step::Finished(o)) => break Ok(o),
            Ok(_) => {}
            Err(e) => break Err(e),
        }
    };
    (result, exec.steps(), exec.node())
}

impl Nature {
    /// The name reports give it: `adversarial`, `random` or `script:FILE`.
    pub fn name(&self) -> String {
        match self {
            Nature::Adversarial => "adversarial".into(),
            Nature::Random => "random".into(),
            Nature::Script(s) => format!("script:{}", s.file.display()),
        }
    }
}
