//! Nature's side of a run: a [`World`] holds one true world state, moves
//! it through each action to one of the outcomes the task's model allows,
//! and reads it with one of the readings the model allows (each domain's
//! `sim` module). `gwn simulate` runs the real executor
//! (`gwn_runtime::Execution`) against it on the host ([`simulate`]); `gwn
//! emulate` forwards a firmware's requests to it.
//!
//! Which outcome and reading, and which initial state, is nature's choice:
//! - `random`: uniform over the allowed choices (and over initial states);
//! - `adversarial`: the choice that makes the rest of the run longest, or
//!   makes it fail if the plan has a hole, with ties broken at random;
//! - `every`: run after run, every initial state and every choice nature
//!   may make, each combination once ([`Choices`]), up to the run bound;
//! - `script:FILE`: choices read from a file, in order (see [`Script`]).

use crate::report::SimReport;
pub use crate::report::Truth;
use crate::source::TaskError;
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, End, Execution, Fault, Outcome, Plan, Rig, RigError, Sensor, Step};
use std::path::Path;

#[derive(Clone, Debug)]
pub enum Nature {
    Adversarial,
    Random,
    /// Every initial state and every choice, once each.
    Every,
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

impl ScriptMove {
    pub(crate) fn word(self) -> &'static str {
        match self {
            ScriptMove::State => "state",
            ScriptMove::Outcome => "outcome",
            ScriptMove::Reading => "reading",
        }
    }
}

impl Script {
    pub fn load(path: &Path, limit: u64) -> Result<Script, TaskError> {
        Script::parse(path, &crate::source::read_text(path, limit)?)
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

impl RigError for SimError {}

impl Nature {
    /// The name reports give it: `adversarial`, `random`, `every` or
    /// `script:FILE`.
    pub fn name(&self) -> String {
        match self {
            Nature::Adversarial => "adversarial".into(),
            Nature::Random => "random".into(),
            Nature::Every => "every".into(),
            Nature::Script(s) => format!("script:{}", s.file.display()),
        }
    }
}

/// Nature's side of runs of one plan (see the module doc). Errors end the
/// whole simulation: the plan and the task do not match, or a script says
/// something the model does not allow.
pub trait World {
    /// Starts a run: nature picks the true initial state. Describes it
    /// ("in TALL", "at 12.5°"). `None` when nature has no run left (a
    /// script is used up; `every` has covered every combination).
    fn begin(&mut self) -> Result<Option<String>, SimError>;
    /// The executor performs `action` at table node `node`.
    fn act(&mut self, node: u16, action: Action) -> Result<(), SimError>;
    /// The executor reads `sensor` at table node `node`.
    fn sense(&mut self, node: u16, sensor: Sensor) -> Result<Reading, SimError>;
    /// The run ended at `Done` (or hopeful) node `node`: `None` if the
    /// true state is in the goal the plan claims there, else why not.
    fn judge(&self, node: u16, outcome: &Outcome) -> Option<String>;
    /// The executor faulted (or the plan gave up) and asked for the safe
    /// state.
    fn safe(&mut self) {}
    /// Whether `every` covered every combination (false for other natures).
    fn exhausted(&self) -> bool {
        false
    }
    /// The current run's true part and calibration, for identification
    /// and calibration accuracy; unknown by default.
    fn truth(&self) -> Truth {
        Truth::default()
    }
}

/// The executor's rig during a simulation: every command goes to the world,
/// with the node it belongs to (natures look ahead in the plan).
struct Forward<'w, W: ?Sized> {
    world: &'w mut W,
    node: u16,
}

impl<W: World + ?Sized> Rig for Forward<'_, W> {
    type Error = SimError;
    fn act(&mut self, action: Action) -> Result<(), SimError> {
        self.world.act(self.node, action)
    }
    fn sense(&mut self, sensor: Sensor) -> Result<Reading, SimError> {
        self.world.sense(self.node, sensor)
    }
    fn safe_state(&mut self) -> Result<(), SimError> {
        self.world.safe();
        Ok(())
    }
}

