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
    /// Squeeze tasks: also write DIR/bits.svg, the separation sensor's bits
    /// after one squeeze against its bins, a line per tolerance.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let t = input.task(&a.task)?;
    let Some(info) = t.info() else {
        return Err(Failure::input(format!(
            "{}: no information report for this {} task: its probabilities are not modelled (squeeze tasks with friction or several parts)",
            a.task.display(),
            t.domain()
        )));
    };
    if let Some(dir) = &a.plot {
        if info.sweep.is_empty() {
            return Err(Failure::input(format!(
                "{}: --plot draws a squeeze sensor's bits; this {} task has no sensor to sweep",
                a.task.display(),
                t.domain()
            )));
        }
        std::fs::create_dir_all(dir)
            .and_then(|()| {
                gwn_domains::files::write_atomic(
                    &dir.join("bits.svg"),
                    gwn_domains::squeeze::bits::svg(t.name(), &info.sweep).as_bytes(),
                )
            })
            .map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
    }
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
    if !info.sweep.is_empty() {
        out.push("separation sensor after the best first squeeze, bits by bins (columns) and tolerance (rows):".into());
        let first = info.sweep[0].tolerance_mm;
        let bins: Vec<u8> = info
            .sweep
            .iter()
            .take_while(|p| p.tolerance_mm == first)
            .map(|p| p.bins)
            .collect();
        out.push(format!(
            "  tolerance  {}",
            bins.iter().map(|b| format!("{b:>6}")).collect::<String>()
        ));
        for row in info.sweep.chunks(bins.len()) {
            out.push(format!(
                "  {:>6} mm  {}",
                row[0].tolerance_mm,
                row.iter()
                    .map(|p| format!("{:>6.3}", p.bits))
                    .collect::<String>()
            ));
        }
    }
    out
}
