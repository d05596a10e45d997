//! The runtime executor with hand-driven rigs.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use gwn_runtime::table::{self, Node, Parts, Sections};
#[cfg(feature = "hopeful")]
use gwn_runtime::End;
use gwn_runtime::{
    run, Action, Code, Command, DomainKind, Either, Execution, Fault, Outcome, Plan, Rig, RigError,
    Sensor, Step,
};

/// Replays fixed readings and records what it was asked to do.
#[derive(Default)]
struct Replay {
    readings: Vec<i32>,
    fail_on_act: bool,
    fail_safe: bool,
    log: Vec<String>,
    safe: usize,
}

impl Rig for Replay {
    type Error = &'static str;
    fn act(&mut self, action: Action) -> Result<(), Self::Error> {
        self.log.push(format!("{action:?}"));
        if self.fail_on_act {
            Err("servo stalled")
        } else {
            Ok(())
        }
    }
    fn sense(&mut self, sensor: Sensor) -> Result<i32, Self::Error> {
        self.log.push(format!("{sensor:?}"));
        Ok(self.readings.remove(0))
    }
    fn safe_state(&mut self) -> Result<(), Self::Error> {
        self.safe += 1;
        if self.fail_safe {
            Err("brake stuck")
        } else {
            Ok(())
        }
    }
}

#[test]
fn short_tall_both_readings() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    // BEAM reads 0: TALL, so ROTATE.
    let mut rig = Replay {
        readings: vec![0],
        ..Default::default()
    };
    assert_eq!(run(&plan, &mut rig), Ok(Outcome::certain(0, 2)));
    assert_eq!(
        rig.log,
        ["Finite { index: 0, readings: 2 }", "Finite { index: 0 }"]
    );
    // BEAM reads 1: SHORT already.
    let mut rig = Replay {
        readings: vec![1],
        ..Default::default()
    };
    assert_eq!(run(&plan, &mut rig), Ok(Outcome::certain(0, 1)));
    assert_eq!(rig.safe, 0);
}

#[test]
fn step_by_step() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay {
        readings: vec![0],
        ..Default::default()
    };
    let mut exec = Execution::new(&plan);
    assert_eq!(exec.node(), 0);
    assert!(matches!(
        exec.step(&mut rig),
        Ok(Step::Sensed {
            node: 0,
            reading: 0,
            ..
        })
    ));
    assert!(matches!(exec.step(&mut rig), Ok(Step::Acted { .. })));
    let done = Step::Finished(Outcome::certain(0, 2));
    assert_eq!(exec.step(&mut rig), Ok(done));
    assert_eq!(exec.step(&mut rig), Ok(done));
    assert_eq!(exec.steps(), 2);
}

#[test]
fn unexpected_reading_faults_and_goes_safe() {
    let bytes = common::shipped("cam-dial.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    for bad in [2, -1, 1000] {
        let mut rig = Replay {
            readings: vec![bad],
            ..Default::default()
        };
        let fault = run(&plan, &mut rig).unwrap_err();
        assert!(
            matches!(fault, Fault::UnexpectedReading { reading, .. } if reading == bad),
            "{fault:?}"
        );
        assert_eq!(rig.safe, 1);
    }
}