/// Up to `trials` runs of the runtime's executor on `plan` against `world`.
pub fn simulate<W: World + ?Sized>(
    world: &mut W,
    plan: &Plan<'_>,
    nature: &Nature,
    trials: usize,
) -> Result<SimReport, SimError> {
    let mut report = SimReport::new(nature.name(), trials, plan.max_depth());
    let mut runs = 0;
    while runs < trials {
        let Some(start) = world.begin()? else { break };
        let mut exec = Execution::new(plan);
        let mut rig = Forward {
            world: &mut *world,
            node: plan.root(),
        };
        let result = loop {
            rig.node = exec.node();
            match exec.step(&mut rig) {
                Ok(Step::Finished(o)) => break Ok(o),
                Ok(_) => {}
                Err(e) => break Err(e),
            }
        };
        if let Ok(o) = &result {
            report.identified.count(plan, o, &world.truth());
        }
        let failure = match result {
            Ok(o) => match o.end {
                End::Certain => {
                    let why = world.judge(exec.node(), &o);
                    report.wrong_goal += usize::from(why.is_some());
                    why
                }
                End::Hopeful { .. } | End::GiveUp => {
                    if stochastic_end(&mut report, &*world, exec.node(), &o) {
                        report.record(runs, exec.steps(), &start, None);
                    } else {
                        report.record_unmet(exec.steps());
                    }
                    runs += 1;
                    continue;
                }
            },
            Err(Fault::Rig { error, .. }) => return Err(error),
            Err(f) => {
                report.faults += 1;
                Some(format!("fault {f}; the rig went to its safe state"))
            }
        };
        report.record(runs, exec.steps(), &start, failure);
        runs += 1;
    }
    report.finish(runs, world.exhausted());
    Ok(report)
}

/// Counts a run that ended at a hopeful or give-up leaf; whether it is a
/// success (a hopeful end whose claimed goal truly held).
fn stochastic_end<W: World + ?Sized>(
    report: &mut SimReport,
    world: &W,
    node: u16,
    o: &Outcome,
) -> bool {
    match o.end {
        End::Hopeful { .. } => {
            let right = world.judge(node, o).is_none();
            report.hopeful += 1;
            report.hopeful_right += usize::from(right);
            right
        }
        End::GiveUp => {
            report.gave_up += 1;
            false
        }
        End::Certain => false,
    }
}

/// The `every` nature's odometer: the choices of the current run, each with
/// how many there were. Runs replay the recorded choices and extend them
/// with first choices; [`Choices::advance`] then moves to the next
/// combination, as counting does, so every combination comes exactly once.
#[derive(Clone, Debug, Default)]
pub struct Choices {
    path: Vec<(usize, usize)>,
    at: usize,
    done: bool,
}

impl Choices {
    /// Starts a run; `false` once every combination has been run.
    pub fn begin(&mut self) -> bool {
        self.at = 0;
        !self.done
    }

    /// Picks one of `count` options (`count >= 1`).
    pub fn pick(&mut self, count: usize) -> usize {
        let k = match self.path.get(self.at) {
            Some(&(k, n)) if n == count => k,
            _ => {
                self.path.truncate(self.at);
                self.path.push((0, count));
                0
            }
        };
        self.at += 1;
        k
    }

    /// After a run: the next combination, or done.
    pub fn advance(&mut self) {
        self.path.truncate(self.at);
        while let Some((k, n)) = self.path.pop() {
            if k + 1 < n {
                self.path.push((k + 1, n));
                return;
            }
        }
        self.done = true;
    }

    /// Whether the run just made was the last combination.
    pub fn at_last(&self) -> bool {
        self.done || self.path.iter().take(self.at).all(|(k, n)| k + 1 == *n)
    }
}

/// A physics or host rig's failure, as text (debug-printed as the text
/// itself).
pub struct RigFailure(pub String);

impl std::fmt::Debug for RigFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

impl RigError for RigFailure {}

#[cfg(test)]
mod tests {
    use super::Choices;

    /// Runs with two choices of 2 then 3 options (and a third of 1 only
    /// after option 1 of the first): every combination once, in order.
    #[test]
    fn every_combination_comes_once() {
        let mut c = Choices::default();
        let (mut seen, mut lasts) = (Vec::new(), Vec::new());
        while c.begin() {
            let a = c.pick(2);
            let b = c.pick(3);
            let run = if a == 1 { (a, b, c.pick(1)) } else { (a, b, 0) };
            seen.push(run);
            lasts.push(c.at_last());
            c.advance();
        }
        assert_eq!(seen.len(), 6);
        // Only the last run knows it is the last.
        assert_eq!(lasts, [false, false, false, false, false, true]);
        let mut sorted = seen.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 6);
    }
}
