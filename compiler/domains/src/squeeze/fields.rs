//! A squeeze table's sensing and release fields against the task (`gwn
//! verify`): each separation sensor has one of the task's bin counts, each
//! threshold is the task's bin edge both in millimetres (what `explain`
//! prints) and in encoder counts (what the controller compares), the data
//! section holds nothing else, and the jaws open only if the task says so.
//! Computed from the task here, not taken from the planner.

use super::mechanics::Diameter;
use super::SqueezeTask;
use gwn_runtime::table::THRESHOLD_BYTES;
use gwn_runtime::{Action, Plan, Sensor};

/// How far (relative, at least 1 mm) a threshold's `f32` millimetres may
/// be from the task's edge.
const MM_SLACK: f64 = 1e-6;

/// The bin counts a sensing task's levels have: with variable resolution
/// 2, 4, 8, ... below `bins`, then `bins`.
fn bin_counts(bins: u8, variable: bool) -> Vec<u8> {
    let mut out: Vec<u8> = if variable {
        (1..8)
            .map(|k| 1u16 << k)
            .filter(|b| *b < u16::from(bins))
            .map(|b| b as u8)
            .collect()
    } else {
        Vec::new()
    };
    out.push(bins);
    out
}

pub fn problems(t: &SqueezeTask, plan: &Plan<'_>) -> Vec<String> {
    let mut out = Vec::new();
    let (lo, hi) = Diameter::new(&t.part.hull, t.period).range();
    let mut read = 0usize;
    for s in 0..plan.sensor_count() {
        let Some(Sensor::Separation { bins, first }) = plan.sensor(s) else {
            continue;
        };
        read += usize::from(bins) - 1;
        let Some(spec) = &t.sensor else {
            out.push(format!(
                "sensor {s} reads the finger separation, and the task has no [sensor]"
            ));
            continue;
        };
        let allowed = bin_counts(spec.bins, spec.variable);
        if !allowed.contains(&bins) {
            let names: Vec<String> = allowed.iter().map(u8::to_string).collect();
            out.push(format!(
                "sensor {s} has {bins} bins; the task's sensor has {}",
                names.join(", ")
            ));
            continue;
        }
        let h = (hi - lo) / f64::from(bins);
        let cpm = spec.counts_per_mm;
        for k in 0..u16::from(bins) - 1 {
            let edge = lo + h * f64::from(k + 1);
            let Some((counts, mm)) = plan.threshold(first.saturating_add(k)) else {
                out.push(format!("sensor {s} threshold {k} cannot be read"));
                continue;
            };
            let expected = (edge * cpm).round();
            if f64::from(counts) != expected {
                out.push(format!(
                    "sensor {s} threshold {k} is {counts} counts, where the task's bin edge {edge:.3} mm is {expected} counts at {cpm} counts/mm"
                ));
            }
            if (f64::from(mm) - edge).abs() > MM_SLACK * edge.abs().max(1.0) {
                out.push(format!(
                    "sensor {s} threshold {k} says {mm:.3} mm, where the task's bin edge is {edge:.3} mm ({expected} counts)"
                ));
            }
        }
    }
    out.extend(table_problems(plan, read, t.release));
    out
}

/// The data section holds the `read` thresholds the sensors read and
/// nothing else, and the jaws open only if the task releases the part:
/// for one part and for several.
pub fn table_problems(plan: &Plan<'_>, read: usize, release: bool) -> Vec<String> {
    let mut out = Vec::new();
    let held = plan.data().len() / THRESHOLD_BYTES;
    if plan.data().len() != read * THRESHOLD_BYTES {
        out.push(format!(
            "the data section holds {} bytes ({held} thresholds), the sensors read {read}",
            plan.data().len()
        ));
    }
    if !release {
        for i in 0..plan.action_count() {
            if let Some(Action::Open) = plan.action(i) {
                out.push(format!(
                    "action {i} opens the jaws, and the task does not release the part (goal.release)"
                ));
            }
        }
    }
    out
}