#[test]
fn missing_branch_is_an_unexpected_reading() {
    // Sense with only branch 0; reading 1 has no branch.
    let nodes: Vec<u8> = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::Done { goal: 0 },
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let edges: Vec<u8> = [1u16, table::NO_BRANCH]
        .iter()
        .flat_map(|e| e.to_le_bytes())
        .collect();
    let parts = Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: Sections {
            actions: &[],
            sensors: &Sensor::Finite {
                index: 0,
                readings: 2,
            }
            .encode(),
            nodes: &nodes,
            edges: &edges,
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    let out = common::write(&parts);
    let plan = Plan::parse(&out).unwrap();
    let mut rig = Replay {
        readings: vec![1],
        ..Default::default()
    };
    assert_eq!(
        run(&plan, &mut rig),
        Err(Fault::UnexpectedReading {
            node: 0,
            sensor: 0,
            reading: 1
        })
    );
    let mut rig = Replay {
        readings: vec![0],
        ..Default::default()
    };
    assert_eq!(run(&plan, &mut rig), Ok(Outcome::certain(0, 1)));
}

#[test]
fn rig_error_faults_and_goes_safe() {
    let bytes = common::shipped("cam-dial.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay {
        fail_on_act: true,
        ..Default::default()
    };
    let mut exec = Execution::new(&plan);
    assert_eq!(
        exec.step(&mut rig),
        Err(Fault::Rig {
            node: 0,
            error: "servo stalled"
        })
    );
    assert_eq!(rig.safe, 1);
    assert_eq!(exec.step(&mut rig), Err(Fault::Halted));
    assert_eq!(rig.safe, 1);
}

#[test]
fn depth_is_enforced() {
    // Two actions in a row but a stated depth of 1.
    let nodes: Vec<u8> = [
        Node::Act { action: 0, next: 1 },
        Node::Act { action: 0, next: 2 },
        Node::Done { goal: 0 },
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let parts = Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: Sections {
            actions: &Action::Finite { index: 0 }.encode(),
            sensors: &[],
            nodes: &nodes,
            edges: &[],
            data: &[],
            rig: &[],
            promise: &[],
            identity: &[],
        },
    };
    let out = common::write(&parts);
    let plan = Plan::parse(&out).unwrap();
    let mut rig = Replay::default();
    assert_eq!(
        run(&plan, &mut rig),
        Err(Fault::DepthExceeded { node: 1, steps: 1 })
    );
    assert_eq!(rig.safe, 1);
}

/// The sans-IO core: commands out, results in; a pending command is asked
/// again until its result comes; a result nobody asked for is refused.
#[test]
fn commands_and_results_drive_the_core() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut exec = Execution::new(&plan);
    let first = exec.command::<()>().unwrap();
    let Command::Sense { node: 0, sensor } = first else {
        panic!("{first:?}")
    };
    assert_eq!(exec.command::<()>(), Ok(first));
    exec.sensed::<()>(0).unwrap();
    let Ok(Command::Act { action, .. }) = exec.command::<()>() else {
        panic!("not an act")
    };
    assert_eq!(action, Action::Finite { index: 0 });
    exec.acted::<()>().unwrap();
    assert_eq!(
        exec.command::<()>(),
        Ok(Command::Finished(Outcome::certain(0, 2)))
    );
    assert!(matches!(sensor, Sensor::Finite { .. }));
    // Reporting a reading while nothing is pending is a misuse.
    let mut exec = Execution::new(&plan);
    assert_eq!(exec.acted::<()>(), Err(Fault::Misused { node: 0 }));
    assert_eq!(exec.command::<()>(), Err(Fault::Halted));
}

#[test]
fn abort_ends_the_run_in_the_safe_state() {
    let bytes = common::shipped("cam-dial.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay::default();
    let mut exec = Execution::new(&plan);
    exec.step(&mut rig).unwrap();
    let f = exec.abort_safely(&mut rig);
    assert_eq!(f, Fault::Aborted { node: 1 });
    assert_eq!(f.code(), Code::Aborted);
    assert_eq!(rig.safe, 1);
    assert_eq!(exec.step(&mut rig), Err(Fault::Halted));
}

#[test]
fn a_failing_safe_state_is_reported_with_the_fault_before_it() {
    let bytes = common::shipped("cam-dial.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay {
        fail_on_act: true,
        fail_safe: true,
        ..Default::default()
    };
    let f = run(&plan, &mut rig).unwrap_err();
    assert_eq!(
        f,
        Fault::Unsafe {
            node: 0,
            cause: Code::RigFailed,
            error: "brake stuck"
        }
    );
    assert_eq!(f.code(), Code::Unsafe);
}

/// A rig that times out says so, and the fault carries its code.
#[derive(Debug, PartialEq)]
struct Silent;

impl RigError for Silent {
    fn code(&self) -> Code {
        Code::Timeout
    }
}

struct Mute;

impl Rig for Mute {
    type Error = Silent;
    fn act(&mut self, _: Action) -> Result<(), Silent> {
        Err(Silent)
    }
    fn sense(&mut self, _: Sensor) -> Result<i32, Silent> {
        Err(Silent)
    }
    fn safe_state(&mut self) -> Result<(), Silent> {
        Ok(())
    }
}

#[test]
fn a_timeout_is_a_typed_fault() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let f = run(&plan, &mut Mute).unwrap_err();
    assert_eq!(f.code(), Code::Timeout);
    assert_eq!(f.to_string(), "timeout (49) at node 0: Silent");
}

/// A board with two rigs runs the one the plan needs; the other's faults
/// keep their codes.
#[test]
fn either_rig_runs_the_side_it_holds() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig: Either<Mute, Replay> = Either::Right(Replay {
        readings: vec![0],
        ..Default::default()
    });
    assert_eq!(run(&plan, &mut rig), Ok(Outcome::certain(0, 2)));
    let Either::Right(replay) = &rig else {
        unreachable!()
    };
    assert_eq!(replay.log.len(), 2);
    let mut rig: Either<Mute, Replay> = Either::Left(Mute);
    let f = run(&plan, &mut rig).unwrap_err();
    assert_eq!(f.code(), Code::Timeout);
    let mut rig: Either<Mute, Replay> = Either::Right(Replay {
        fail_on_act: true,
        readings: vec![0],
        ..Default::default()
    });
    assert_eq!(run(&plan, &mut rig).unwrap_err().code(), Code::RigFailed);
}

