//! The squeeze groups' README blocks: planning time (`gwn bench`) and the
//! physics validation.

use super::render::{get, int, met, ms, num, share, source, thousands, Records, Result};
use serde_json::Value;

const COLUMNS: [(&str, &str); 3] = [
    ("frictionless", ""),
    ("friction-0.03", "μ = 0.03"),
    ("friction-0.1", "μ = 0.1"),
];

fn rows(r: &Records, name: &str) -> Result<Vec<Value>> {
    Ok(get(r, name)?["result"]["rows"]
        .as_array()
        .ok_or(format!("{name}: no rows"))?
        .clone())
}

fn row(rows: &[Value], vertices: u64, sensing: bool) -> Result<&Value> {
    rows.iter()
        .find(|r| r["vertices"].as_u64() == Some(vertices) && r["sensing"] == sensing)
        .ok_or(format!("no row for {vertices} vertices, sensing {sensing}"))
}

fn cell(r: &Value) -> Result<String> {
    let (verified, parts) = (int(r, "verified")?, int(r, "parts")?);
    if verified == 0 {
        return Ok("no plan".into());
    }
    let mut s = format!(
        "{} / {}",
        ms(num(r, "median_wall_ms")?),
        ms(num(r, "worst_wall_ms")?)
    );
    if verified < parts {
        s.push_str(&format!(" ({verified} of {parts} planned)"));
    }
    Ok(s)
}

fn steps(r: &Value) -> String {
    let n = |v: &Value| match v.as_f64() {
        Some(x) if x.fract() == 0.0 => format!("{x:.0}"),
        Some(x) => format!("{x}"),
        None => "-".into(),
    };
    format!("{}/{}", n(&r["median_steps"]), n(&r["worst_steps"]))
}

pub fn planning(r: &Records) -> Result<String> {
    let mut out = source(
        "squeeze-planning",
        r,
        "`gwn bench --parts 7` (seed 1) frictionless, and with `--friction 0.03` and `--friction 0.1 --timeout-secs 30`: random star-shaped parts, each planned by its own `gwn plan` process and verified; tasks, plans and `bench.json` under `target/bench/squeeze*`",
    );
    out.push_str(
        "\n\nWall time of the whole process, median / worst over 7 parts, in ms:\n\n| vertices |",
    );
    for (_, label) in COLUMNS {
        let sep = if label.is_empty() { "" } else { ", " };
        let blind = if label.is_empty() {
            "sensorless".to_string()
        } else {
            format!("{label} sensorless")
        };
        out.push_str(&format!(" {blind} | {label}{sep}16 bins |"));
    }
    out.push_str("\n|---|---|---|---|---|---|---|\n");
    let all: Vec<Vec<Value>> = COLUMNS
        .iter()
        .map(|(n, _)| rows(r, n))
        .collect::<Result<_>>()?;
    let sizes: Vec<u64> = all[0]
        .iter()
        .filter(|r| r["sensing"] == false)
        .filter_map(|r| r["vertices"].as_u64())
        .collect();
    for v in &sizes {
        out.push_str(&format!("| {} |", thousands(*v)));
        for rows in &all {
            for sensing in [false, true] {
                out.push_str(&format!(" {} |", cell(row(rows, *v, sensing)?)?));
            }
        }
        out.push('\n');
    }
    targets(&mut out, &all, &sizes)?;
    plan_time(&mut out, r, &all, &sizes)?;
    counts(&mut out, r, &all)?;
    csv_outline(&mut out, r, &sizes)?;
    wrist(&mut out, r, &sizes)?;
    Ok(out)
}

/// The sensorless times again with each part's outline in a CSV file.
fn csv_outline(out: &mut String, r: &Records, sizes: &[u64]) -> Result<()> {
    let rows = rows(r, "csv-outline")?;
    let cells: Vec<String> = sizes
        .iter()
        .map(|v| {
            Ok(format!(
                "{}: {}",
                thousands(*v),
                cell(row(&rows, *v, false)?)?
            ))
        })
        .collect::<Result<_>>()?;
    let worst = sizes
        .iter()
        .filter_map(|v| row(&rows, *v, false).ok()?["worst_wall_ms"].as_f64())
        .fold(0.0, f64::max);
    out.push_str(&format!(
        "\n\nThe same parts sensorless with the outline in a CSV file (`gwn bench --parts 7 --bins 0 --csv-outline`, `[part] outline`), median / worst ms by size: {}. Sensorless ≤ 10 ms at every size with a CSV outline: {}.",
        cells.join("; "),
        met(worst <= 10.0)
    ));
    Ok(())
}

/// Steps of one record's runs by task name.
fn steps_by_task(
    r: &Records,
    name: &str,
) -> Result<std::collections::BTreeMap<String, Option<u64>>> {
    Ok(get(r, name)?["result"]["runs"]
        .as_array()
        .ok_or(format!("{name}: no runs"))?
        .iter()
        .map(|x| {
            (
                x["task"].as_str().unwrap_or("").to_string(),
                x["steps"].as_u64(),
            )
        })
        .collect())
}

