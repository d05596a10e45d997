//! The firmware footprint against firmware/sizes.txt: flash and static RAM
//! of each board's firmware, gwn-runtime's share of it, and the mps2-an386
//! firmware's measured stack high-water mark (the deepest any shipped plan
//! takes it under `gwn emulate`, and a signed plan uploaded, checked and
//! run). A figure more than 10% above the recorded
//! one fails; smaller figures pass (record them with `--update`). Needs
//! scripts/firmware for both boards and scripts/qemu-setup first.

use crate::run::{self, command, repo, target_dir, Result};
use std::path::{Path, PathBuf};

const RECORD: &str = "firmware/sizes.txt";
const BOARDS: [&str; 2] = ["mps2-an386", "stm32f407"];

/// One figure: board, what ("flash", "ram", "runtime", "stack": bytes;
/// "verify": instructions per signature check of a 10 KiB plan), value.
type Figure = (String, String, u64);

pub fn run(update: bool) -> Result {
    let mut now = Vec::new();
    for board in BOARDS {
        now.extend(build_sizes(board)?);
    }
    now.push(("mps2-an386".into(), "stack".into(), stack_high_water()?));
    now.push(("mps2-an386".into(), "verify".into(), verify_instructions()?));
    if update {
        return write_record(&now);
    }
    let record = read(&repo().join(RECORD))?;
    let mut ok = true;
    for (board, what, value) in &now {
        ok &= compare(&record, board, what, *value);
    }
    targets(&now);
    if ok {
        Ok(())
    } else {
        Err(format!("a firmware figure is over its record in {RECORD}"))
    }
}

/// A board's figures from the `.sizes` file scripts/firmware writes.
fn build_sizes(board: &str) -> Result<Vec<Figure>> {
    let f = target_dir().join(format!("firmware/gwn-{board}.sizes"));
    let text = std::fs::read_to_string(&f)
        .map_err(|e| format!("{}: {e}: run scripts/firmware {board}", f.display()))?;
    let mut out = Vec::new();
    for line in text.lines() {
        let mut w = line.split_whitespace();
        let (Some(key), Some(value)) = (w.next(), w.next()) else {
            continue;
        };
        let what = match key {
            "flash" | "ram" => key,
            "crate.gwn_runtime" => "runtime",
            _ => continue,
        };
        let value = value
            .parse()
            .map_err(|_| format!("{}: {key} {value:?} is not a byte count", f.display()))?;
        out.push((board.to_string(), what.to_string(), value));
    }
    Ok(out)
}

/// The deepest stack any shipped plan takes the QEMU firmware to.
fn stack_high_water() -> Result<u64> {
    let gwn = gwn_binary()?;
    let fw = target_dir().join("firmware/gwn-mps2-an386.elf");
    let qemu = repo().join("target/tools/bin/qemu-system-arm");
    let mut deepest = 0;
    for task in shipped_tasks()? {
        let plan = task.with_extension("gwn");
        if !plan.is_file() {
            continue;
        }
        let mut c = std::process::Command::new(&gwn);
        c.arg("emulate")
            .args([&plan, &task])
            .args(["--json", "--runs", "50", "--qemu"])
            .arg(&qemu)
            .arg("--firmware")
            .arg(&fw);
        let out = run::stdout(&mut c)?;
        let v: serde_json::Value =
            serde_json::from_str(&out).map_err(|e| format!("{}: {e}", run::shown(&c)))?;
        deepest = deepest.max(v["stack_used"].as_u64().unwrap_or(0));
    }
    Ok(deepest.max(signed_upload_stack(&gwn, &fw, &qemu)?))
}

/// Cortex-M4 instructions to check the signature of a 10 KiB plan
/// (scripts/verify-bench on plans/figures/chain-10k.toml).
fn verify_instructions() -> Result<u64> {
    let gwn = gwn_binary()?;
    let mut c = command("scripts/verify-bench", &["plans/figures/chain-10k.toml"]);
    c.env("GWN", &gwn);
    let out = run::stdout(&mut c)?;
    out.split_whitespace()
        .find_map(|w| w.parse::<u64>().ok())
        .ok_or_else(|| format!("scripts/verify-bench printed no count: {out}"))
}

