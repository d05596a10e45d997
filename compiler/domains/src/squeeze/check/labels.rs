//! The labels `gwn explain` shows: the orientations that reach each node,
//! as runs of the sampled ones.

use super::{Item, SAME, SAMPLES};
use crate::squeeze::mechanics::{self, wrap};
use crate::squeeze::SqueezeTask;

/// Degrees to two places, without the "-0.00" a wrapped run can give.
fn degrees(rad: f64) -> String {
    let text = format!("{:.2}", rad.to_degrees());
    match text.as_str() {
        "-0.00" => "0.00".into(),
        _ => text,
    }
}

/// The sampled orientations as runs: points and ranges, in degrees.
pub(super) fn label(t: &SqueezeTask, items: &[Item]) -> String {
    if items.is_empty() {
        return "{} (not reached)".into();
    }
    // A slid part where the commanded jaws leave it (the wrist's error
    // aside).
    let mut th: Vec<f64> = items.iter().map(|x| x.nominal(t.period)).collect();
    th.sort_by(f64::total_cmp);
    let step = 2.5 * t.period / SAMPLES as f64;
    let mut runs: Vec<(f64, f64)> = Vec::new();
    for x in th {
        match runs.last_mut() {
            Some((_, hi)) if x - *hi <= step => *hi = x,
            _ => runs.push((x, x)),
        }
    }
    if runs.len() > 1 {
        let (first, last) = (runs[0], runs[runs.len() - 1]);
        if first.0 + t.period - last.1 <= step {
            runs[0].0 = last.0 - t.period;
            runs.pop();
        }
    }
    if runs.len() == 1 && runs[0].1 - runs[0].0 >= t.period - step {
        return "{any orientation}".into();
    }
    let text: Vec<String> = runs
        .iter()
        .take(12)
        .map(|(a, b)| {
            if b - a <= SAME {
                format!("{}°", degrees(*a))
            } else {
                format!("[{}°, {}°]", degrees(*a), degrees(*b))
            }
        })
        .collect();
    let more = if runs.len() > 12 {
        format!(", … {} more", runs.len() - 12)
    } else {
        String::new()
    };
    let grasp = match items.first().and_then(|x| x.jaw) {
        Some(j) if runs.len() == 1 && runs[0].1 - runs[0].0 <= SAME => {
            let rel = wrap(j - items[0].nominal(t.period), t.period);
            format!(
                " grasped: jaws at {:.2}°, {:.2}° in the part's frame, separation {:.2} mm",
                j.to_degrees(),
                rel.to_degrees(),
                mechanics::width(&t.part.hull, rel)
            )
        }
        _ => String::new(),
    };
    format!("{{{}{more}}}{grasp}", text.join(", "))
}