/// What a wrist error of 0.1° costs: each size and mode, the parts whose
/// plan grew (by how many squeezes at most), and those planned only with
/// an exact wrist.
fn wrist(out: &mut String, r: &Records, sizes: &[u64]) -> Result<()> {
    out.push_str("\n\nWhat a wrist error of ±0.1° (`--angle-error-deg 0.1`) costs, against the exact wrist on the same parts: parts whose plan is longer, of the parts planned both ways (most squeezes added); steps median/worst with the error:\n\n| vertices | sensorless | 16 bins | μ = 0.03 sensorless | μ = 0.03, 16 bins | μ = 0.1 sensorless | μ = 0.1, 16 bins |\n|---|---|---|---|---|---|---|\n");
    let pairs = [
        ("frictionless", "wrist-0.1"),
        ("friction-0.03", "wrist-0.1-friction-0.03"),
        ("friction-0.1", "wrist-0.1-friction-0.1"),
    ];
    let mut table = Vec::new();
    for (exact, erring) in pairs {
        table.push((
            steps_by_task(r, exact)?,
            steps_by_task(r, erring)?,
            rows(r, erring)?,
        ));
    }
    for v in sizes {
        out.push_str(&format!("| {} |", thousands(*v)));
        for (exact, erring, rows) in &table {
            for sensing in [false, true] {
                let mine = |t: &&String| {
                    let p = t.strip_prefix(&format!("n{v}-p")).unwrap_or("");
                    !p.is_empty() && p.contains("-b") == sensing
                };
                let (mut both, mut longer, mut most, mut lost) = (0, 0, 0, 0);
                for (t, e) in erring.iter().filter(|(t, _)| mine(t)) {
                    match (exact.get(t).copied().flatten(), *e) {
                        (Some(a), Some(b)) => {
                            both += 1;
                            if b > a {
                                longer += 1;
                                most = most.max(b - a);
                            }
                        }
                        (Some(_), None) => lost += 1,
                        _ => {}
                    }
                }
                let mut c = if both == 0 {
                    "no plan".to_string()
                } else if longer == 0 {
                    format!("0 of {both}, {}", steps(row(rows, *v, sensing)?))
                } else {
                    format!(
                        "{longer} of {both} (+{most}), {}",
                        steps(row(rows, *v, sensing)?)
                    )
                };
                if lost > 0 {
                    c.push_str(&format!("; {lost} planned only exact"));
                }
                out.push_str(&format!(" {c} |"));
            }
        }
        out.push('\n');
    }
    let (mut planned, mut verified, mut total) = (0, 0, 0);
    for (_, erring) in pairs {
        let runs = get(r, erring)?["result"]["runs"]
            .as_array()
            .ok_or("no runs")?
            .clone();
        total += runs.len();
        planned += runs.iter().filter(|x| !x["steps"].is_null()).count();
        verified += runs.iter().filter(|x| x["verified"] == true).count();
    }
    out.push_str(&format!(
        "\nWith the error: {planned} of {total} tasks planned, {} verified (`gwn verify` follows each squeeze's whole ±0.1° window).",
        if verified == planned {
            "every plan".to_string()
        } else {
            format!("**{verified}**")
        }
    ));
    Ok(())
}

/// The targets, judged on the worst part of each size, frictionless, and
/// the steps by size.
fn targets(out: &mut String, all: &[Vec<Value>], sizes: &[u64]) -> Result<()> {
    let blind: Vec<(u64, &Value)> = sizes
        .iter()
        .map(|v| Ok((*v, row(&all[0], *v, false)?)))
        .collect::<Result<_>>()?;
    let over: Vec<String> = blind
        .iter()
        .filter(|(_, r)| r["worst_wall_ms"].as_f64().unwrap_or(f64::INFINITY) > 10.0)
        .map(|(v, r)| {
            format!(
                "{} vertices: median {}, worst {}",
                thousands(*v),
                ms(r["median_wall_ms"].as_f64().unwrap_or(f64::NAN)),
                ms(r["worst_wall_ms"].as_f64().unwrap_or(f64::NAN))
            )
        })
        .collect();
    let sensing_ok = sizes.iter().all(|v| {
        let limit = if *v <= 1000 { 100.0 } else { 1000.0 };
        row(&all[0], *v, true)
            .ok()
            .and_then(|r| r["worst_wall_ms"].as_f64())
            .is_some_and(|w| w <= limit)
    });
    out.push_str(&format!(
        "\nTargets (frictionless, on each size's worst part): sensorless ≤ 10 ms at every size: {}{}; with sensing ≤ 100 ms up to 1,000 vertices and ≤ 1 s beyond: {}.",
        met(over.is_empty()),
        if over.is_empty() {
            String::new()
        } else {
            format!(" ({})", over.join("; "))
        },
        met(sensing_ok)
    ));
    // With friction and 16 bins at 1,000 vertices, the median.
    let rubbed: Vec<(f64, &str)> = all[1..]
        .iter()
        .zip(&COLUMNS[1..])
        .filter_map(|(rows, (_, label))| {
            let r = row(rows, 1000, true).ok()?;
            Some((r["median_wall_ms"].as_f64()?, *label))
        })
        .collect();
    if !rubbed.is_empty() {
        let said: Vec<String> = rubbed
            .iter()
            .map(|(m, label)| format!("{label}: {}", ms(*m)))
            .collect();
        out.push_str(&format!(
            " With friction and 16 bins at 1,000 vertices ≤ 200 ms median: {} ({}).",
            met(rubbed.iter().all(|(m, _)| *m <= 200.0)),
            said.join(", ")
        ));
    }
    let by_size = |sensing: bool| -> Result<String> {
        let s: Vec<String> = sizes
            .iter()
            .map(|v| Ok(steps(row(&all[0], *v, sensing)?)))
            .collect::<Result<_>>()?;
        Ok(s.join(", "))
    };
    out.push_str(&format!(
        " Steps, median/worst by size, frictionless: {} sensorless, {} with 16 bins.",
        by_size(false)?,
        by_size(true)?
    ));
    Ok(())
}

