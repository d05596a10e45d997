//! `gwn plan` for a squeeze task with several parts: the search on the
//! model ([`super::game`]), the greedy plan past [`EXACT_NODES`]
//! ([`super::greedy`]), the gripper and identity sections, and the table
//! kept only once [`check::verify`] passes it.

use super::game::{identities, SeveralDomain};
use super::model::GoalSet;
use super::{check, greedy, SeveralTask};
use crate::squeeze::REGISTRATION;
use gwn_planner::compile::{self, CompileError, Compiled, Found, Rejected};
use gwn_planner::encode::{regoal_identified, EncodeError};
use gwn_planner::objective::Objective;
use gwn_planner::search::{Options, SearchError, Stats};
use gwn_runtime::gripper::config;
use gwn_runtime::{Action, Plan};
use std::time::Instant;

/// The exact search runs to this many nodes before the greedy plan
/// ([`greedy`]) takes over.
pub const EXACT_NODES: usize = 500_000;

fn format_error(m: String) -> CompileError {
    CompileError::Encode(EncodeError::Format(m))
}

/// No winning strategy, for `why` (exit 2).
fn refused(t: &SeveralTask, why: String, start: Instant) -> Result<Compiled, CompileError> {
    let d = SeveralDomain::new(t, false).map_err(format_error)?;
    let found: Found<SeveralDomain<'_>> = Found {
        strategy: None,
        stats: Stats::default(),
        reason: Some(why),
        method: "search",
        proven_shortest: true,
        lower_bound: None,
    };
    compile::finish(
        &d,
        REGISTRATION.kind,
        REGISTRATION.name,
        &t.name,
        1,
        found,
        start,
    )
}

/// `gwn plan` for a several-part task: the search on the model, the goals
/// renumbered in the order the table reaches them, the gripper section,
/// and the table kept only once [`check::verify`] passes it.
pub fn compile(
    t: &SeveralTask,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let start = Instant::now();
    if options.objective != Objective::Worst {
        return Err(format_error(format!(
            "--objective {}: a squeeze task with several parts is planned for the worst case only",
            options.objective
        )));
    }
    if t.kind != super::GoalKind::Orientation {
        if let Some(why) = &t.confusable {
            return refused(t, why.clone(), start);
        }
    }
    let d = SeveralDomain::new(t, options.sensing).map_err(format_error)?;
    if t.kind != super::GoalKind::Orientation {
        if let Some(why) = d.model.inseparable(t) {
            return refused(t, why, start);
        }
    }
    let goals = d.model.goals.len();
    let small = Options {
        max_nodes: options.max_nodes.min(EXACT_NODES),
        ..*options
    };
    let mut c = match crate::task::plan(&REGISTRATION, &d, &t.name, goals, &small, progress) {
        Err(CompileError::Search(SearchError::TooLarge { .. }))
            if options.max_nodes > EXACT_NODES =>
        {
            // Neither a plan nor a proof that none exists: a limit (exit 4).
            let (strategy, stats) = greedy::plan(&d).ok_or_else(|| {
                CompileError::Search(SearchError::Limit {
                    what: format!(
                        "the exact search passed {EXACT_NODES} belief nodes without a plan, and the greedy plan got stuck (a set of states no move shrinks); no plan was found and none was proven impossible"
                    ),
                })
            })?;
            let found = Found {
                strategy: Some(strategy),
                stats,
                reason: None,
                method: "greedy",
                proven_shortest: false,
                lower_bound: None,
            };
            compile::finish(
                &d,
                REGISTRATION.kind,
                REGISTRATION.name,
                &t.name,
                goals,
                found,
                start,
            )?
        }
        c => c?,
    };
    c.summary.parts = t.part_names();
    c.summary.notes = notes(t, &d);
    if let Some(table) = c.table.take() {
        let held = gripper_section(t, &d.model.goals, &table)?;
        c.replace_table(held)?;
        let plan = Plan::parse(c.table.as_deref().unwrap_or_default())
            .map_err(|e| format_error(format!("the table does not load: {e}")))?;
        let problems = check::verify(t, &plan).0.problems;
        if problems.is_empty() {
            c.summary.checked = true;
        } else {
            c.summary.rejected.push(Rejected {
                method: c.summary.method,
                problems,
            });
        }
    }
    Ok(c)
}

/// `table` with the gripper section: the encoder's calibration, the
/// wrist's range, and each goal's grasp (0 for an identification goal,
/// whose orientation is not known).
fn gripper_section(
    t: &SeveralTask,
    goals: &[GoalSet],
    table: &[u8],
) -> Result<Vec<u8>, CompileError> {
    let plan =
        Plan::parse(table).map_err(|e| format_error(format!("the table does not load: {e}")))?;
    let grasps: Vec<f32> = goals
        .iter()
        .map(|g| (g.grasp as f32).min(std::f32::consts::PI.next_down()))
        .collect();
    let angles: Vec<f64> = (0..plan.action_count())
        .filter_map(|i| match plan.action(i) {
            Some(Action::Squeeze { angle }) => Some(f64::from(angle).to_degrees()),
            _ => None,
        })
        .collect();
    let lo = angles.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let wrist = if angles.is_empty() {
        (0.0, 0.0)
    } else {
        (lo, hi)
    };
    let counts = t
        .sensor
        .as_ref()
        .map_or(crate::squeeze::DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm);
    let mut rig = vec![0u8; config::HEAD_BYTES + 4 * grasps.len()];
    config::write(
        counts as f32,
        (wrist.0 as f32, wrist.1 as f32),
        &grasps,
        &mut rig,
    )
    .ok_or_else(|| {
        format_error(format!(
            "{} grasps do not fit the gripper section",
            grasps.len()
        ))
    })?;
    let ids = identities(t, goals);
    Ok(regoal_identified(
        table,
        |_, g| g,
        grasps.len(),
        &rig,
        Some(&ids),
    )?)
}

/// What `gwn plan` says about the model: its size, and with tolerances
/// which outlines it planned for and verify follows.
fn notes(t: &SeveralTask, d: &SeveralDomain<'_>) -> Vec<String> {
    let mut out = vec![format!(
        "{} parts, {} (part, stable orientation) states, {} classes of squeeze angle; goal kind {}",
        t.identities.len(),
        d.model.states.len(),
        d.model.actions.len(),
        t.kind.name()
    )];
    if t.shapes.len() > t.identities.len() {
        out.push(format!(
            "planned for {} outlines (each part's drawing and its tolerance sample: every vertex moved by the tolerance towards and away from the centre of mass, one at a time); verify also follows {} held-out outlines drawn within the tolerance",
            t.shapes.len(),
            t.held_out.len()
        ));
    }
    out
}
