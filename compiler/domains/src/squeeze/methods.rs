//! Which of the squeeze planners plans a task, and the rule that a table is
//! kept only once [`super::check::verify`] passes it: a plan that fails is
//! set aside (its problems kept for the summary) and the next method that
//! applies is tried, ending with a plan that ignores the sensor.
//!
//! The methods, in the order they are first tried: Goldberg's interval
//! method without sensing ([`SqueezeDomain::by_intervals`]); with sensing,
//! the exact search while it is small and then the bounded construction
//! ([`super::sensing`]), or the shorter of the two with friction.
//!
//! The stochastic objectives (`--objective expected`, `within:K`,
//! `chance:P`) plan by the expectimax on the game instead
//! ([`gwn_planner::compile::run_chance`]), without friction only (see
//! [`super::odds`]); `worst` plans keep their methods and tables, and gain
//! their figures under the task's probabilities where the domain has them.

use super::domain::SqueezeDomain;
use super::domain::SEARCH_WORK;
use super::{check, grasps, sensing, SqueezeTask, EXACT_NODES, REGISTRATION};
use gwn_planner::compile::{self, CompileError, Compiled, Found, Rejected};
use gwn_planner::encode::EncodeError;
use gwn_planner::objective::Objective;
use gwn_planner::search::{Options, Stats};
use gwn_planner::stochastic::{self, Value};
use gwn_planner::Chance;
use gwn_runtime::Plan;
use std::time::Instant;

/// `gwn plan` for a squeeze task: the first method's plan if it passes the
/// check, else the first fallback's that does; with none, the first plan
/// unchecked and every rejection (the CLI then refuses to write it).
pub fn compile(
    t: &SqueezeTask,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    if options.objective != Objective::Worst {
        return by_chance(t, options, progress);
    }
    let mut c = worst(t, options, progress)?;
    c.summary.notes.extend(wrist_cost(t, &c));
    Ok(c)
}

/// Without friction or sensing, what the wrist's error costs: the steps
/// of the interval method with an exact wrist beside the plan's.
fn wrist_cost(t: &SqueezeTask, c: &Compiled) -> Option<String> {
    let e = t.contact.angle_error;
    let steps = c.summary.worst_case_steps?;
    if e == 0.0 || t.friction > 0.0 || t.sensor.is_some() {
        return None;
    }
    let exact = SqueezeTask {
        contact: t.contact.exact_wrist(),
        ..t.clone()
    };
    let d = SqueezeDomain::with_sensing(&exact, false);
    let ps = d.points.as_ref()?;
    let ideal = super::interval::Intervals::new(ps, super::interval::Relax::Exact)?
        .steps()
        .ok()? as u32;
    let cost = steps.checked_sub(ideal).filter(|c| *c > 0)?;
    Some(format!(
        "the wrist's error of ±{:.3}° costs {cost} squeeze{} against an exact wrist ({ideal})",
        e.to_degrees(),
        if cost == 1 { "" } else { "s" }
    ))
}

/// The plan for the worst case.
fn worst(
    t: &SqueezeTask,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let start = Instant::now();
    let domain = SqueezeDomain::with_sensing(t, options.sensing);
    let mut rejected = Vec::new();
    let first = match first_choice(t, &domain, options, progress, start) {
        Ok(mut first) => {
            if passes(t, &mut first, &mut rejected) {
                return Ok(first);
            }
            Ok(first)
        }
        // A strategy the table cannot hold as the model has it (a goal the
        // model leaves in more than one orientation): another method may.
        Err(CompileError::Encode(e @ EncodeError::Format(_))) => {
            rejected.push(Rejected {
                method: "first choice",
                problems: vec![e.to_string()],
            });
            Err(CompileError::Encode(e))
        }
        Err(e) => return Err(e),
    };
    fallback(t, &domain, options, progress, start, first, rejected)
}

/// A plan for a stochastic objective: the expectimax over weighted
/// beliefs, on a domain that offers every distinct squeeze result; refused
/// (exit 1) where the probabilities are not computed (friction).
fn by_chance(
    t: &SqueezeTask,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let domain = SqueezeDomain::for_chance(t, options.sensing);
    if let Some(why) = domain.chance_refusal() {
        return Err(CompileError::Encode(EncodeError::Format(format!(
            "--objective {} needs outcome probabilities: {why}",
            options.objective
        ))));
    }
    let c = crate::task::plan_chance(&REGISTRATION, &domain, &t.name, 1, options, progress)?;
    let mut c = held(t, c)?;
    let mut rejected = Vec::new();
    passes(t, &mut c, &mut rejected);
    Ok(with_rejected(c, rejected))
}

