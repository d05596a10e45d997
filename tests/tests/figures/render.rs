//! Each figure group's README block, rendered from its records (see
//! `figures.rs`). A record is `{group, name, command, tasks, date, result}`.

use serde_json::Value;
use std::collections::BTreeMap;

pub type Records = BTreeMap<String, Value>;

pub type Result<T> = std::result::Result<T, String>;

pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Milliseconds: one decimal below 20, else whole, with thousands.
pub fn ms(x: f64) -> String {
    if x < 20.0 {
        format!("{x:.1}")
    } else {
        thousands(x.round() as u64)
    }
}

pub fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

pub fn interval(i: &Value) -> String {
    let lo = i[0].as_f64().unwrap_or(f64::NAN);
    let hi = i[1].as_f64().unwrap_or(f64::NAN);
    format!("{:.1}–{:.1}%", 100.0 * lo, 100.0 * hi)
}

/// `k` of `n` as a percentage with its 95% (Wilson) interval.
pub fn share(k: u64, n: u64) -> String {
    let [lo, hi] = gwn_domains::report::wilson(k as usize, n as usize);
    format!(
        "{} ({:.1}–{:.1}%)",
        pct(k as f64 / n.max(1) as f64),
        100.0 * lo,
        100.0 * hi
    )
}

pub fn met(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "**missed**"
    }
}

pub fn get<'a>(r: &'a Records, name: &str) -> Result<&'a Value> {
    r.get(name).ok_or_else(|| format!("no record {name}"))
}

pub fn num(v: &Value, key: &str) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| format!("{key} is not a number in {v}"))
}

pub fn int(v: &Value, key: &str) -> Result<u64> {
    v[key]
        .as_u64()
        .ok_or_else(|| format!("{key} is not a count in {v}"))
}

/// The line every block starts with: how to make it again, and when it was.
pub fn source(group: &str, records: &Records, what: &str) -> String {
    let dates: std::collections::BTreeSet<&str> = records
        .values()
        .filter_map(|r| r["date"].as_str())
        .collect();
    let dates: Vec<&str> = dates.into_iter().collect();
    format!(
        "*`cargo xtask figures {group}`: {what}; records in `docs/figures/{group}/`, {}.*",
        dates.join(", ")
    )
}

pub fn group(name: &str, all: &BTreeMap<String, Records>) -> Result<String> {
    let r = all
        .get(name)
        .ok_or_else(|| format!("no records in docs/figures/{name}"))?;
    match name {
        "planner" => planner(r),
        "executor" => per_step(name, r, "x86-64", "callgrind, `scripts/bench-executor`"),
        "firmware" => per_step(
            name,
            r,
            "Cortex-M4",
            "the benchmark firmware in QEMU, instructions counted by a TCG plugin, rig I/O excluded, `scripts/firmware-bench`",
        ),
        "sizes" => sizes(r, all.get("emulate")),
        "squeeze-planning" => super::render_squeeze::planning(r),
        "squeeze-physics" => super::render_squeeze::physics(r),
        "tray-planning" => tray_planning(r),
        "tray-physics" => super::render_tray::physics(r),
        "tray-bottom" => super::render_tray::bottom(r),
        "tray-batch" => super::render_tray::batch(r),
        "emulate" => emulate(r),
        "vcan" => vcan(r),
        "update" => update(r),
        "fuzz" => fuzz(r),
        _ => Err(format!("no renderer for group {name}")),
    }
}

