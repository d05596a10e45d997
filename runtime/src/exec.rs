//! The executor: walks a validated [`Plan`] against a rig.
//!
//! Its core is sans-IO: [`Execution::command`] says what to do next (act,
//! sense, or nothing: the run is over) and [`Execution::acted`] /
//! [`Execution::sensed`] take the result, so firmware can drive the rig
//! however suits it (blocking, from an event loop, or async). [`Rig`] with
//! [`Execution::step`] and [`run`] is the blocking wrapper; the `async`
//! feature adds [`crate::asynch`].
//!
//! Each `Act` and each `Sense` is one step, as in the planner's cost. Plans
//! from [`Plan::parse`] only link forward, so a run ends within
//! `node_count` steps; the executor also enforces the header's `max_depth`.
//! The core only reports faults; the wrappers send the rig to its safe
//! state before a fault returns, and so must any other driver. A
//! stochastic plan may also end at a hopeful leaf (finished, the goal
//! holding with a probability) or a give-up leaf (finished, the goal out
//! of reach): see [`End`]. A give-up is a finished run, not a fault, but
//! the rig goes to its safe state after it as after a fault.

use crate::code::{Code, RigError};
use crate::table::{Action, Node, Plan, Reading, Sensor};
use core::fmt;

/// The hardware (or a simulation of it) that a plan drives, blocking.
pub trait Rig {
    type Error: RigError;
    /// Performs an action and returns once the world is at rest.
    fn act(&mut self, action: Action) -> Result<(), Self::Error>;
    /// Reads a sensor's raw value.
    fn sense(&mut self, sensor: Sensor) -> Result<Reading, Self::Error>;
    /// Brings the hardware to a safe state; called once after any fault,
    /// and once after a give-up.
    fn safe_state(&mut self) -> Result<(), Self::Error>;
}

/// A finished run: the goal claimed, the steps it took, and how sure the
/// end is. After a give-up `goal` is `u16::MAX` (no goal is claimed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub goal: u16,
    pub steps: u32,
    pub end: End,
}

impl Outcome {
    /// A run ended at a `Done` node.
    pub fn certain(goal: u16, steps: u32) -> Self {
        Outcome {
            goal,
            steps,
            end: End::Certain,
        }
    }
}

/// The kind of leaf a run ended at.
/// Exhaustive on purpose: the workspace matches it without `_` arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// A `Done` node: the goal holds, as the planner proved.
    Certain,
    /// A `Hopeful` leaf: the goal holds with `probability` (from the
    /// plan's promise section).
    Hopeful { probability: f64 },
    /// A `GiveUp` leaf: the goal is out of reach; the rig goes safe.
    GiveUp,
}

/// Why a run stopped short of a goal. [`Fault::code`] gives its stable
/// fault code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault<E> {
    /// The sensor gave a reading the plan's model says cannot occur here.
    UnexpectedReading {
        node: u16,
        sensor: u16,
        reading: Reading,
    },
    /// The rig failed while acting or sensing at `node`.
    Rig { node: u16, error: E },
    /// The run needed more steps than the plan's stated depth.
    DepthExceeded { node: u16, steps: u32 },
    /// A record could not be read; impossible for plans from `Plan::parse`.
    Corrupt { node: u16 },
    /// The run was stepped again after a fault.
    Halted,
    /// Stopped from outside ([`Execution::abort`]: a watchdog, an E-stop).
    Aborted { node: u16 },
    /// A fault with code `cause`, and then the safe state failed with `error`.
    Unsafe { node: u16, cause: Code, error: E },
    /// A result was given that the executor had not asked for.
    Misused { node: u16 },
}

impl<E: RigError> Fault<E> {
    pub fn code(&self) -> Code {
        match self {
            Fault::UnexpectedReading { .. } => Code::UnexpectedReading,
            Fault::Rig { error, .. } => error.code(),
            Fault::DepthExceeded { .. } => Code::DepthExceeded,
            Fault::Corrupt { .. } => Code::Corrupt,
            Fault::Halted => Code::Halted,
            Fault::Aborted { .. } => Code::Aborted,
            Fault::Unsafe { .. } => Code::Unsafe,
            Fault::Misused { .. } => Code::Misused,
        }
    }
}

impl<E> Fault<E> {
    /// The node the run stopped at, if it was running.
    pub fn node(&self) -> Option<u16> {
        match *self {
            Fault::UnexpectedReading { node, .. }
            | Fault::Rig { node, .. }
            | Fault::DepthExceeded { node, .. }
            | Fault::Corrupt { node }
            | Fault::Aborted { node }
            | Fault::Unsafe { node, .. }
            | Fault::Misused { node } => Some(node),
            Fault::Halted => None,
        }
    }
}

