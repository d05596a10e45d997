//! Async rigs (feature `async`), after embedded-hal-async: the same sans-IO
//! core as [`crate::exec`], with each command awaited. Any executor works
//! (embassy's, or a `block_on` on the host).

use crate::code::RigError;
use crate::exec::{after_safe_state, Command, End, Execution, Fault, Outcome, Step};
use crate::table::{Action, Plan, Reading, Sensor};

/// A rig whose actions and readings complete asynchronously.
#[allow(async_fn_in_trait)]
pub trait AsyncRig {
    type Error: RigError;
    /// Performs an action; completes once the world is at rest.
    async fn act(&mut self, action: Action) -> Result<(), Self::Error>;
    /// Reads a sensor's raw value.
    async fn sense(&mut self, sensor: Sensor) -> Result<Reading, Self::Error>;
    /// Brings the hardware to a safe state; awaited once after any fault,
    /// and once after a give-up.
    async fn safe_state(&mut self) -> Result<(), Self::Error>;
}

/// [`Execution::step`] for an async rig (a give-up sends the rig safe
/// once, as there).
pub async fn step<R: AsyncRig>(
    exec: &mut Execution<'_, '_>,
    rig: &mut R,
) -> Result<Step, Fault<R::Error>> {
    let was_finished = exec.is_finished();
    let result = match exec.command() {
        Err(Fault::Halted) => return Err(Fault::Halted),
        Err(f) => Err(f),
        Ok(Command::Finished(o)) if was_finished || !matches!(o.end, End::GiveUp) => {
            return Ok(Step::Finished(o))
        }
        Ok(Command::Finished(o)) => {
            return match rig.safe_state().await {
                Ok(()) => Ok(Step::Finished(o)),
                Err(e) => Err(exec.unsafe_give_up(e)),
            }
        }
        Ok(Command::Act { node, action }) => match rig.act(action).await {
            Ok(()) => exec.acted().map(|()| Step::Acted { node, action }),
            Err(e) => Err(exec.failed(e)),
        },
        Ok(Command::Sense { node, sensor }) => match rig.sense(sensor).await {
            Ok(reading) => exec.sensed(reading).map(|()| Step::Sensed {
                node,
                sensor,
                reading,
            }),
            Err(e) => Err(exec.failed(e)),
        },
    };
    match result {
        Ok(step) => Ok(step),
        Err(f) => Err(after_safe_state(f, rig.safe_state().await)),
    }
}

/// Runs a plan to its end on an async rig.
pub async fn run<R: AsyncRig>(plan: &Plan<'_>, rig: &mut R) -> Result<Outcome, Fault<R::Error>> {
    let mut exec = Execution::new(plan);
    loop {
        if let Step::Finished(o) = step(&mut exec, rig).await? {
            return Ok(o);
        }
    }
}