/// Planning's own share of the process, at the largest size.
fn plan_time(out: &mut String, r: &Records, all: &[Vec<Value>], sizes: &[u64]) -> Result<()> {
    let big = sizes.iter().max().copied().unwrap_or(0);
    let runs = get(r, "frictionless")?["result"]["runs"]
        .as_array()
        .ok_or("no runs")?
        .clone();
    let mut plan_ms: Vec<f64> = runs
        .iter()
        .filter(|x| x["vertices"].as_u64() == Some(big) && x["sensing"] == false)
        .filter_map(|x| x["plan_ms"].as_f64())
        .collect();
    plan_ms.sort_by(f64::total_cmp);
    if let Some(m) = plan_ms.get(plan_ms.len() / 2) {
        out.push_str(&format!(
            " At {} vertices, sensorless, planning itself (`plan_ms`) takes a median {m:.2} ms of the process's {}: the rest is reading and checking the task file and the process's start.",
            thousands(big),
            ms(num(row(&all[0], big, false)?, "median_wall_ms")?)
        ));
    }
    Ok(())
}

/// Per column: tasks planned and verified, and plans proven shortest.
fn counts(out: &mut String, r: &Records, all: &[Vec<Value>]) -> Result<()> {
    for ((name, label), rows) in COLUMNS.iter().zip(all) {
        let runs = get(r, name)?["result"]["runs"]
            .as_array()
            .ok_or("no runs")?
            .clone();
        let planned = runs.iter().filter(|x| !x["steps"].is_null()).count();
        let verified = runs.iter().filter(|x| x["verified"] == true).count();
        let blind: u64 = rows
            .iter()
            .filter(|x| x["sensing"] == false)
            .map(|x| int(x, "parts"))
            .sum::<Result<u64>>()?;
        let proven: u64 = rows
            .iter()
            .filter(|x| x["sensing"] == false)
            .map(|x| int(x, "proven_shortest"))
            .sum::<Result<u64>>()?;
        out.push_str(&format!(
            " {}: {} of {} tasks planned, {} verified; sensorless plans proven shortest for {proven} of {blind} parts, {}.",
            if label.is_empty() { "Frictionless" } else { label },
            planned,
            runs.len(),
            if verified == planned {
                "every plan".to_string()
            } else {
                format!("**{verified}**")
            },
            share(proven, blind)
        ));
    }
    Ok(())
}

fn agreement(v: &Value) -> Result<String> {
    let cases = int(v, "cases")?;
    let agree = (num(v, "agreement")? * cases as f64).round() as u64;
    Ok(share(agree, cases))
}

fn plan_runs(v: &Value) -> Result<String> {
    let n = int(v, "plan_trials")?;
    let k = (num(v, "plan_success")? * n as f64).round() as u64;
    Ok(format!("{k} of {n}, {}", share(k, n)))
}

pub fn physics(r: &Records) -> Result<String> {
    let mut out = source(
        "squeeze-physics",
        r,
        "`gwn validate TASK --physics --random-parts --cases 1000 --seed 7` for the agreement, `gwn validate TASK --physics --cases 100 --plan-trials 50 --seed 7` for each shipped task's plan",
    );
    out.push_str("\n\nThe squeeze model against rapier2d, random 3- to 10-gons with the task's friction at the jaws, agreement within 1°, 95% intervals: ");
    let mut parts = Vec::new();
    for name in [
        "random-squeeze-rectangle",
        "random-squeeze-friction-0.2",
        "random-squeeze-friction-0.5",
    ] {
        let rec = get(r, name)?;
        let v = &rec["result"];
        parts.push(format!(
            "μ = {} (`{}`): {}",
            v["friction"],
            rec["tasks"][0].as_str().unwrap_or("?"),
            agreement(v)?
        ));
    }
    out.push_str(&parts.join("; "));
    out.push_str(". Compiled plans executed in the engine, runs as promised: ");
    let mut parts = Vec::new();
    for (name, rec) in r.iter().filter(|(n, _)| !n.starts_with("random-")) {
        parts.push(format!("{name} {}", plan_runs(&rec["result"])?));
    }
    out.push_str(&parts.join("; "));
    out.push('.');
    Ok(out)
}
