//! `gwn simulate`: the runtime's executor on a rig whose nature is the
//! task's model.

use crate::io::{json, outln, parse, Failure, Input};
use crate::nature::NatureArg;
use gwn_domains::simulate::SimError;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    task: PathBuf,
    /// adversarial (longest run, ties at random), random (drawn from the
    /// task's probabilities, uniform where it gives none; the report adds
    /// 95% intervals of the success rate and mean steps), every (every
    /// initial state and every choice of nature, each combination once, up
    /// to --trials runs), or script:FILE (lines `state NAME`, then `outcome
    /// NAME` / `reading NAME` per step).
    #[arg(long, default_value = "adversarial")]
    nature: String,
    /// Number of runs (a script runs once).
    #[arg(long, default_value_t = 100, value_parser = crate::io::count(100_000_000))]
    trials: usize,
    /// Seed of the random nature (the same seed, the same trials).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let nature = match NatureArg::parse(&a.nature) {
        // (emulate reports the empty name as a file it cannot read.)
        Some(NatureArg::Script(f)) if f.as_os_str().is_empty() => {
            return Err(Failure::input(
                "--nature script: names no file; give script:FILE".into(),
            ))
        }
        Some(n) => n.nature(input)?,
        None => {
            return Err(Failure::input(format!(
                "--nature {}: expected adversarial, random, every or script:FILE",
                a.nature
            )))
        }
    };
    let bytes = crate::image::read_plan(input, &a.plan)?.bytes;
    let p = parse(&a.plan, &bytes)?;
    let t = input.task_of(&a.plan, &p, &a.task)?;
    let r = t
        .simulate(&p, &nature, a.trials, a.seed)
        .map_err(|e| match e {
            SimError::Mismatch(m) => Failure::input(format!(
                "{} does not match {}: {m}",
                a.plan.display(),
                a.task.display()
            )),
            e => e.into(),
        })?;
    if a.json {
        json(&r)?;
    } else {
        outln!(
            "{} nature: {}/{} runs reached their goal; steps: max {}, mean {:.2} (plan depth {}); {} faults, {} wrong goals",
            r.nature, r.successes, r.trials, r.max_steps, r.mean_steps, r.stated_depth, r.faults, r.wrong_goal
        )?;
        let intervals = (r.success_interval, r.mean_steps_interval);
        for line in crate::nature::run_lines(intervals, (r.hopeful, r.hopeful_right, r.gave_up))
            .into_iter()
            .chain(r.identified.lines())
        {
            outln!("{line}")?;
        }
        if let Some(f) = &r.first_failure {
            outln!("first failure: {f}")?;
        }
    }
    // A give-up, or a hopeful end whose goal did not hold, is no failure.
    let unmet = r.gave_up + r.hopeful - r.hopeful_right;
    let failures = r.trials.saturating_sub(r.successes + unmet);
    if failures == 0 {
        Ok(())
    } else {
        Err(Failure::failed(format!(
            "{failures} of {} simulated runs failed",
            r.trials
        )))
    }
}