/// A worst-case plan's figures under the task's probabilities (the
/// default ones where it gives none); `None` where the domain has none.
fn figures<'t>(
    domain: &SqueezeDomain<'t>,
    found: &Found<SqueezeDomain<'t>>,
) -> Result<Option<Value>, CompileError> {
    let Some(strategy) = found.strategy.as_ref() else {
        return Ok(None);
    };
    if domain.chance_refusal().is_some() {
        return Ok(None);
    }
    stochastic::evaluate(domain, strategy, domain.task.release)
        .map(Some)
        .map_err(|e| EncodeError::Format(format!("internal: the plan's figures: {e}")).into())
}

/// Puts `figures` in `c`'s summary.
fn state_figures(c: &mut Compiled, domain: &SqueezeDomain<'_>, figures: Option<Value>) {
    let Some(v) = figures else { return };
    let s = &mut c.summary;
    s.expected_steps = Some(v.steps);
    s.success_probability = Some(v.success);
    s.entropy_bits = Some(domain.prior().entropy_bits());
    s.probability_defaults = domain.defaults();
}

/// Tries the methods the first choice did not use; the first plan that
/// passes wins, else the first plan comes back with `checked: false`.
fn fallback(
    t: &SqueezeTask,
    domain: &SqueezeDomain<'_>,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
    start: Instant,
    first: Result<Compiled, CompileError>,
    mut rejected: Vec<Rejected>,
) -> Result<Compiled, CompileError> {
    let tried = |r: &[Rejected], m: &str| r.iter().any(|x| x.method == m);
    if domain.sensing() && !tried(&rejected, "bounded") {
        if let Some(found) = bounded(domain) {
            let c = finish(t, domain, found, start);
            if let Some(c) = accept(t, c, "bounded", &mut rejected)? {
                return Ok(with_rejected(c, rejected));
            }
        }
    }
    if domain.sensing() {
        // Without the sensor: the sensorless plans, sound on their own.
        let blind = SqueezeDomain::with_sensing(t, false);
        let c = first_choice(t, &blind, options, progress, start).map(|mut c| {
            c.summary.method = sensorless_name(c.summary.method);
            c
        });
        if let Some(c) = accept(t, c, "sensorless", &mut rejected)? {
            return Ok(with_rejected(c, rejected));
        }
    }
    // Nothing passed: the first plan, unchecked, for the CLI to refuse (or
    // the error that stopped it).
    let mut first = first?;
    first.summary.rejected = rejected;
    Ok(first)
}

