//! `gwn info`: how many bits each sensor and action gives (the paper's
//! section 7), at the initial belief and after each first action.

use crate::io::{json, outln, Failure, Input};
use gwn_planner::info::{Info, SensorInfo};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    task: PathBuf,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let t = input.task(&a.task)?;
    let Some(info) = t.info() else {
        return Err(Failure::input(format!(
            "{}: the {} domain has no information report yet (finite and tray tasks have one)",
            a.task.display(),
            t.domain()
        )));
    };
    if a.json {
        return json(&info);
    }
    for line in lines(&info) {
        outln!("{line}")?;
    }
    Ok(())
}

fn sensor_line(indent: &str, s: &SensorInfo) -> String {
    let readings: Vec<String> = s
        .readings
        .iter()
        .map(|(r, p)| format!("{r} {p:.4}"))
        .collect();
    format!(
        "{indent}sense {}: {:.4} bits (readings: {})",
        s.name,
        s.bits,
        readings.join(", ")
    )
}

fn lines(info: &Info) -> Vec<String> {
    let mut out = vec![format!(
        "initial belief: {} states, entropy {:.4} bits",
        info.states, info.entropy_bits
    )];
    out.extend(info.sensors.iter().map(|s| sensor_line("  ", s)));
    for a in &info.actions {
        out.push(format!(
            "  act {}: leaves {:.4} bits ({:+.4} gained)",
            a.name, a.entropy_bits, a.gained_bits
        ));
        out.extend(a.sensors.iter().map(|s| sensor_line("    then ", s)));
    }
    out
}
