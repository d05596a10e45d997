//! `gwn dot`: a table as Graphviz, with the task graph where the domain
//! draws one.

use crate::io::{parse, write, Failure, Input};
use gwn_domains::render::{self, Labels};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    #[arg(long)]
    task: Option<PathBuf>,
    /// Write to a file (atomically) instead of stdout; `-` is stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let bytes = crate::image::read_plan(input, &a.plan)?.bytes;
    let p = parse(&a.plan, &bytes)?;
    let text = match &a.task {
        Some(t) => {
            let t = input.task_verified(&a.plan, &p, t)?;
            render::dot(&p, &t.labels(&p), t.task_graph(&p))
        }
        None => render::dot(&p, &Labels::of_plan(&p), None),
    };
    let inputs: Vec<&Path> = [Some(a.plan.as_path()), a.task.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    match &a.output {
        Some(o) => write(o, text.as_bytes(), &inputs),
        None => {
            crate::io::stdout(text.as_bytes())?;
            Ok(())
        }
    }
}