impl<E: RigError + fmt::Debug> fmt::Display for Fault<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.code())?;
        match self {
            Fault::UnexpectedReading {
                node,
                sensor,
                reading,
            } => write!(f, " at node {node}: sensor {sensor} read {reading}"),
            Fault::Rig { node, error } => write!(f, " at node {node}: {error:?}"),
            Fault::DepthExceeded { node, steps } => {
                write!(f, " at node {node} after {steps} steps")
            }
            Fault::Unsafe { node, cause, error } => {
                write!(
                    f,
                    " at node {node}: {cause}, then the safe state failed: {error:?}"
                )
            }
            Fault::Corrupt { node } | Fault::Aborted { node } | Fault::Misused { node } => {
                write!(f, " at node {node}")
            }
            Fault::Halted => Ok(()),
        }
    }
}

impl<E: RigError + fmt::Debug> core::error::Error for Fault<E> {}

/// What the rig must do next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Perform `action`, then report with [`Execution::acted`].
    Act { node: u16, action: Action },
    /// Read `sensor`, then report with [`Execution::sensed`].
    Sense { node: u16, sensor: Sensor },
    /// The run is over (the outcome says how). After a give-up the
    /// driver brings the rig to its safe state, as after a fault.
    Finished(Outcome),
}

/// What one call to [`Execution::step`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    Acted {
        node: u16,
        action: Action,
    },
    Sensed {
        node: u16,
        sensor: Sensor,
        reading: Reading,
    },
    Finished(Outcome),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    /// Ready to decode the current node.
    Ready,
    /// An action is under way; the run goes on at `next`.
    Acting {
        next: u16,
    },
    /// A reading is awaited from sensor record `index`.
    Sensing {
        index: u16,
        sensor: Sensor,
        first_edge: u16,
    },
    Finished(Outcome),
    Faulted,
}

/// A run in progress, advanced one command at a time.
#[derive(Clone, Copy, Debug)]
pub struct Execution<'p, 'a> {
    plan: &'p Plan<'a>,
    node: u16,
    steps: u32,
    state: State,
}

impl<'p, 'a> Execution<'p, 'a> {
    pub fn new(plan: &'p Plan<'a>) -> Self {
        Execution {
            plan,
            node: plan.root(),
            steps: 0,
            state: State::Ready,
        }
    }

    /// The node the next (or pending) command belongs to.
    pub fn node(&self) -> u16 {
        self.node
    }

    pub fn steps(&self) -> u32 {
        self.steps
    }

    fn fault<E>(&mut self, f: Fault<E>) -> Fault<E> {
        self.state = State::Faulted;
        f
    }

    /// What to do next. A pending command is returned again until its
    /// result is given; after `Finished` the same outcome is returned, after
    /// a fault [`Fault::Halted`].
    pub fn command<E>(&mut self) -> Result<Command, Fault<E>> {
        let node = self.node;
        match self.state {
            State::Ready => {}
            State::Finished(o) => return Ok(Command::Finished(o)),
            State::Faulted => return Err(Fault::Halted),
            State::Acting { .. } | State::Sensing { .. } => return self.pending(),
        }
        let Some(record) = self.plan.node(node) else {
            return Err(self.fault(Fault::Corrupt { node }));
        };
        let end = match record {
            Node::Done { goal } => Some((goal, End::Certain)),
            Node::Hopeful { goal, leaf } => match self.plan.leaf_probability(leaf) {
                Some(probability) => Some((goal, End::Hopeful { probability })),
                None => return Err(self.fault(Fault::Corrupt { node })),
            },
            Node::GiveUp => Some((u16::MAX, End::GiveUp)),
            Node::Act { .. } | Node::Sense { .. } => None,
        };
        if let Some((goal, end)) = end {
            let o = Outcome {
                goal,
                steps: self.steps,
                end,
            };
            self.state = State::Finished(o);
            return Ok(Command::Finished(o));
        }
        if self.steps >= self.plan.max_depth() {
            let steps = self.steps;
            return Err(self.fault(Fault::DepthExceeded { node, steps }));
        }
        match record {
            Node::Act { action, next } => match self.plan.action(action) {
                Some(action) => {
                    self.state = State::Acting { next };
                    Ok(Command::Act { node, action })
                }
                None => Err(self.fault(Fault::Corrupt { node })),
            },
            Node::Sense { sensor, first_edge } => match self.plan.sensor(sensor) {
                Some(s) => {
                    self.state = State::Sensing {
                        index: sensor,
                        sensor: s,
                        first_edge,
                    };
                    Ok(Command::Sense { node, sensor: s })
                }
                None => Err(self.fault(Fault::Corrupt { node })),
            },
            Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp => {
                Err(self.fault(Fault::Corrupt { node }))
            }
        }
    }

    /// Whether the run is over: the next command is `Finished` again.
    pub fn is_finished(&self) -> bool {
        matches!(self.state, State::Finished(_))
    }

    /// The rig's safe state after a give-up failed: the run ends as the
    /// rig's fault at the give-up node.
    pub(crate) fn unsafe_give_up<E>(&mut self, error: E) -> Fault<E> {
        let node = self.node;
        self.fault(Fault::Rig { node, error })
    }