/// The async wrapper, on a rig whose every command yields once before it
/// completes.
struct Slow(Replay);

impl gwn_runtime::asynch::AsyncRig for Slow {
    type Error = &'static str;
    async fn act(&mut self, action: Action) -> Result<(), Self::Error> {
        embassy_futures::yield_now().await;
        self.0.act(action)
    }
    async fn sense(&mut self, sensor: Sensor) -> Result<i32, Self::Error> {
        embassy_futures::yield_now().await;
        self.0.sense(sensor)
    }
    async fn safe_state(&mut self) -> Result<(), Self::Error> {
        self.0.safe_state()
    }
}

#[test]
fn the_async_wrapper_runs_the_same_plan() {
    let bytes = common::shipped("short-tall.gwn");
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Slow(Replay {
        readings: vec![0],
        ..Default::default()
    });
    let o = embassy_futures::block_on(gwn_runtime::asynch::run(&plan, &mut rig));
    assert_eq!(o, Ok(Outcome::certain(0, 2)));
    assert_eq!(rig.0.log.len(), 2);
    let mut rig = Slow(Replay {
        readings: vec![7],
        ..Default::default()
    });
    let f = embassy_futures::block_on(gwn_runtime::asynch::run(&plan, &mut rig));
    assert!(matches!(
        f,
        Err(Fault::UnexpectedReading { reading: 7, .. })
    ));
    assert_eq!(rig.0.safe, 1);
}

/// A stochastic plan's hopeful leaf finishes like `Done`, with the leaf's
/// probability, and leaves the rig alone.
#[cfg(feature = "hopeful")]
#[test]
fn a_hopeful_leaf_finishes_with_its_probability() {
    let bytes = common::stochastic();
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay {
        readings: vec![0],
        ..Default::default()
    };
    let o = run(&plan, &mut rig).unwrap();
    assert_eq!(
        o,
        Outcome {
            goal: 0,
            steps: 1,
            end: End::Hopeful { probability: 0.95 }
        }
    );
    assert_eq!(rig.safe, 0);
}

/// A give-up is a finished run, not a fault, and the rig goes to its safe
/// state once, however often the finished run is stepped.
#[cfg(feature = "hopeful")]
#[test]
fn a_give_up_finishes_in_the_safe_state() {
    let bytes = common::stochastic();
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Replay {
        readings: vec![1],
        ..Default::default()
    };
    let gave_up = Outcome {
        goal: u16::MAX,
        steps: 1,
        end: End::GiveUp,
    };
    let mut exec = Execution::new(&plan);
    assert!(matches!(exec.step(&mut rig), Ok(Step::Sensed { .. })));
    assert_eq!(rig.safe, 0);
    assert_eq!(exec.step(&mut rig), Ok(Step::Finished(gave_up)));
    assert_eq!(rig.safe, 1);
    assert_eq!(exec.step(&mut rig), Ok(Step::Finished(gave_up)));
    assert_eq!(rig.safe, 1);
    // The sans-IO core only reports it; the driver sends the rig safe.
    let mut exec = Execution::new(&plan);
    exec.command::<()>().unwrap();
    exec.sensed::<()>(1).unwrap();
    assert_eq!(exec.command::<()>(), Ok(Command::Finished(gave_up)));
    // `run` too, and a safe state that fails is the rig's fault there.
    let mut rig = Replay {
        readings: vec![1],
        ..Default::default()
    };
    assert_eq!(run(&plan, &mut rig), Ok(gave_up));
    assert_eq!(rig.safe, 1);
    let mut rig = Replay {
        readings: vec![1],
        fail_safe: true,
        ..Default::default()
    };
    let mut exec = Execution::new(&plan);
    exec.step(&mut rig).unwrap();
    assert_eq!(
        exec.step(&mut rig),
        Err(Fault::Rig {
            node: 2,
            error: "brake stuck"
        })
    );
    assert_eq!(exec.step(&mut rig), Err(Fault::Halted));
}

#[cfg(feature = "hopeful")]
#[test]
fn the_async_wrapper_sends_a_give_up_safe() {
    let bytes = common::stochastic();
    let plan = Plan::parse(&bytes).unwrap();
    let mut rig = Slow(Replay {
        readings: vec![1],
        ..Default::default()
    });
    let o = embassy_futures::block_on(gwn_runtime::asynch::run(&plan, &mut rig)).unwrap();
    assert_eq!(o.end, End::GiveUp);
    assert_eq!(rig.0.safe, 1);
    let mut rig = Slow(Replay {
        readings: vec![0],
        ..Default::default()
    });
    let o = embassy_futures::block_on(gwn_runtime::asynch::run(&plan, &mut rig)).unwrap();
    assert_eq!(o.end, End::Hopeful { probability: 0.95 });
    assert_eq!(rig.0.safe, 0);
}