fn planner(r: &Records) -> Result<String> {
    let rows = get(r, "finite")?["result"]
        .as_array()
        .ok_or("no rows")?
        .clone();
    let mut out = source(
        "planner",
        r,
        "`GWN_BENCH_JSON=FILE cargo bench -p gwn-domains --bench planner`, generated tasks; random ones have 3 nondeterministic actions and 2 noisy sensors, `identify-N` ones need a full binary tree of sensings; median of 11 plans (3 above 100,000 expansions)",
    );
    out.push_str("\n\n| task | states | depth | belief nodes | median | expansions/s | peak heap | table bytes/node |\n|---|---|---|---|---|---|---|---|\n");
    let mut at64 = 0.0;
    let (mut identify, mut large) = (Vec::new(), Vec::new());
    for row in &rows {
        let task = row["task"].as_str().unwrap_or("?");
        let eps = num(row, "expansions_per_s")?;
        let heap = num(row, "peak_heap_mib")?;
        let bpn = num(row, "table_bytes")? / num(row, "table_nodes")?.max(1.0);
        let nodes = int(row, "table_nodes")?;
        if task.starts_with("random-64-") {
            at64 = eps;
        }
        if task.starts_with("identify") {
            identify.push((bpn, nodes));
        }
        if nodes >= 100 {
            large.push(bpn);
        }
        out.push_str(&format!(
            "| {task} | {} | {} | {} | {} ms | {} | {} | {bpn:.1} |\n",
            int(row, "states")?,
            row["depth"],
            thousands(int(row, "belief_nodes")?),
            ms(num(row, "median_ms")?),
            if eps >= 1e6 {
                format!("{:.1} M", eps / 1e6)
            } else {
                format!("{:.2} M", eps / 1e6)
            },
            if heap < 0.1 {
                "< 0.1 MiB".to_string()
            } else if heap < 100.0 {
                format!("{heap:.1} MiB")
            } else {
                format!("{heap:.0} MiB")
            },
        ));
    }
    let span = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(0.0, f64::max);
        (lo, hi)
    };
    let (ilo, ihi) = span(&identify.iter().map(|x| x.0).collect::<Vec<_>>());
    let nodes_lo = identify.iter().map(|x| x.1).min().unwrap_or(0);
    let nodes_hi = identify.iter().map(|x| x.1).max().unwrap_or(0);
    let (llo, lhi) = span(&large);
    let holds = |bytes: f64, bpn: f64| thousands(((bytes / bpn) / 100.0).floor() as u64 * 100);
    out.push_str(&format!(
        "\n- Planner at 64 states: {:.1} M expansions/s on one core (target ≥ 1 M: {}).\n",
        at64 / 1e6,
        met(at64 >= 1e6)
    ));
    out.push_str(&format!(
        "- Table size: {ilo:.1}–{ihi:.1} bytes per node on the `identify-N` plans of {}–{} nodes (target ≤ 8: {}).\n",
        thousands(nodes_lo),
        thousands(nodes_hi),
        met(ihi <= 8.0)
    ));
    out.push_str(&format!(
        "- At the {llo:.1} to {lhi:.1} bytes per node of the tables of 100 nodes or more, a plan slot of mps2-an386 (28 KiB: its 64 KiB PLAN region holds two and the journal) holds plans of about {} to {} nodes and one of the STM32F407 (128 KiB) about {} to {} (the format's limit is 65,534 nodes).",
        holds(28672.0, lhi),
        holds(28672.0, llo),
        holds(131072.0, lhi),
        holds(131072.0, llo)
    ));
    Ok(out)
}

fn per_step(group: &str, r: &Records, cpu: &str, how: &str) -> Result<String> {
    let (name, rec) = r.iter().next().ok_or("no record")?;
    let rows = rec["result"].as_object().ok_or("no rows")?;
    let mut parts = Vec::new();
    let mut worst = 0;
    for (plan, row) in rows {
        let n = int(row, "instructions")?;
        worst = worst.max(n);
        parts.push(format!("{n} (`{plan}`)"));
    }
    Ok(format!(
        "{}\n\nExecutor on {cpu}: {} instructions per step (target ≤ 200: {}).",
        source(group, r, &format!("{how}, record {name}")),
        parts.join(", "),
        met(worst <= 200)
    ))
}

