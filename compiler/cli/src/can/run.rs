//! `gwn run --can IFACE PLAN`: a squeeze plan on a real SocketCAN
//! interface, driven by the runtime's `GripperRig` over socketcan's
//! `embedded_can` implementation, a log line per step.

use super::{node, open, CONTROLLER_NODE, GRIPPER_NODE};
use crate::io::{json, note, outln, parse, Failure, Input};
use gwn_firmware::text;
use gwn_runtime::clock::HostClock;
use gwn_runtime::gripper::{Calibration, GripperRig, Timing};
use gwn_runtime::{table, Code, DomainKind, End, Execution, Fault, Step};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The SocketCAN interface (vcan0, can0).
    #[arg(long, value_name = "IFACE")]
    can: String,
    /// A squeeze plan.
    plan: PathBuf,
    /// The gripper's node id (1 to 127).
    #[arg(long, default_value_t = GRIPPER_NODE)]
    node: u8,
    /// This controller's node id, for its heartbeat.
    #[arg(long, default_value_t = CONTROLLER_NODE)]
    controller: u8,
    /// The gripper's encoder calibration: a plan made for another is
    /// refused.
    #[arg(long, default_value_t = 1000.0)]
    counts_per_mm: f32,
    /// The widest the jaws open (mm): readings beyond are out of range.
    #[arg(long, default_value_t = 200.0)]
    max_width_mm: f32,
    /// Milliseconds to wait for an answer, before each retry.
    #[arg(long, default_value_t = Timing::default().answer_ms)]
    answer_ms: u32,
    /// Milliseconds a motion may take once accepted.
    #[arg(long, default_value_t = Timing::default().motion_ms)]
    motion_ms: u32,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

#[derive(Serialize, Default)]
struct Named {
    code: u8,
    name: &'static str,
}

/// The `--json` report of `gwn run --can`. Field names are a contract.
#[derive(Serialize, Default)]
struct CanReport {
    plan_id: Option<String>,
    /// The code the plan was refused with, before anything moved.
    refused: Option<Named>,
    /// The goal reached (or hoped for), if one was.
    goal: Option<u16>,
    /// How the run ended: `certain`, `hopeful` or `gave-up` (null after a
    /// refusal or a fault).
    end: Option<&'static str>,
    /// A hopeful end's probability that the goal holds.
    probability: Option<f64>,
    steps: u32,
    /// How the part is held at the goal: the jaws' angle in its frame.
    grasp_deg: Option<f64>,
    /// The part the goal names (plans that tell parts apart).
    part: Option<String>,
    /// The encoder offset range the goal names (mm), for plans that
    /// calibrate it.
    offset_mm: Option<[f32; 2]>,
    fault: Option<Named>,
    /// The node the fault stopped the run at.
    fault_node: Option<u16>,
    /// After a fault, whether the gripper confirmed its safe state.
    safe_state: Option<bool>,
    seconds: f64,
}

/// Fills `report` from a run that ended with `o`.
fn ended(report: &mut CanReport, plan: &gwn_runtime::Plan<'_>, o: &gwn_runtime::Outcome) {
    (report.end, report.probability) = match o.end {
        End::Certain => (Some("certain"), None),
        End::Hopeful { probability } => (Some("hopeful"), Some(probability)),
        End::GiveUp => (Some("gave-up"), None),
    };
    report.goal = (!matches!(o.end, End::GiveUp)).then_some(o.goal);
    report.steps = o.steps;
    report.grasp_deg = text::grasp(plan, o.goal).map(|g| f64::from(g).to_degrees());
    let info = plan.goal_info(o.goal).unwrap_or_default();
    report.part = info
        .part
        .and_then(|p| plan.part_name(p))
        .map(str::to_string);
    report.offset_mm = match info.calibration {
        Some(table::Calibration::Offset { lo_mm, hi_mm }) => Some([lo_mm, hi_mm]),
        Some(table::Calibration::Beam { .. }) | None => None,
    };
}