/// The stack a signed plan takes the QEMU firmware to: uploaded over the
/// link, its signature checked, then run.
fn signed_upload_stack(gwn: &Path, fw: &Path, qemu: &Path) -> Result<u64> {
    let dir = std::env::temp_dir().join(format!("gwn-sizes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let key = dir.join("key");
    let _ = std::fs::remove_file(&key);
    let signed = dir.join("plan.signed");
    let task = repo().join("plans/tray-beam-calibrate.toml");
    run::stdout(
        std::process::Command::new(gwn)
            .arg("keygen")
            .arg("-o")
            .arg(&key),
    )?;
    let mut sign = std::process::Command::new(gwn);
    sign.arg("plan")
        .arg(&task)
        .arg("-o")
        .arg(&signed)
        .arg("--sign")
        .arg(&key);
    run::stdout(&mut sign)?;
    let mut c = std::process::Command::new(gwn);
    c.arg("emulate")
        .args([&signed, &task])
        .args(["--json", "--runs", "20", "--upload", "--key"])
        .arg(dir.join("key.pub"))
        .arg("--qemu")
        .arg(qemu)
        .arg("--firmware")
        .arg(fw);
    let out = run::stdout(&mut c)?;
    let _ = std::fs::remove_dir_all(&dir);
    let v: serde_json::Value =
        serde_json::from_str(&out).map_err(|e| format!("{}: {e}", run::shown(&c)))?;
    v["stack_used"]
        .as_u64()
        .ok_or_else(|| format!("{}: no stack_used in {out}", run::shown(&c)))
}

/// `plans/*.toml`, sorted as the shell lists them.
pub fn shipped_tasks() -> Result<Vec<PathBuf>> {
    let dir = repo().join("plans");
    let mut tasks: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.strip_prefix(repo()).map_or(p.clone(), Path::to_path_buf))
        .collect();
    tasks.sort();
    Ok(tasks)
}

/// `$GWN`, else the debug build of gwn (built when missing).
fn gwn_binary() -> Result<PathBuf> {
    if let Some(g) = std::env::var_os("GWN") {
        return Ok(g.into());
    }
    let gwn = target_dir().join("debug/gwn");
    if !gwn.is_file() {
        run::status(&mut command("cargo", &["build", "-q", "-p", "gwn-cli"]))?;
    }
    Ok(gwn)
}

fn read(path: &Path) -> Result<Vec<Figure>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        let figure = match w.as_slice() {
            [board, what, value] => value
                .parse()
                .ok()
                .map(|v| (board.to_string(), what.to_string(), v)),
            _ => None,
        };
        let figure = figure.ok_or_else(|| {
            format!(
                "{}:{}: {line:?} is not \"BOARD WHAT BYTES\"",
                path.display(),
                i + 1
            )
        })?;
        out.push(figure);
    }
    Ok(out)
}

fn write_record(now: &[Figure]) -> Result {
    let mut text = String::from(
        "# Firmware footprint in bytes that CI holds to (cargo xtask sizes): a figure\n\
         # more than 10% above its line here fails. Update with cargo xtask sizes --update.\n\
         # verify: Cortex-M4 instructions to check a 10 KiB plan's signature.\n",
    );
    for (board, what, value) in now {
        text.push_str(&format!("{board} {what} {value}\n"));
    }
    let path = repo().join(RECORD);
    std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("sizes: wrote {RECORD}");
    print!("{text}");
    Ok(())
}

/// Prints one figure against its record; false when it is missing or more
/// than 10% over.
fn compare(record: &[Figure], board: &str, what: &str, value: u64) -> bool {
    let Some(&(_, _, old)) = record.iter().find(|(b, w, _)| b == board && w == what) else {
        println!("sizes: {board} {what} = {value} has no recorded figure in {RECORD}");
        return false;
    };
    let over = value * 10 > old * 11;
    let verdict = if over {
        format!("FAILED (more than 10% over {old})")
    } else {
        "ok".into()
    };
    let unit = if what == "verify" {
        "instructions"
    } else {
        "bytes"
    };
    println!("{board:<11} {what:<8} {value:>7} {unit} (recorded {old:>7}) {verdict}");
    !over
}

/// The footprint targets of the QEMU firmware, with its signature checks
/// and its plan store, judged from the figures.
fn targets(now: &[Figure]) {
    let get = |what: &str| {
        now.iter()
            .find(|(b, w, _)| b == "mps2-an386" && w == what)
            .map_or(0, |f| f.2)
    };
    let judge = |met: bool| if met { "met" } else { "MISSED" };
    let (flash, ram, stack, runtime) = (get("flash"), get("ram"), get("stack"), get("runtime"));
    println!(
        "targets: QEMU firmware flash {flash} <= 65536: {}; static RAM + stack {} <= 8192: {}; \
         gwn-runtime symbols {runtime} <= 8192: {}",
        judge(flash <= 65536),
        ram + stack,
        judge(ram + stack <= 8192),
        judge(runtime <= 8192)
    );
}
