//! `gwn plot`: the domain's pictures of a task, as SVG files.

use crate::io::{outln, Failure, Input};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    task: PathBuf,
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let t = input.task(&a.task)?;
    let written = t
        .plot(&a.output)
        .map_err(|e| Failure::input(format!("{}: {e}", a.task.display())))?;
    for p in written {
        outln!("wrote {}", p.display())?;
    }
    Ok(())
}
