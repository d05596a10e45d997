//! Nature for finite plans (see [`crate::simulate`]): one true state,
//! moved and read as nature chooses. Tray tasks are simulated the same way
//! over the model's poses.

use super::check::{self, Resolution};
use super::FiniteTask;
use crate::report::Reach;
use crate::simulate::{Choices, Nature, ScriptMove, SimError, Truth, World};
use crate::source::TaskError;
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, DomainKind, Outcome, Plan, Sensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::borrow::Cow;

/// Worst-case steps to go per (node, state); `FAIL` where nature can make
/// the run fail.
const FAIL: u32 = u32::MAX;

struct Adversary {
    to_go: Vec<std::collections::HashMap<usize, u32>>,
}

impl Adversary {
    fn new(t: &FiniteTask, r: &Resolution, plan: &Plan<'_>, reach: &Reach) -> Adversary {
        let n = reach.states.len();
        let mut to_go: Vec<std::collections::HashMap<usize, u32>> = vec![Default::default(); n];
        let get = |to_go: &Vec<std::collections::HashMap<usize, u32>>, i: usize, x: usize| {
            to_go[i].get(&x).copied().unwrap_or(FAIL)
        };
        for i in (0..n).rev() {
            for &x in &reach.states[i] {
                let v = match plan.node(i as u16) {
                    Some(gwn_runtime::Node::Done { goal }) => {
                        match t.goals.get(usize::from(goal)) {
                            Some(g) if g.contains(&x) => 0,
                            _ => FAIL,
                        }
                    }
                    Some(gwn_runtime::Node::Act { action, next }) => {
                        r.action(t, action).map_or(FAIL, |a| {
                            a.effect[x]
                                .iter()
                                .map(|y| get(&to_go, usize::from(next), *y))
                                .max()
                                .unwrap_or(FAIL)
                                .saturating_add(1)
                        })
                    }
                    Some(gwn_runtime::Node::Sense { sensor, first_edge }) => {
                        r.sensor(t, sensor).map_or(FAIL, |s| {
                            s.consistent[x]
                                .iter()
                                .map(|d| {
                                    plan.child(first_edge, *d as u8)
                                        .map_or(FAIL, |c| get(&to_go, usize::from(c), x))
                                })
                                .max()
                                .unwrap_or(FAIL)
                                .saturating_add(1)
                        })
                    }
                    // The run ends there as the plan chose, whatever holds.
                    Some(gwn_runtime::Node::Hopeful { .. } | gwn_runtime::Node::GiveUp) => 0,
                    None => FAIL,
                };
                to_go[i].insert(x, v);
            }
        }
        Adversary { to_go }
    }

    fn value(&self, node: Option<u16>, x: usize) -> u32 {
        node.and_then(|i| self.to_go.get(usize::from(i)))
            .and_then(|m| m.get(&x).copied())
            .unwrap_or(FAIL)
    }
}

/// Nature for a finite plan: one true state of the task.
pub struct FiniteWorld<'a> {
    task: Cow<'a, FiniteTask>,
    resolution: Resolution,
    plan: &'a Plan<'a>,
    nature: &'a Nature,
    adversary: Option<Adversary>,
    rng: ChaCha8Rng,
    choices: Choices,
    runs: usize,
    state: usize,
    /// Position in a script.
    cursor: usize,
    /// Per state, the part it is of, as the table's part list numbers
    /// them (empty: the task names no parts).
    parts: Vec<Option<u8>>,
    /// Per state, the range a calibrated quantity lies in there (empty:
    /// nothing is calibrated), and the run's true value, drawn uniformly
    /// in its start state's range.
    ranges: Vec<Option<[f64; 2]>>,
    calibration: Option<f64>,
}