fn sizes(r: &Records, emulate: Option<&Records>) -> Result<String> {
    let s = &get(r, "firmware")?["result"];
    let n = |k: &str| -> Result<u64> { int(s, k) };
    let stacks: Vec<u64> = emulate
        .map(|e| {
            e.values()
                .filter_map(|v| v["result"]["stack_used"].as_u64())
                .collect()
        })
        .unwrap_or_default();
    let (slo, shi) = (
        stacks.iter().copied().min().unwrap_or(0),
        stacks.iter().copied().max().unwrap_or(0),
    );
    let mut out = source(
        "sizes",
        r,
        "`scripts/firmware BOARD` (release, `opt-level = \"s\"`, LTO) and `scripts/build-thumb`; the stack from `cargo xtask figures emulate` (CI fails on 10% growth over `firmware/sizes.txt`, `cargo xtask sizes`)",
    );
    out.push_str("\n\n| firmware | flash | static RAM | stack high-water mark | gwn-runtime's symbols |\n|---|---|---|---|---|\n");
    out.push_str(&format!(
        "| mps2-an386 (QEMU, co-simulation) | {} B | {} B | {}–{} B (over the shipped plans) | {} B |\n",
        thousands(n("mps2-an386 flash")?),
        n("mps2-an386 ram")?,
        thousands(slo),
        thousands(shi),
        thousands(n("mps2-an386 crate.gwn_runtime")?)
    ));
    out.push_str(&format!(
        "| mps2-an386 benchmark (runtime, start-up, one print) | {} B | {} B | - | {} B |\n",
        thousands(n("mps2-an386-bench flash")?),
        n("mps2-an386-bench ram")?,
        thousands(n("mps2-an386-bench crate.gwn_runtime")?)
    ));
    out.push_str(&format!(
        "| stm32f407 (tray and gripper rigs, HAL, bxcan) | {} B | {} B | not measured | {} B |\n",
        thousands(n("stm32f407 flash")?),
        n("stm32f407 ram")?,
        thousands(n("stm32f407 crate.gwn_runtime")?)
    ));
    let flash = n("mps2-an386 flash")?;
    let ram = n("mps2-an386 ram")? + shi;
    let runtime = n("mps2-an386 crate.gwn_runtime")?;
    out.push_str(&format!(
        "\nTargets, for the firmware with signature checks and its two plan slots: QEMU firmware ≤ 64 KiB of flash ({}); static RAM plus stack ≤ 8 KiB ({}: at most {} B over the shipped plans; `cargo xtask sizes` also holds a signed plan uploaded and run); the runtime ≤ 8 KiB ({}: {} B of symbols named `gwn_runtime`, which leaves out what was inlined into the application). The runtime's rlib for `thumbv7em-none-eabihf` (features `tray`, `async`, `gripper`) holds {} bytes of text and read-only data.",
        met(flash <= 64 * 1024),
        met(ram <= 8192),
        thousands(ram),
        met(runtime <= 8192),
        thousands(runtime),
        thousands(n("runtime-rlib")?)
    ));
    Ok(out)
}

fn tray_planning(r: &Records) -> Result<String> {
    let rows = get(r, "four-beams")?["result"]
        .as_array()
        .ok_or("no rows")?
        .clone();
    let mut parts = Vec::new();
    for (row, target) in rows.iter().zip([100.0, 2000.0]) {
        let median = num(row, "median_ms")?;
        parts.push(format!(
            "n = {}: {} ms median, {} worst (target {}: {}; its hull has {} vertices, {} poses, {} tilt classes of which {} kept, {} steps)",
            int(row, "vertices")?,
            ms(median),
            ms(num(row, "worst_ms")?),
            if target < 1000.0 { "100 ms" } else { "2 s" },
            met(median <= target),
            int(row, "hull")?,
            int(row, "poses")?,
            thousands(int(row, "classes")?),
            int(row, "kept")?,
            row["steps"]
        ));
    }
    Ok(format!(
        "{}\n\nTray planning with four beams, the first orientable random star-shaped n-gon in the batch's default tray, 11 plans each: {}.",
        source(
            "tray-planning",
            r,
            "`GWN_BENCH_JSON=FILE cargo bench -p gwn-domains --bench tray`"
        ),
        parts.join("; ")
    ))
}