    /// The pending command, again.
    fn pending<E>(&mut self) -> Result<Command, Fault<E>> {
        let node = self.node;
        match self.state {
            State::Acting { .. } => match self.plan.node(node) {
                Some(Node::Act { action, .. }) => match self.plan.action(action) {
                    Some(action) => Ok(Command::Act { node, action }),
                    None => Err(self.fault(Fault::Corrupt { node })),
                },
                _ => Err(self.fault(Fault::Corrupt { node })),
            },
            State::Sensing { sensor, .. } => Ok(Command::Sense { node, sensor }),
            _ => Err(self.fault(Fault::Misused { node })),
        }
    }

    /// The pending `Act` command's action is done.
    pub fn acted<E>(&mut self) -> Result<(), Fault<E>> {
        let State::Acting { next } = self.state else {
            let node = self.node;
            return Err(self.fault(Fault::Misused { node }));
        };
        self.steps += 1;
        self.node = next;
        self.state = State::Ready;
        Ok(())
    }

    /// The pending `Sense` command read `reading`.
    pub fn sensed<E>(&mut self, reading: Reading) -> Result<(), Fault<E>> {
        let node = self.node;
        let State::Sensing {
            index,
            sensor,
            first_edge,
        } = self.state
        else {
            return Err(self.fault(Fault::Misused { node }));
        };
        self.steps += 1;
        let child = self
            .plan
            .branch(sensor, reading)
            .and_then(|b| self.plan.child(first_edge, b));
        match child {
            Some(c) => {
                self.node = c;
                self.state = State::Ready;
                Ok(())
            }
            None => Err(self.fault(Fault::UnexpectedReading {
                node,
                sensor: index,
                reading,
            })),
        }
    }

    /// The rig could not carry out the pending command: the run ends. The
    /// caller brings the rig to its safe state.
    pub fn failed<E>(&mut self, error: E) -> Fault<E> {
        let node = self.node;
        self.fault(Fault::Rig { node, error })
    }

    /// Stops the run from outside (a watchdog, an emergency stop). The
    /// caller brings the rig to its safe state; [`Execution::abort_safely`]
    /// does both on a blocking rig.
    pub fn abort<E>(&mut self) -> Fault<E> {
        let node = self.node;
        self.fault(Fault::Aborted { node })
    }

    /// Executes the current node on a blocking rig. After `Finished` it
    /// keeps returning the same outcome; after a fault it returns
    /// [`Fault::Halted`]. Any fault sends the rig to its safe state first,
    /// and so does reaching a give-up leaf (once; if the safe state fails
    /// there, the run ends in [`Fault::Rig`] at that node).
    pub fn step<R: Rig>(&mut self, rig: &mut R) -> Result<Step, Fault<R::Error>> {
        let was_finished = self.is_finished();
        let result = match self.command() {
            Err(Fault::Halted) => return Err(Fault::Halted),
            Err(f) => Err(f),
            Ok(Command::Finished(o)) if was_finished || !matches!(o.end, End::GiveUp) => {
                return Ok(Step::Finished(o))
            }
            Ok(Command::Finished(o)) => {
                return match rig.safe_state() {
                    Ok(()) => Ok(Step::Finished(o)),
                    Err(e) => Err(self.unsafe_give_up(e)),
                }
            }
            Ok(Command::Act { node, action }) => match rig.act(action) {
                Ok(()) => self.acted().map(|()| Step::Acted { node, action }),
                Err(e) => Err(self.failed(e)),
            },
            Ok(Command::Sense { node, sensor }) => match rig.sense(sensor) {
                Ok(reading) => self.sensed(reading).map(|()| Step::Sensed {
                    node,
                    sensor,
                    reading,
                }),
                Err(e) => Err(self.failed(e)),
            },
        };
        result.map_err(|f| safe(rig, f))
    }

    /// [`Execution::abort`], then the rig's safe state.
    pub fn abort_safely<R: Rig>(&mut self, rig: &mut R) -> Fault<R::Error> {
        let f = self.abort();
        safe(rig, f)
    }
}

/// Brings `rig` to its safe state after `fault`.
fn safe<R: Rig>(rig: &mut R, fault: Fault<R::Error>) -> Fault<R::Error> {
    after_safe_state(fault, rig.safe_state())
}

/// `fault` once the safe state was tried: unchanged if it held, else
/// [`Fault::Unsafe`].
pub(crate) fn after_safe_state<E: RigError>(fault: Fault<E>, safe: Result<(), E>) -> Fault<E> {
    match safe {
        Ok(()) => fault,
        Err(error) => Fault::Unsafe {
            node: fault.node().unwrap_or(0),
            cause: fault.code(),
            error,
        },
    }
}

/// Runs a plan to its end on a blocking rig.
pub fn run<R: Rig>(plan: &Plan<'_>, rig: &mut R) -> Result<Outcome, Fault<R::Error>> {
    let mut exec = Execution::new(plan);
    loop {
        if let Step::Finished(o) = exec.step(rig)? {
            return Ok(o);
        }
    }
}