impl<'a> FiniteWorld<'a> {
    /// Nature for `plan`, whose records `resolution` matches to `t`'s
    /// actions and sensors; `kind` is the plan's domain (finite or tray).
    pub fn new(
        t: Cow<'a, FiniteTask>,
        resolution: Resolution,
        kind: DomainKind,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        seed: u64,
    ) -> FiniteWorld<'a> {
        let adversary = matches!(nature, Nature::Adversarial).then(|| {
            let (_, reach) = check::check(&t, &resolution, plan, kind);
            Adversary::new(&t, &resolution, plan, &reach)
        });
        FiniteWorld {
            task: t,
            resolution,
            plan,
            nature,
            adversary,
            rng: ChaCha8Rng::seed_from_u64(seed),
            choices: Choices::default(),
            runs: 0,
            state: 0,
            cursor: 0,
            parts: Vec::new(),
            ranges: Vec::new(),
            calibration: None,
        }
    }

    /// The same world, each state with the range a calibrated quantity
    /// (a beam's distance from its wall, mm) lies in there.
    pub fn with_ranges(mut self, ranges: Vec<Option<[f64; 2]>>) -> FiniteWorld<'a> {
        self.ranges = ranges;
        self
    }

    /// The same world, each state of the part `parts` gives (as the
    /// table's part list numbers them), for [`World::truth`].
    pub fn with_parts(mut self, parts: Vec<Option<u8>>) -> FiniteWorld<'a> {
        self.parts = parts;
        self
    }

    /// The part the true state is of, where the task names parts.
    pub fn part(&self) -> Option<u8> {
        self.parts.get(self.state).copied().flatten()
    }

    /// The next scripted name of `kind`.
    fn scripted(&mut self, kind: ScriptMove, what: &str) -> Result<(usize, String), SimError> {
        let Nature::Script(s) = self.nature else {
            return Err(SimError::Mismatch("no script".into()));
        };
        let err = |line, message: String| {
            SimError::Script(TaskError {
                file: s.file.clone(),
                line,
                column: 1,
                message,
            })
        };
        let Some((line, k, name)) = s.moves.get(self.cursor) else {
            let last = s.moves.last().map_or(1, |m| m.0);
            return Err(err(
                last,
                format!("the script ends here, but the run needs {what}"),
            ));
        };
        if *k != kind {
            return Err(err(*line, format!("the run needs {what} here")));
        }
        self.cursor += 1;
        Ok((*line, name.clone()))
    }

    fn script_error(&self, line: usize, message: String) -> SimError {
        let file = match self.nature {
            Nature::Script(s) => s.file.clone(),
            _ => Default::default(),
        };
        SimError::Script(TaskError {
            file,
            line,
            column: 1,
            message,
        })
    }
}

/// Picks among `options` as `nature` does: a random nature draws the
/// `k`-th with probability `weight(k)` (the task's); `value` rates each for
/// the adversary (`adversarial`).
fn choose(
    rng: &mut ChaCha8Rng,
    choices: &mut Choices,
    nature: &Nature,
    adversarial: bool,
    options: &[usize],
    weight: impl Fn(usize) -> f64,
    value: impl Fn(usize) -> u32,
) -> usize {
    if matches!(nature, Nature::Every) {
        return options[choices.pick(options.len())];
    }
    if !adversarial {
        return options[draw(rng, options.len(), weight)];
    }
    let best = options.iter().map(|o| value(*o)).max().unwrap_or(0);
    let top: Vec<usize> = options
        .iter()
        .copied()
        .filter(|o| value(*o) == best)
        .collect();
    top[rng.random_range(0..top.len())]
}

/// An index below `n`, the `k`-th with probability `weight(k)` (weights
/// that add up to 1; the last takes what rounding leaves).
fn draw(rng: &mut ChaCha8Rng, n: usize, weight: impl Fn(usize) -> f64) -> usize {
    let mut u: f64 = rng.random();
    for k in 0..n.saturating_sub(1) {
        u -= weight(k);
        if u < 0.0 {
            return k;
        }
    }
    n.saturating_sub(1)
}

