//! How many bits the finger-separation sensor gives (`gwn info`, the
//! paper's section 7): after one first squeeze, as the sensor's bins grow
//! and its tolerance falls, as a table and an SVG plot.

use super::domain::SqueezeDomain;
use super::{SensorSpec, SqueezeTask, DEFAULT_COUNTS_PER_MM};
use gwn_planner::info::{first_moves, Info, SweepPoint};

/// The bins and tolerances swept.
pub const BINS: [u8; 6] = [2, 4, 8, 16, 32, 64];
pub const TOLERANCES_MM: [f64; 5] = [0.0, 0.25, 0.5, 1.0, 2.0];

/// The task's information report, with the sensor swept over [`BINS`]
/// and [`TOLERANCES_MM`]; `None` with friction (its probabilities are not
/// modelled).
pub fn info(t: &SqueezeTask) -> Option<Info> {
    if t.friction > 0.0 {
        return None;
    }
    let mut info = first_moves(&SqueezeDomain::for_chance(t, true));
    let counts_per_mm = t
        .sensor
        .as_ref()
        .map_or(DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm);
    for tolerance_mm in TOLERANCES_MM {
        for bins in BINS {
            let swept = SqueezeTask {
                sensor: Some(SensorSpec {
                    tolerance_mm,
                    bins,
                    variable: false,
                    counts_per_mm,
                }),
                ..t.clone()
            };
            let bits = first_moves(&SqueezeDomain::for_chance(&swept, true)).best_sensing_bits();
            info.sweep.push(SweepPoint {
                bins,
                tolerance_mm,
                bits,
            });
        }
    }
    Some(info)
}

/// The sweep as an SVG: bits against bins (log scale), a line per
/// tolerance.
pub fn svg(name: &str, sweep: &[SweepPoint]) -> String {
    let (w, h, left, top, right, bottom) = (560.0, 360.0, 60.0, 40.0, 150.0, 50.0);
    let top_bits = sweep.iter().map(|p| p.bits).fold(1.0, f64::max).ceil();
    let x = |bins: u8| {
        let k = f64::from(bins).log2() - 1.0;
        left + k / (BINS.len() - 1) as f64 * (w - left - right)
    };
    let y = |bits: f64| h - bottom - bits / top_bits * (h - top - bottom);
    let mut out = crate::svg::header(
        w,
        h,
        &format!("{name}: bits of the separation sensor after one squeeze"),
    );
    out.push_str(&format!(
        "<line x1=\"{left}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"black\"/>\n<line x1=\"{left}\" y1=\"{top}\" x2=\"{left}\" y2=\"{0}\" stroke=\"black\"/>\n",
        h - bottom,
        w - right
    ));
    for b in BINS {
        out.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{b}</text>\n",
            x(b),
            h - bottom + 16.0
        ));
    }
    out.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">bins</text>\n",
        (left + w - right) / 2.0,
        h - 12.0
    ));
    for k in 0..=top_bits as u32 {
        out.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{k}</text>\n",
            left - 6.0,
            y(f64::from(k)) + 4.0
        ));
    }
    let colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"];
    for (i, tol) in TOLERANCES_MM.iter().enumerate() {
        let points: Vec<String> = sweep
            .iter()
            .filter(|p| p.tolerance_mm == *tol)
            .map(|p| format!("{:.1},{:.1}", x(p.bins), y(p.bits)))
            .collect();
        let c = colours[i % colours.len()];
        out.push_str(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2\"/>\n<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{c}\">± {tol} mm</text>\n",
            points.join(" "),
            w - right + 10.0,
            top + 20.0 + 18.0 * i as f64
        ));
    }
    out.push_str("</svg>\n");
    out
}
