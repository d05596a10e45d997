//! `gwn batch`: many random polygons planned in one tray, with and without
//! its beams.

use crate::io::{json, outln, Failure, Input};
use gwn_domains::tray::{batch, TrayTask};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Random polygons per vertex count.
    #[arg(long, value_name = "N", value_parser = crate::io::count(1_000_000))]
    random: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Vertex count of the random polygons (default: 3, 4, 6, 8 and 12).
    #[arg(long, value_name = "K")]
    vertices: Option<usize>,
    /// A tray task whose tray, friction, beams, start and goal are used
    /// (its part is not). Default: 200 x 150 mm, friction 0.3, four beams
    /// at 18-22 mm.
    #[arg(long)]
    task: Option<PathBuf>,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let base = match &a.task {
        Some(path) => match input.task(path)?.as_any().downcast_ref::<TrayTask>() {
            Some(t) => t.clone(),
            None => {
                return Err(Failure::input(format!(
                    "{}: batch needs a tray task",
                    path.display()
                )))
            }
        },
        None => batch::default_tray()?,
    };
    let ks: Vec<usize> = match a.vertices {
        Some(k) if !(3..=200).contains(&k) => {
            return Err(Failure::input(format!("--vertices {k}: use 3 to 200")))
        }
        Some(k) => vec![k],
        None => batch::DEFAULT_VERTICES.to_vec(),
    };
    let bar = indicatif::ProgressBar::new((a.random * ks.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "gwn: batch {bar:40} {pos}/{len} parts, {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let report = batch::run(&base, a.random, a.seed, &ks, |k| bar.inc(k as u64));
    bar.finish_and_clear();
    if a.json {
        return json(&report);
    }
    outln!(
        "{} random polygons per vertex count in a {} x {} mm tray (friction {}, {} beams), seed {}; {:.1} s",
        a.random,
        base.width,
        base.height,
        base.wall_friction,
        base.beams.len(),
        a.seed,
        report.seconds
    )?;
    let hist = |h: &std::collections::BTreeMap<u32, usize>| {
        h.iter()
            .map(|(d, c)| format!("{d}:{c}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for s in &report.settings {
        outln!(
            "  {:>3} vertices: orientable {:.0}% with beams, {:.0}% without; {} shortened by beams; plan {:.1} ms mean, {:.1} ms max",
            s.vertices,
            s.orientable_with_sensing * 100.0,
            s.orientable_without * 100.0,
            s.shortened_by_sensing,
            s.mean_plan_ms,
            s.max_plan_ms
        )?;
        outln!(
            "       steps (steps:parts) with beams {}; without {}",
            hist(&s.steps_with_sensing),
            hist(&s.steps_without)
        )?;
    }
    Ok(())
}