impl World for FiniteWorld<'_> {
    fn begin(&mut self) -> Result<Option<String>, SimError> {
        let first = self.runs == 0;
        self.runs += 1;
        self.state = match self.nature {
            Nature::Script(s) if !first => {
                // Moves left over: the script and the plan disagree.
                if let Some((line, kind, name)) = s.moves.get(self.cursor) {
                    return Err(self.script_error(
                        *line,
                        format!(
                            "the run ended after {} moves, but the script goes on with `{} {name}`, which the plan never asks for",
                            self.cursor,
                            kind.word()
                        ),
                    ));
                }
                return Ok(None);
            }
            Nature::Script(_) => {
                let (line, name) = self.scripted(ScriptMove::State, "`state NAME`")?;
                match self
                    .task
                    .states
                    .iter()
                    .position(|s| *s == name)
                    .filter(|x| self.task.initial.contains(x))
                {
                    Some(x) => x,
                    None => {
                        return Err(self.script_error(
                            line,
                            format!("\"{name}\" is not an initial state of the task"),
                        ))
                    }
                }
            }
            _ => {
                if matches!(self.nature, Nature::Every) {
                    if !first {
                        self.choices.advance();
                    }
                    if !self.choices.begin() {
                        return Ok(None);
                    }
                }
                let root = self.plan.root();
                let adv = &self.adversary;
                let t = &self.task;
                choose(
                    &mut self.rng,
                    &mut self.choices,
                    self.nature,
                    adv.is_some(),
                    &t.initial,
                    |k| t.odds.prior(k, t.initial.len()),
                    |x| adv.as_ref().map_or(0, |a| a.value(Some(root), x)),
                )
            }
        };
        self.calibration = self
            .ranges
            .get(self.state)
            .copied()
            .flatten()
            .map(|[lo, hi]| lo + self.rng.random::<f64>() * (hi - lo));
        Ok(Some(format!("in {}", self.task.states[self.state])))
    }

    fn act(&mut self, node: u16, action: Action) -> Result<(), SimError> {
        let (a, index, next) = match self.plan.node(node) {
            Some(gwn_runtime::Node::Act { action: i, next }) => (
                self.resolution.action(&self.task, i).cloned(),
                self.resolution
                    .actions
                    .get(usize::from(i))
                    .copied()
                    .flatten(),
                Some(next),
            ),
            _ => (None, None, None),
        };
        let a = a.ok_or_else(|| {
            SimError::Mismatch(format!(
                "{} is not an action of the task",
                crate::render::action_name(action)
            ))
        })?;
        let options = &a.effect[self.state];
        self.state = if matches!(self.nature, Nature::Script(_)) {
            let (line, name) = self.scripted(
                ScriptMove::Outcome,
                &format!("`outcome STATE` for {}", a.name),
            )?;
            let y = self.task.states.iter().position(|s| *s == name);
            match y.filter(|y| options.contains(y)) {
                Some(y) => y,
                None => {
                    let allowed = self.task.set_name(options.iter().copied());
                    return Err(self.script_error(
                        line,
                        format!(
                            "{} from {} can only end in {allowed}",
                            a.name, self.task.states[self.state]
                        ),
                    ));
                }
            }
        } else {
            let (adv, odds, x) = (&self.adversary, &self.task.odds, self.state);
            choose(
                &mut self.rng,
                &mut self.choices,
                self.nature,
                adv.is_some(),
                options,
                |k| odds.outcome(index.unwrap_or(0), x, k, options.len()),
                |y| adv.as_ref().map_or(0, |a| a.value(next, y)),
            )
        };
        Ok(())
    }

    fn sense(&mut self, node: u16, sensor: Sensor) -> Result<Reading, SimError> {
        let (s, index, first) = match self.plan.node(node) {
            Some(gwn_runtime::Node::Sense {
                sensor: i,
                first_edge,
            }) => (
                self.resolution.sensor(&self.task, i).cloned(),
                self.resolution
                    .sensors
                    .get(usize::from(i))
                    .copied()
                    .flatten(),
                Some(first_edge),
            ),
            _ => (None, None, None),
        };
        let s = s.ok_or_else(|| {
            SimError::Mismatch(format!(
                "{} is not a sensor of the task",
                crate::render::sensor_name(sensor)
            ))
        })?;
        let options = &s.consistent[self.state];
        let d = if matches!(self.nature, Nature::Script(_)) {
            let (line, name) =
                self.scripted(ScriptMove::Reading, &format!("`reading R` for {}", s.name))?;
            let d = s.readings.iter().position(|r| *r == name);
            match d.filter(|d| options.contains(d)) {
                Some(d) => d,
                None => {
                    let allowed: Vec<&str> =
                        options.iter().map(|d| s.readings[*d].as_str()).collect();
                    return Err(self.script_error(
                        line,
                        format!(
                            "{} in state {} can only read {}",
                            s.name,
                            self.task.states[self.state],
                            allowed.join(" or ")
                        ),
                    ));
                }
            }
        } else {
            let (plan, x, adv) = (self.plan, self.state, &self.adversary);
            let odds = &self.task.odds;
            choose(
                &mut self.rng,
                &mut self.choices,
                self.nature,
                adv.is_some(),
                options,
                |k| odds.reading(index.unwrap_or(0), x, k, options.len()),
                |d| match (adv, first) {
                    (Some(a), Some(f)) => {
                        plan.child(f, d as u8).map_or(FAIL, |c| a.value(Some(c), x))
                    }
                    _ => 0,
                },
            )
        };
        Ok(d as Reading)
    }

    fn judge(&self, _node: u16, o: &Outcome) -> Option<String> {
        match self.task.goals.get(usize::from(o.goal)) {
            Some(g) if g.contains(&self.state) => None,
            _ => Some(format!(
                "ended at goal {} in state {}",
                o.goal, self.task.states[self.state]
            )),
        }
    }

    fn exhausted(&self) -> bool {
        matches!(self.nature, Nature::Every) && self.choices.at_last()
    }

    fn truth(&self) -> Truth {
        Truth {
            part: self.part(),
            calibration: self.calibration,
        }
    }
}
