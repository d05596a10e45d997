//! `gwn explain`: a table as text.

use crate::io::{parse, Failure, Input};
use gwn_domains::render::{self, Labels};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    #[arg(long)]
    task: Option<PathBuf>,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let bytes = crate::image::read_plan(input, &a.plan)?.bytes;
    let p = parse(&a.plan, &bytes)?;
    let labels = match &a.task {
        Some(t) => input.task_verified(&a.plan, &p, t)?.labels(&p),
        None => Labels::of_plan(&p),
    };
    crate::io::stdout(render::explain(&p, &labels).as_bytes())?;
    Ok(())
}
