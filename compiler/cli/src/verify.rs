//! `gwn verify`: the independent check of a table against its task.

use crate::io::{json, outln, parse, Failure, Input};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    task: PathBuf,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
    /// Also check that the plan is signed by this key (KEY.pub from `gwn
    /// keygen`): exit 3 when it is unsigned, signed by another key, or any
    /// byte of its envelope changed.
    #[arg(long, value_name = "KEY.pub")]
    key: Option<PathBuf>,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let table = crate::image::read_plan(input, &a.plan)?;
    let signature = match &a.key {
        Some(k) => Some(crate::image::check_signature(
            &table,
            &crate::keys::read_public_key(k, input)?,
        )),
        None => None,
    };
    if let Some(Err(why)) = &signature {
        return Err(Failure::failed(format!("{}: {why}", a.plan.display())));
    }
    let bytes = table.bytes;
    let p = parse(&a.plan, &bytes)?;
    let t = input.task(&a.task)?;
    let (v, _) = t.verify(&p);
    if let Some(seal) = &table.seal {
        if !a.json {
            outln!("{}", crate::explain::seal_line(seal))?;
        }
    }
    if let (Some(Ok(())), false) = (&signature, a.json) {
        outln!("signature: ok")?;
    }
    if a.json {
        json(&v)?;
    } else if v.ok {
        outln!(
            "ok: every run ends in a goal within {} steps (stated depth {}); {} (node, state) pairs checked",
            v.worst_case_steps, v.stated_depth, v.pairs_checked
        )?;
        if let (Some(p), Some(e)) = (v.success_probability, v.expected_steps) {
            outln!(
                "under the task's probabilities: success probability {p:.9}, expected steps {e:.9}"
            )?;
        }
        if v.hopeful + v.gave_up > 0 {
            outln!(
                "stochastic leaves: {} pairs end hopeful ({} in the claimed goal), {} give up",
                v.hopeful,
                v.hopeful_right,
                v.gave_up
            )?;
        }
    } else {
        for problem in &v.problems {
            outln!("problem: {problem}")?;
        }
    }
    if v.ok {
        Ok(())
    } else {
        Err(Failure::failed(format!(
            "{} does not solve {}: {} problems",
            a.plan.display(),
            a.task.display(),
            v.problems.len()
        )))
    }
}
