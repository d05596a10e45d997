//! One of two rigs, chosen when the plan is known: a controller wired to
//! both a tray and a gripper runs whichever the plan's domain needs.

use crate::code::{Code, RigError};
use crate::exec::Rig;
use crate::table::{Action, Reading, Sensor};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Either<A, B> {
    Left(A),
    Right(B),
}

impl<A: RigError, B: RigError> RigError for Either<A, B> {
    fn code(&self) -> Code {
        match self {
            Either::Left(e) => e.code(),
            Either::Right(e) => e.code(),
        }
    }
}

impl<A: Rig, B: Rig> Rig for Either<A, B> {
    type Error = Either<A::Error, B::Error>;

    fn act(&mut self, action: Action) -> Result<(), Self::Error> {
        match self {
            Either::Left(r) => r.act(action).map_err(Either::Left),
            Either::Right(r) => r.act(action).map_err(Either::Right),
        }
    }

    fn sense(&mut self, sensor: Sensor) -> Result<Reading, Self::Error> {
        match self {
            Either::Left(r) => r.sense(sensor).map_err(Either::Left),
            Either::Right(r) => r.sense(sensor).map_err(Either::Right),
        }
    }

    fn safe_state(&mut self) -> Result<(), Self::Error> {
        match self {
            Either::Left(r) => r.safe_state().map_err(Either::Left),
            Either::Right(r) => r.safe_state().map_err(Either::Right),
        }
    }
}
