//! `gwn validate --physics` for a squeeze task with several parts: the
//! single-part agreement cases ([`crate::squeeze::validate`]) on a part
//! drawn at random for each case, then the plan on the physics rig with
//! the true part drawn for each run. A run succeeds when its goal names
//! the true part and, for the kinds that orient, the part ends within
//! [`PLAN_TOLERANCE_DEG`] of the orientation the plan promises it;
//! identification failures are named apart in the failures.

use super::SeveralTask;
use crate::report::{Accuracy, Identified, Settings, Tally, Truth, Validation};
use crate::squeeze::check::goal_orientations;
use crate::squeeze::mechanics::wrap;
use crate::squeeze::validate::{one_case, setup, PhysicsRig, PLAN_TOLERANCE_DEG, TOLERANCE_DEG};
use crate::squeeze::SqueezeDomain;
use crate::task::Task;
use gwn_planner::search::Options;
use gwn_runtime::{Execution, Node, Plan, Step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn validate(
    t: &SeveralTask,
    s: &Settings,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Validation {
    let start = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut tally = Tally::default();
    let domains: Vec<SqueezeDomain<'_>> = t
        .singles
        .iter()
        .map(|x| SqueezeDomain::with_sensing(x, false))
        .collect();
    while tally.done < s.cases {
        let p = rng.random_range(0..t.singles.len());
        one_case(&t.singles[p], &domains[p], &mut rng, &mut tally);
        tally.progress(s, progress);
    }
    let (success, failures, identification) = plans(t, s, &mut rng, progress);
    let mut v = tally.validation(s, (TOLERANCE_DEG, 0.0), (success, failures), start);
    v.identification = identification;
    v
}

/// Runs the task's plan on the physics rig, a part drawn for each run.
fn plans(
    t: &SeveralTask,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> (Option<f64>, Vec<String>, Option<Accuracy>) {
    let Ok(c) = t.compile(&Options::default(), &mut |_| {}) else {
        return (None, vec!["the plan could not be compiled".into()], None);
    };
    let Some(bytes) = c.table else {
        return (None, Vec::new(), None);
    };
    let Ok(plan) = Plan::parse(&bytes) else {
        return (None, vec!["the compiled table does not load".into()], None);
    };
    let mut identified = Identified::default();
    let goals: Vec<Vec<Option<f64>>> = t
        .singles
        .iter()
        .map(|x| goal_orientations(x, &plan))
        .collect();
    let mut ok = 0;
    let mut failures = Vec::new();
    for trial in 0..s.plan_trials {
        let p = rng.random_range(0..t.singles.len());
        let single = &t.singles[p];
        let theta0 = rng.random_range(0.0..std::f64::consts::TAU);
        let mut rig = PhysicsRig {
            setup: setup(&single.part, 0.0),
            task: single,
            rng: &mut *rng,
            theta: theta0,
            separation: None,
            // Several parts are planned for an exact wrist.
            noise: 0.0,
        };
        let mut exec = Execution::new(&plan);
        let outcome = loop {
            match exec.step(&mut rig) {
                Ok(Step::Finished(o)) => break Ok(o),
                Ok(_) => {}
                Err(e) => break Err(e),
            }
        };
        if let Ok(o) = &outcome {
            let name = t.shapes[p].name.as_str();
            let truth = Truth {
                part: (0..plan.part_count()).find(|q| plan.part_name(*q) == Some(name)),
                calibration: None,
            };
            identified.count(&plan, o, &truth);
        }
        let why = match outcome {
            Err(f) => Some(format!("fault {f:?}")),
            Ok(_) => judge(t, &plan, &goals[p], p, exec.node(), rig.theta),
        };
        match why {
            None => ok += 1,
            Some(w) if failures.len() < 10 => failures.push(format!(
                "trial {trial} from {:.2}°: {w}",
                theta0.to_degrees()
            )),
            Some(_) => {}
        }
        if (trial + 1) % (s.plan_trials / 5).max(1) == 0 {
            progress("plan runs", trial + 1, s.plan_trials);
        }
    }
    (
        Some(ok as f64 / s.plan_trials.max(1) as f64),
        failures,
        identified.identification,
    )
}

/// Why a run of part `p` that ended at `node` with the part at `theta`
/// failed: a goal naming another part (or none, for an identification),
/// or, for the kinds that orient, the part away from the goal's promise.
fn judge(
    t: &SeveralTask,
    plan: &Plan<'_>,
    goals: &[Option<f64>],
    p: usize,
    node: u16,
    theta: f64,
) -> Option<String> {
    let named = match plan.node(node) {
        Some(Node::Done { goal }) => plan
            .goal_info(goal)
            .and_then(|g| g.part)
            .and_then(|q| plan.part_name(q)),
        _ => None,
    };
    let name = &t.shapes[p].name;
    let period = t.singles[p].period;
    match named {
        Some(n) if n != name => return Some(format!("part \"{name}\" identified as \"{n}\"")),
        None if !t.kind.oriented() => {
            return Some(format!(
                "part \"{name}\" ended at a goal that names no part"
            ))
        }
        _ if !t.kind.oriented() => return None,
        _ => {}
    }
    match goals.get(usize::from(node)).copied().flatten() {
        Some(g) => {
            let off = wrap(theta - g, period);
            let off = off.min(period - off).to_degrees();
            (off > PLAN_TOLERANCE_DEG).then(|| {
                format!(
                    "part \"{name}\" ended {off:.2}° from the promised {:.2}°",
                    g.to_degrees()
                )
            })
        }
        None => Some(format!(
            "part \"{name}\" ended at a goal the verifier cannot place"
        )),
    }
}