fn emulate(r: &Records) -> Result<String> {
    let mut rows = Vec::new();
    for (name, rec) in r {
        let v = &rec["result"];
        rows.push((num(v, "seconds")?, name.clone(), int(v, "runs")?));
        if int(v, "successes")? != int(v, "runs")? {
            return Err(format!("{name}: not every emulated run succeeded"));
        }
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = (
        rows.first().ok_or("no runs")?,
        rows.last().ok_or("no runs")?,
    );
    Ok(format!(
        "{}\n\nEmulation (`gwn emulate PLAN TASK`, adversarial nature, every shipped plan): every combination of nature's choices, each run as promised, in {:.2} s ({}, {} runs) to {:.2} s ({}, {} runs) per plan in QEMU, boot included.",
        source("emulate", r, "`gwn emulate PLAN TASK --json` for each of `plans/*.gwn`"),
        lo.0,
        lo.1,
        lo.2,
        hi.0,
        hi.1,
        hi.2
    ))
}

fn vcan(r: &Records) -> Result<String> {
    let rec = get(r, "suite")?;
    let mut s: Vec<f64> = rec["result"]
        .as_array()
        .ok_or("no times")?
        .iter()
        .filter_map(Value::as_f64)
        .collect();
    s.sort_by(f64::total_cmp);
    let (median, worst) = (s[s.len() / 2], s[s.len() - 1]);
    Ok(format!(
        "{}\n\nCAN in the VM: boot and the whole suite in {median:.0} s median, {worst:.0} s worst over {} runs (target: under 3 min, {}).",
        source(
            "vcan",
            r,
            "`tests/vcan/run.sh` once to build what it needs, then three times, timed"
        ),
        s.len(),
        met(worst < 180.0)
    ))
}

/// A record's lines.
fn lines<'a>(r: &'a Records, name: &str) -> Result<Vec<&'a str>> {
    Ok(get(r, name)?["result"]
        .as_array()
        .ok_or_else(|| format!("{name}: no lines"))?
        .iter()
        .filter_map(Value::as_str)
        .collect())
}

fn update(r: &Records) -> Result<String> {
    let mut out = source(
        "update",
        r,
        "`scripts/verifier-choice`, `scripts/verify-bench`, `scripts/upload-times` and `scripts/can-upload-times` (the vcan suite's upload); a 10 KiB table `plans/figures/chain-10k.toml` and `plans/short-tall.toml`, each signed with a fresh key",
    );
    let block = |out: &mut String, head: &str, prefix: &str, rows: Vec<&str>| {
        if !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str(&format!("\n{head}\n\n"));
        for l in rows {
            out.push_str(&format!("    {prefix}{l}\n"));
        }
    };
    block(
        &mut out,
        "The verifiers measured for the controller (each in a firmware that only checks signatures, `firmware/tools/verifier-choice`):",
        "",
        lines(r, "verifiers")?,
    );
    block(
        &mut out,
        "The firmware's own check (salty), Cortex-M4 instructions counted by a TCG plugin:",
        "",
        lines(r, "verify")?,
    );
    let mut uploads = lines(r, "upload")?;
    let can: Vec<String> = lines(r, "can")?
        .into_iter()
        .map(|l| format!("CAN, vcan0 in the VM (gwn upload --can): {l}"))
        .collect();
    uploads.extend(can.iter().map(String::as_str));
    block(&mut out, "Uploads of the 10 KiB plan:", "", uploads);
    Ok(out.trim_end().to_string())
}

fn fuzz(r: &Records) -> Result<String> {
    let rec = get(r, "clean-runs")?;
    let rows = rec["result"].as_object().ok_or("no targets")?;
    let mut parts = Vec::new();
    let mut secs = 0;
    for (t, row) in rows {
        secs = int(row, "seconds")?;
        parts.push(format!("{t} {:.1} M", num(row, "runs")? / 1e6));
    }
    Ok(format!(
        "{}\n\nLongest clean runs: {} inputs, in {secs} s each; no panic, crash or slow input.",
        source("fuzz", r, "`scripts/fuzz 300`"),
        parts.join(", ")
    ))
}