/// A fallback's plan if it passes; its failure to encode as the model has
/// it (see [`compile`]) is a rejection like a failed check.
fn accept(
    t: &SqueezeTask,
    c: Result<Compiled, CompileError>,
    method: &'static str,
    rejected: &mut Vec<Rejected>,
) -> Result<Option<Compiled>, CompileError> {
    match c {
        Ok(mut c) => Ok((c.table.is_some() && passes(t, &mut c, rejected)).then_some(c)),
        Err(CompileError::Encode(e @ EncodeError::Format(_))) => {
            rejected.push(Rejected {
                method,
                problems: vec![e.to_string()],
            });
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

fn sensorless_name(method: &'static str) -> &'static str {
    match method {
        "intervals" => "intervals (sensorless)",
        "search" => "search (sensorless)",
        _ => "sensorless",
    }
}

fn with_rejected(mut c: Compiled, rejected: Vec<Rejected>) -> Compiled {
    c.summary.rejected = rejected;
    c
}

/// Whether `c`'s table passes [`check::verify`] (marking it checked); a
/// plan without a table (no winning strategy) passes as it is. A failed
/// plan's problems go to `rejected`.
fn passes(t: &SqueezeTask, c: &mut Compiled, rejected: &mut Vec<Rejected>) -> bool {
    let Some(table) = &c.table else {
        return true;
    };
    let problems = match Plan::parse(table) {
        Ok(plan) => check::verify(t, &plan).0.problems,
        Err(e) => vec![format!("the table does not load: {e}")],
    };
    if problems.is_empty() {
        c.summary.checked = true;
        return true;
    }
    rejected.push(Rejected {
        method: c.summary.method,
        problems,
    });
    false
}

fn bounded<'t>(domain: &SqueezeDomain<'t>) -> Option<Found<SqueezeDomain<'t>>> {
    sensing::plan(domain).map(|(strategy, stats)| Found {
        strategy: Some(strategy),
        stats,
        reason: None,
        method: "bounded",
        proven_shortest: false,
        lower_bound: None,
    })
}

/// Encodes `found` and adds the gripper section.
fn finish<'t>(
    t: &SqueezeTask,
    domain: &SqueezeDomain<'t>,
    found: Found<SqueezeDomain<'t>>,
    start: Instant,
) -> Result<Compiled, CompileError> {
    let v = figures(domain, &found)?;
    let mut c = compile::finish(
        domain,
        REGISTRATION.kind,
        REGISTRATION.name,
        &t.name,
        1,
        found,
        start,
    )?;
    state_figures(&mut c, domain, v);
    held(t, c)
}

fn held(t: &SqueezeTask, mut c: Compiled) -> Result<Compiled, CompileError> {
    if let Some(table) = c.table.take() {
        let held = grasps::gripper_section(t, &table)?;
        c.replace_table(held)?;
    }
    Ok(c)
}

/// The plan the methods' order gives, before any check.
fn first_choice(
    t: &SqueezeTask,
    domain: &SqueezeDomain<'_>,
    options: &Options,
    progress: &mut dyn FnMut(&Stats),
    start: Instant,
) -> Result<Compiled, CompileError> {
    let found = domain.by_intervals().or_else(|| {
        // With sensing: the exact search when it is small, else the
        // bounded construction. With friction each node of the search
        // squeezes at three angles per class of critical angles, too
        // many on a large hull to try the search first.
        if domain.sensing() && !domain.classes_are_few() {
            return bounded(domain);
        }
        let small = Options {
            max_nodes: EXACT_NODES,
            ..*options
        };
        // With friction and sensing the search is a heuristic (below), so
        // it gets a bounded amount of work; a node past it has no moves,
        // and what it found is weighed against the construction as always.
        let friction_sensing = t.friction > 0.0 && domain.sensing();
        domain.limit_work(friction_sensing.then_some(SEARCH_WORK));
        let searched = gwn_planner::search::solve(domain, &small);
        domain.limit_work(None);
        match searched {
            // With friction the search is not exact either: the
            // construction on arcs may be shorter.
            Ok(s) if s.worst_case().is_some() && t.friction > 0.0 && domain.sensing() => {
                let searched = s.worst_case();
                bounded(domain).filter(|b| b.strategy.as_ref().map(|x| x.worst_case()) < searched)
            }
            Ok(s) if s.worst_case().is_some() => None,
            // The friction search widens cocked arcs to a grid, so its
            // "no plan" proves nothing: the construction on arcs may
            // still find one.
            Ok(_) if domain.sensing() && t.friction > 0.0 => bounded(domain),
            Ok(_) => None,
            Err(_) if domain.sensing() => bounded(domain),
            Err(_) => None,
        }
    });
    match found {
        Some(found) => finish(t, domain, found, start),
        // The search; with probabilities, the same search (the objective
        // is worst) and the plan's figures.
        None if domain.chance_refusal().is_none() => held(
            t,
            crate::task::plan_chance(&REGISTRATION, domain, &t.name, 1, options, progress)?,
        ),
        None => held(
            t,
            crate::task::plan(&REGISTRATION, domain, &t.name, 1, options, progress)?,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::geometry::Vec2;
    use crate::part::Part;
    use crate::source::TaskError;
    use crate::squeeze::{mechanics, SensorSpec};

    fn task(points: &[(f64, f64)], sensor: Option<SensorSpec>) -> SqueezeTask {
        let points = points.iter().map(|(x, y)| Vec2::new(*x, *y)).collect();
        let part = Part::new(points, None, None, |m| TaskError {
            file: "test".into(),
            line: 0,
            column: 0,
            message: m,
        })
        .unwrap();
        SqueezeTask {
            name: "test".into(),
            period: mechanics::period(part.symmetry),
            part,
            friction: 0.0,
            sensor,
            prior: Default::default(),
            release: false,
            contact: crate::squeeze::mechanics::Contact::default(),
        }
    }

    /// A table that fails the check is set aside with its problems, and
    /// the next method's plan, which passes, takes its place.
    #[test]
    fn a_plan_that_fails_the_check_gives_way_to_another_method() {
        let sensor = SensorSpec {
            tolerance_mm: 1.0,
            bins: 4,
            variable: false,
            counts_per_mm: 1000.0,
        };
        let quad = [(24.1, 21.2), (-23.6, 26.0), (-25.7, -5.7), (0.9, -29.6)];
        let t = task(&quad, Some(sensor));
        let other = task(&[(0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0)], None);
        let options = Options::default();
        // The rectangle's plan, offered for the quadrilateral.
        let mut wrong = compile(&other, &options, &mut |_| {}).unwrap();
        assert!(wrong.summary.checked);
        wrong.summary.checked = false;
        let mut rejected = Vec::new();
        assert!(!passes(&t, &mut wrong, &mut rejected));
        assert_eq!(rejected.len(), 1);
        assert!(!rejected[0].problems.is_empty());
        let domain = SqueezeDomain::new(&t);
        let start = Instant::now();
        let c = fallback(
            &t,
            &domain,
            &options,
            &mut |_| {},
            start,
            Ok(wrong),
            rejected,
        )
        .unwrap();
        assert!(c.summary.checked);
        assert_eq!(c.summary.rejected.len(), 1);
        let plan = Plan::parse(c.table.as_deref().unwrap()).unwrap();
        assert!(check::verify(&t, &plan).0.ok);
        assert_ne!(c.summary.method, "intervals");
    }

    /// When no method's plan passes, the first comes back unchecked with
    /// every rejection, for `gwn plan` to refuse.
    #[test]
    fn with_no_sound_plan_the_first_comes_back_unchecked() {
        let tri = task(&[(0.0, 0.0), (30.0, 0.0), (5.0, 22.0)], None);
        let other = task(&[(0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0)], None);
        let options = Options::default();
        let mut wrong = compile(&other, &options, &mut |_| {}).unwrap();
        wrong.summary.checked = false;
        let id = wrong.summary.plan_id.clone();
        let mut rejected = Vec::new();
        assert!(!passes(&tri, &mut wrong, &mut rejected));
        // Sensorless: no other method to try.
        let domain = SqueezeDomain::new(&tri);
        let c = fallback(
            &tri,
            &domain,
            &options,
            &mut |_| {},
            Instant::now(),
            Ok(wrong),
            rejected,
        )
        .unwrap();
        assert!(!c.summary.checked);
        assert_eq!(c.summary.rejected.len(), 1);
        assert_eq!(c.summary.plan_id, id);
    }

    /// With friction and sensing the search's work is counted, not timed:
    /// a small bound stops it (every node past it has no moves), the same
    /// way every time, and the plan is then the construction's, verified.
    #[test]
    fn the_friction_search_stops_at_its_work_bound() {
        let sensor = SensorSpec {
            tolerance_mm: 0.5,
            bins: 8,
            variable: false,
            counts_per_mm: 1000.0,
        };
        let hexagon = [
            (30.0, 0.0),
            (14.0, 22.0),
            (-16.0, 25.0),
            (-31.0, 1.0),
            (-12.0, -24.0),
            (17.0, -23.0),
        ];
        let t = SqueezeTask {
            friction: 0.1,
            ..task(&hexagon, Some(sensor))
        };
        let d = SqueezeDomain::new(&t);
        let small = Options {
            max_nodes: EXACT_NODES,
            ..Options::default()
        };
        let runs: Vec<_> = (0..2)
            .map(|_| {
                d.limit_work(Some(100));
                let s = gwn_planner::search::solve(&d, &small);
                (d.limit_work(None), s.ok().and_then(|s| s.worst_case()))
            })
            .collect();
        assert!(runs[0].0, "a bound of 100 units ran out");
        assert_eq!(runs[0], runs[1]);
        assert!(!d.limit_work(None), "unbounded work never runs out");
        let c = compile(&t, &Options::default(), &mut |_| {}).unwrap();
        assert!(c.summary.checked);
    }
}