fn named(c: Code) -> Named {
    Named {
        code: c.number(),
        name: c.name(),
    }
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let start = Instant::now();
    let bytes = crate::image::read_plan(input, &a.plan)?.bytes;
    let plan = parse(&a.plan, &bytes)?;
    let gripper = node(a.node, "--node")?;
    let controller = node(a.controller, "--controller")?;
    let calibration = Calibration {
        counts_per_mm: a.counts_per_mm,
        max_width_mm: a.max_width_mm,
        wrist_min_deg: 0.0,
        wrist_max_deg: 180.0,
    };
    let mut report = CanReport {
        plan_id: Some(format!("{:08x}", plan.id())),
        ..CanReport::default()
    };
    let refusal = if plan.domain() != DomainKind::Squeeze {
        Err(Code::WrongDomain)
    } else {
        calibration.check(plan.rig_config())
    };
    if let Err(code) = refusal {
        report.refused = Some(named(code));
        return finish(&a, report, start);
    }
    let socket = open(&a.can)?;
    let timing = Timing {
        answer_ms: a.answer_ms,
        motion_ms: a.motion_ms,
        ..Timing::default()
    };
    let clock = HostClock::start();
    let mut rig = GripperRig::new(socket, clock, gripper, controller, calibration, timing);
    note!(
        "gwn run: plan {:08x} on {} to gripper node {}",
        plan.id(),
        a.can,
        gripper.id()
    );
    let mut exec = Execution::new(&plan);
    loop {
        let at = exec.node();
        let mut line = String::new();
        match exec.step(&mut rig) {
            Ok(step) => {
                let _ = text::step(&mut line, 0, exec.steps(), at, &step);
                if let Step::Finished(o) = step {
                    let _ = text::held(&mut line, &plan, o.goal);
                    note!("gwn run: {line}");
                    ended(&mut report, &plan, &o);
                    break;
                }
                note!("gwn run: {line}");
            }
            Err(f) => {
                let _ = text::fault(&mut line, 0, at, &f);
                note!("gwn run: {line}; {f:?}");
                let (code, safe) = match f {
                    Fault::Unsafe { cause, .. } => (cause, false),
                    f => (f.code(), true),
                };
                report.fault = Some(named(code));
                report.fault_node = f.node();
                report.safe_state = Some(safe);
                report.steps = exec.steps();
                break;
            }
        }
    }
    finish(&a, report, start)
}

fn finish(a: &Args, mut report: CanReport, start: Instant) -> Result<(), Failure> {
    report.seconds = start.elapsed().as_secs_f64();
    if a.json {
        json(&report)?;
    } else if let Some(r) = &report.refused {
        outln!("refused {}: {} ({})", a.plan.display(), r.name, r.code)?;
    } else if let Some(f) = &report.fault {
        outln!(
            "fault {} ({}) at node {} after {} steps; safe state {}",
            f.name,
            f.code,
            report.fault_node.unwrap_or(0),
            report.steps,
            if report.safe_state == Some(true) {
                "confirmed"
            } else {
                "not confirmed"
            }
        )?;
    } else if report.end == Some("gave-up") {
        // The rig went to its safe state, as after a fault.
        outln!(
            "gave up in {} steps; the gripper is in its safe state",
            report.steps
        )?;
    } else {
        let hopes = report
            .probability
            .map(|p| format!("hopes (p {p:.4}) "))
            .unwrap_or_default();
        outln!(
            "{hopes}goal {} in {} steps{}",
            report.goal.unwrap_or(0),
            report.steps,
            report
                .grasp_deg
                .map(|g| format!(", held with the jaws at {g:.2}° in the part's frame"))
                .unwrap_or_default()
        )?;
    }
    match (&report.refused, &report.fault) {
        (None, None) => Ok(()),
        (Some(r), _) => Err(Failure::failed(format!("the plan was refused: {}", r.name))),
        (_, Some(f)) => Err(Failure::failed(format!("the run failed: {}", f.name))),
    }
}
