//! The tray groups' README blocks: the physics validation and the batch of
//! random polygons.

use super::render::{get, int, interval, met, ms, num, pct, share, source, Records, Result};
use serde_json::Value;

/// Agreeing tilts: share, interval; and the count behind it.
fn tilts(v: &Value) -> Result<(String, f64)> {
    let a = num(v, "agreement")?;
    Ok((
        format!("{} ({})", pct(a), interval(&v["agreement_interval"])),
        a,
    ))
}

fn runs(v: &Value) -> Result<(String, f64)> {
    let n = int(v, "plan_trials")?;
    let p = num(v, "plan_success")?;
    let k = (p * n as f64).round() as u64;
    Ok((
        format!(
            "{} ({k} of {n}; {})",
            pct(p),
            interval(&v["plan_success_interval"])
        ),
        p,
    ))
}

/// Share of drawn cases abstained on.
fn abstained(v: &Value) -> Result<String> {
    let a = int(v, "abstained")?;
    let drawn = a + int(v, "cases")?;
    Ok(format!(
        "abstained on {a} of {drawn} drawn, {}",
        share(a, drawn)
    ))
}

pub fn physics(r: &Records) -> Result<String> {
    let mut out = source(
        "tray-physics",
        r,
        "`gwn validate TASK --physics --random-parts --cases 500 --plan-trials 200 --seed 7` for the table; TASK is `plans/tray-triangle.toml` (one beam along the south wall, wall friction 0.3) or, for the other frictions and for a beam along every wall, `plans/figures/tray-one-beam-F.toml` and `plans/figures/tray-four-beams-F.toml`",
    );
    out.push_str("\n\nRandom 3- to 10-gons in the 200 x 150 mm tray, a fresh orientable one planned for every plan run; a tilt agrees within 1°, a plan run succeeds if the part ends in the promised corner pose within 2°; plan runs tilt as the rig does (from level, both servos in step at 300°/s with the default acceleration and backlash, levelling between tilts); 95% intervals:\n\n");
    out.push_str("| wall friction | one beam: tilts agreeing | plan runs succeeding | four beams: tilts agreeing | plan runs succeeding |\n|---|---|---|---|---|\n");
    friction_table(&mut out, r)?;
    let transit = &get(r, "table-tray-four-beams-0.3")?["result"];
    let jump = &get(r, "table-tray-four-beams-0.3-servos-jump")?["result"];
    out.push_str(&format!(
        "The servos' transit, with four beams at friction 0.3: plan runs {} with servos in step at 300°/s, {} with servos that jump to their angles (`--servo-deg-per-s 0`, the same parts and starts).\n\n",
        runs(transit)?.0,
        runs(jump)?.0
    ));
    let base = &get(r, "seed-7")?["result"];
    out.push_str(&format!(
        "On `plans/tray-triangle.toml` with `--random-parts --cases 200 --seed 7 --plan-trials 20` (friction 0.3), the model {}, allowed {:.2} outcomes per predicted case (`mean_predicted`), and agreed on {}; plans {}.",
        abstained(base)?,
        num(base, "mean_predicted")?,
        tilts(base)?.0,
        runs(base)?.0
    ));
    variants(&mut out, r)?;
    out.pop();
    out.push_str(".\n\nShipped tasks (`gwn validate TASK --physics --cases 300 --plan-trials 100 --seed 7`), tilts agreeing and plan runs as promised:");
    let mut parts = Vec::new();
    for (name, rec) in r.iter().filter(|(n, _)| n.starts_with("tray-")) {
        let v = &rec["result"];
        parts.push(format!(" {name} {} and {}", tilts(v)?.0, runs(v)?.0));
    }
    out.push_str(&parts.join(";"));
    out.push('.');
    Ok(out)
}

