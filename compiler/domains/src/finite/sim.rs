//! The finite domain's simulated rig, for `gwn simulate`: one true state,
//! moved and read as nature chooses (see [`crate::simulate`]). Tray tasks
//! are simulated the same way over the model's poses.

use super::check::{self, Resolution};
use super::FiniteTask;
use crate::report::{Reach, Report};
use crate::simulate::{run_telling_node, Nature, ScriptMove, SimError};
use crate::source::TaskError;
use gwn_runtime::{Action, DomainKind, Fault, Plan, Rig, Sensor};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

struct FiniteRig<'a> {
    task: &'a FiniteTask,
    resolution: &'a Resolution,
    plan: &'a Plan<'a>,
    nature: &'a Nature,
    adversary: Option<&'a Adversary>,
    rng: &'a mut ChaCha8Rng,
    state: usize,
    node: u16,
    cursor: usize,
    safe: bool,
}

impl FiniteRig<'_> {
    /// Picks among `options`; `value` rates each for the adversary.
    fn choose(&mut self, options: &[usize], value: impl Fn(usize) -> u32) -> usize {
        let pick = match self.adversary {
            Some(_) => {
                let best = options.iter().map(|o| value(*o)).max().unwrap_or(0);
                let top: Vec<usize> = options
                    .iter()
                    .copied()
                    .filter(|o| value(*o) == best)
                    .collect();
                top[self.rng.random_range(0..top.len())]
            }
            None => options[self.rng.random_range(0..options.len())],
        };
        pick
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

impl Rig for FiniteRig<'_> {
    type Error = SimError;

    fn act(&mut self, action: Action) -> Result<(), SimError> {
        let a = match self.plan.node(self.node) {
            Some(gwn_runtime::Node::Act { action: i, .. }) => self.resolution.action(self.task, i),
            _ => None,
        }
        .ok_or_else(|| SimError::Mismatch(format!("{action:?} is not an action of the task")))?;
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
            let next = match self.plan.node(self.node) {
                Some(gwn_runtime::Node::Act { next, .. }) => Some(next),
                _ => None,
            };
            let adv = self.adversary;
            self.choose(options, |y| adv.map_or(0, |a| a.value(next, y)))
        };
        Ok(())
    }

    fn sense(&mut self, sensor: Sensor) -> Result<i32, SimError> {
        let s = match self.plan.node(self.node) {
            Some(gwn_runtime::Node::Sense { sensor: i, .. }) => {
                self.resolution.sensor(self.task, i)
            }
            _ => None,
        }
        .ok_or_else(|| SimError::Mismatch(format!("{sensor:?} is not a sensor of the task")))?;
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
            let first = match self.plan.node(self.node) {
                Some(gwn_runtime::Node::Sense { first_edge, .. }) => Some(first_edge),
                _ => None,
            };
            let (adv, plan, x) = (self.adversary, self.plan, self.state);
            self.choose(options, |d| match (adv, first) {
                (Some(a), Some(f)) => plan.child(f, d as u8).map_or(FAIL, |c| a.value(Some(c), x)),
                _ => 0,
            })
        };
        Ok(d as i32)
    }

    fn safe_state(&mut self) {
        self.safe = true;
    }
}

/// Runs `plan` against `t`, whose actions and sensors `resolution` matches
/// to the plan's records, with nature choosing as `nature` says.
pub fn simulate(
    t: &FiniteTask,
    resolution: &Resolution,
    kind: DomainKind,
    plan: &Plan<'_>,
    nature: &Nature,
    trials: usize,
    seed: u64,
) -> Result<Report, SimError> {
    let (_, reach) = check::check(t, resolution, plan, kind);
    let adversary =
        matches!(nature, Nature::Adversarial).then(|| Adversary::new(t, resolution, plan, &reach));
    let trials = if matches!(nature, Nature::Script(_)) {
        1
    } else {
        trials
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut report = Report::new(nature.name(), trials, plan.max_depth());
    for trial in 0..trials {
        let mut rig = FiniteRig {
            task: t,
            resolution,
            plan,
            nature,
            adversary: adversary.as_ref(),
            rng: &mut rng,
            state: 0,
            node: plan.root(),
            cursor: 0,
            safe: false,
        };
        rig.state = match nature {
            Nature::Script(_) => {
                let (line, name) = rig.scripted(ScriptMove::State, "`state NAME`")?;
                match t
                    .states
                    .iter()
                    .position(|s| *s == name)
                    .filter(|x| t.initial.contains(x))
                {
                    Some(x) => x,
                    None => {
                        return Err(rig.script_error(
                            line,
                            format!("\"{name}\" is not an initial state of the task"),
                        ))
                    }
                }
            }
            _ => {
                let adv = adversary.as_ref();
                rig.choose(&t.initial, |x| {
                    adv.map_or(0, |a| a.value(Some(plan.root()), x))
                })
            }
        };
        let start = rig.state;
        let (result, steps, _) = run_telling_node(plan, &mut rig, |r, n| r.node = n);
        let failure = match result {
            Ok(o) => match t.goals.get(usize::from(o.goal)) {
                Some(g) if g.contains(&rig.state) => None,
                _ => {
                    report.wrong_goal += 1;
                    Some(format!(
                        "ended at goal {} in state {}",
                        o.goal, t.states[rig.state]
                    ))
                }
            },
            Err(Fault::Rig { error, .. }) => return Err(error),
            Err(f) => {
                report.faults += 1;
                Some(format!(
                    "fault {f:?}; the rig went to its safe state: {}",
                    rig.safe
                ))
            }
        };
        report.record(trial, steps, &format!("in {}", t.states[start]), failure);
    }
    Ok(report)
}