/// The table by wall friction and beams, and its targets.
fn friction_table(out: &mut String, r: &Records) -> Result<()> {
    let mut low_agreement = Vec::new();
    let mut low_plans = Vec::new();
    for (f, one, four) in [
        ("0", "table-tray-one-beam-0", "table-tray-four-beams-0"),
        ("0.3", "table-tray-triangle", "table-tray-four-beams-0.3"),
        (
            "0.6",
            "table-tray-one-beam-0.6",
            "table-tray-four-beams-0.6",
        ),
    ] {
        out.push_str(&format!("| {f} |"));
        for (beams, name) in [("one beam", one), ("four beams", four)] {
            let v = &get(r, name)?["result"];
            let (t, a) = tilts(v)?;
            let (p, s) = runs(v)?;
            let lower = v["plan_success_interval"][0].as_f64().unwrap_or(0.0);
            if a < 0.98 {
                low_agreement.push(format!("{beams} at {f} ({})", pct(a)));
            }
            if s < 0.98 || lower < 0.96 {
                low_plans.push(format!(
                    "{beams} at friction {f} ({}, lower end {})",
                    pct(s),
                    pct(lower)
                ));
            }
            out.push_str(&format!(" {t} | {p} |"));
        }
        out.push('\n');
    }
    out.push_str(&format!(
        "\nTargets: agreement 98%: {}{}; plan success 98% with the interval's lower end at 96%: {}{}.\n\n",
        met(low_agreement.is_empty()),
        if low_agreement.is_empty() {
            ", everywhere".to_string()
        } else {
            format!(" ({})", low_agreement.join(", "))
        },
        met(low_plans.is_empty()),
        if low_plans.is_empty() {
            ", everywhere".to_string()
        } else {
            format!(" with {}", low_plans.join(", "))
        }
    ));
    Ok(())
}

/// The same command with one thing changed at a time.
fn variants(out: &mut String, r: &Records) -> Result<()> {
    // Whether a variant changes the tilts drawn, or only the plan runs.
    let variants = [
        ("seed-1001", "held-out seed `--seed 1001`, never tuned on", true),
        ("seed-1002", "held-out `--seed 1002`", true),
        ("whole-class", "tilts drawn anywhere in their class, ends included (`--whole-class`)", true),
        ("servos-jump", "servos that jump to their angles (`--servo-deg-per-s 0 --plan-trials 50`)", false),
        ("tilt-errors", "each tilt up to 1° off in azimuth and 2° in magnitude (`--tilt-noise-deg 1 --tilt-magnitude-noise-deg 2 --plan-trials 50`)", false),
        ("slow-servos", "the same with servos at 30°/s (`--servo-deg-per-s 30`)", false),
        ("no-governor", "**the engine without its speed governor** (`--no-governor`)", true),
    ];
    out.push_str(" The same command with:");
    for (name, what, tilts_too) in variants {
        let v = &get(r, name)?["result"];
        if tilts_too {
            out.push_str(&format!(
                " {what}: tilts {}, {}, plans {};",
                tilts(v)?.0,
                abstained(v)?,
                runs(v)?.0
            ));
        } else {
            out.push_str(&format!(" {what}: plans {};", runs(v)?.0));
        }
    }
    Ok(())
}

pub fn batch(r: &Records) -> Result<String> {
    let rec = get(r, "random")?;
    let v = &rec["result"];
    let settings = v["settings"].as_array().ok_or("no settings")?;
    let mut out = source(
        "tray-batch",
        r,
        "`gwn batch --random 100 --seed 1`: the default 200 x 150 mm tray, friction 0.3, four beams at 18-22 mm",
    );
    out.push_str(&format!(
        " The whole batch took {:.1} s; orientable shares with 95% intervals.\n\n| vertices | orientable with beams | without | shortened by beams | plan (both) mean / max |\n|---|---|---|---|---|\n",
        num(v, "seconds")?
    ));
    let (mut lo, mut hi) = (u64::MAX, 0);
    for s in settings {
        let n = int(s, "parts")?;
        let count = |key: &str| -> Result<u64> { Ok((num(s, key)? * n as f64).round() as u64) };
        for key in ["steps_with_sensing", "steps_without"] {
            for steps in s[key].as_object().ok_or("no histogram")?.keys() {
                let steps: u64 = steps.parse().map_err(|_| "a histogram key")?;
                lo = lo.min(steps);
                hi = hi.max(steps);
            }
        }
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} / {} ms |\n",
            int(s, "vertices")?,
            share(count("orientable_with_sensing")?, n),
            share(count("orientable_without")?, n),
            int(s, "shortened_by_sensing")?,
            ms(num(s, "mean_plan_ms")?),
            ms(num(s, "max_plan_ms")?)
        ));
    }
    out.push_str(&format!(
        "\nWorst cases run from {lo} to {hi} steps (the histograms are in the record)."
    ));
    Ok(out)
}

/// Plan runs, or why there are none.
fn runs_or_none(v: &Value) -> Result<(String, Option<f64>)> {
    if v["plan_success"].is_null() {
        return Ok(("no random part planned".into(), None));
    }
    let (text, p) = runs(v)?;
    Ok((text, Some(p)))
}

/// Random parts on a bottom with friction, by wall friction, bottom and
/// beams, with the targets, and the triangle's own plan.
pub fn bottom(r: &Records) -> Result<String> {
    let mut out = source(
        "tray-bottom",
        r,
        "`gwn validate TASK --physics --random-parts --cases 50 --plan-trials N --seed 7`, TASK `plans/figures/tray-B-F-bottom-M.toml` (B one-beam or four-beams, F the wall friction, M the bottom's), N 25 at bottom friction 0.2 and 10 at 0.4",
    );
    out.push_str("\n\nRandom 3- to 10-gons in the 200 x 150 mm tray on a bottom with friction, a fresh one planned for every plan run (up to 100 drawn per run); no `tilt_deg`, so each plan's tilt size is the planner's choice among 10° to 30° (the servos' limit), and each drawn tilt is of one of the sizes it may choose; plan runs tilt as the rig does (in step at 300°/s, the default acceleration and backlash); 95% intervals:\n\n");
    out.push_str("| wall friction | bottom friction | one beam: tilts agreeing | plan runs succeeding | four beams: tilts agreeing | plan runs succeeding |\n|---|---|---|---|---|---|\n");
    // Settings (wall/bottom friction) by how they fared, either layout.
    let (mut low_tilts, mut low_plans, mut none) = (Vec::new(), Vec::new(), Vec::new());
    let add = |list: &mut Vec<String>, what: String| {
        if !list.contains(&what) {
            list.push(what);
        }
    };
    for f in ["0", "0.3", "0.6"] {
        for b in ["0.2", "0.4"] {
            out.push_str(&format!("| {f} | {b} |"));
            for beams in ["one-beam", "four-beams"] {
                let v = &get(r, &format!("tray-{beams}-{f}-bottom-{b}"))?["result"];
                let (t, a) = tilts(v)?;
                let (p, s) = runs_or_none(v)?;
                let what = format!("walls {f}, bottom {b}");
                if a < 0.98 {
                    add(&mut low_tilts, format!("{what} ({})", pct(a)));
                }
                match s {
                    None => add(&mut none, what),
                    Some(s) => {
                        let lo = v["plan_success_interval"][0].as_f64().unwrap_or(0.0);
                        if s < 0.98 || lo < 0.96 {
                            add(
                                &mut low_plans,
                                format!("{what}: {}, lower end {}", pct(s), pct(lo)),
                            );
                        }
                    }
                }
                out.push_str(&format!(" {t} | {p} |"));
            }
            out.push('\n');
        }
    }
    let tilt_target = if low_tilts.is_empty() {
        format!("{}, everywhere", met(true))
    } else {
        format!("{} ({})", met(false), low_tilts.join("; "))
    };
    let mut plan_misses = Vec::new();
    if !low_plans.is_empty() {
        plan_misses.push(low_plans.join("; "));
    }
    if !none.is_empty() {
        plan_misses.push(format!(
            "no drawn part could be planned at {}",
            none.join("; ")
        ));
    }
    let plan_target = if plan_misses.is_empty() {
        format!("{}, everywhere", met(true))
    } else {
        format!("{} ({})", met(false), plan_misses.join("; "))
    };
    out.push_str(&format!(
        "\nTargets: tilts agreeing 98%: {tilt_target}; plan runs 98% with the interval's lower end at 96%: {plan_target}.\n\n"
    ));
    let v = &get(r, "tray-triangle-bottom-0.1")?["result"];
    out.push_str(&format!(
        "The triangle of `plans/tray-triangle.toml` on a bottom of friction 0.1 (`plans/figures/tray-triangle-bottom-0.1.toml`, `gwn validate TASK --physics --cases 300 --plan-trials 100 --seed 7`; its plan tilts 30°): tilts {}, {}, plan runs {}.",
        tilts(v)?.0,
        abstained(v)?,
        runs_or_none(v)?.0
    ));
    Ok(out)
}
