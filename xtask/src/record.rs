//! One figure record, docs/figures/GROUP/NAME.json: `{group, name,
//! command, tasks, date, result}`, the result read from what the command
//! printed in the way its kind says.

use crate::run::Result;
use serde_json::{json, Map, Value};

/// How a command's output reads.
#[derive(Clone, Copy)]
pub enum Kind {
    /// A gwn `--json` report or a benchmark's JSON.
    Json,
    /// scripts/bench-executor or scripts/firmware-bench lines
    /// "PLAN: N ... per step (S steps)".
    PerStep,
    /// "KEY VALUE" lines.
    Sizes,
    /// scripts/fuzz's summary lines.
    Fuzz,
    /// One number per line.
    Seconds,
    /// The lines a script prints, as they are (blank ones left out).
    Lines,
}

pub fn result(kind: Kind, text: &str) -> Result<Value> {
    match kind {
        Kind::Json => serde_json::from_str(text).map_err(|e| format!("not JSON: {e}")),
        Kind::PerStep => Ok(per_step(text)),
        Kind::Sizes => Ok(sizes(text)),
        Kind::Fuzz => fuzz(text),
        Kind::Lines => Ok(Value::Array(
            text.lines()
                .map(str::trim_end)
                .filter(|l| !l.is_empty())
                .map(|l| json!(l))
                .collect(),
        )),
        Kind::Seconds => text
            .split_whitespace()
            .map(|w| {
                w.parse::<f64>()
                    .map(|f| json!(f))
                    .map_err(|_| format!("{w:?} is not a number of seconds"))
            })
            .collect::<Result<Vec<_>>>()
            .map(Value::Array),
    }
}

fn per_step(text: &str) -> Value {
    let mut rows = Map::new();
    for line in text.lines() {
        let Some((plan, rest)) = line.split_once(": ") else {
            continue;
        };
        let instructions = rest.split(' ').next().and_then(|n| n.parse::<u64>().ok());
        let steps = rest
            .rfind("per step (")
            .map(|at| &rest[at + "per step (".len()..])
            .and_then(|s| {
                s.strip_suffix(" steps)")
                    .or(s.split_once(" steps)").map(|p| p.0))
            })
            .and_then(|n| n.parse::<u64>().ok());
        if let (false, Some(i), Some(s)) = (plan.contains(char::is_whitespace), instructions, steps)
        {
            rows.insert(plan.into(), json!({"instructions": i, "steps": s}));
        }
    }
    Value::Object(rows)
}

fn sizes(text: &str) -> Value {
    let mut rows = Map::new();
    for line in text.lines() {
        let parts: Vec<&str> = line.split_whitespace().collect();
        if let [key @ .., last] = parts.as_slice() {
            if let (false, Ok(v)) = (key.is_empty(), last.parse::<i64>()) {
                rows.insert(key.join(" "), json!(v));
            }
        }
    }
    Value::Object(rows)
}

fn fuzz(text: &str) -> Result<Value> {
    let mut rows = Map::new();
    for line in text.lines() {
        let Some((target, rest)) = line.strip_prefix("fuzz: ").and_then(|l| l.split_once(": "))
        else {
            continue;
        };
        if rest.starts_with("FAILED") {
            return Err(format!("a fuzz target failed: {line}"));
        }
        let w: Vec<&str> = rest.split(' ').collect();
        if let ["clean,", runs, "runs", "in", secs, "s", ..] = w.as_slice() {
            if let (Ok(r), Ok(s)) = (runs.parse::<u64>(), secs.parse::<u64>()) {
                rows.insert(target.into(), json!({"runs": r, "seconds": s}));
            }
        }
    }
    Ok(Value::Object(rows))
}

/// Nothing to record: what Python's `not result` says.
pub fn empty(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::Bool(b) => !b,
        Value::Number(n) => n.as_f64() == Some(0.0),
        Value::String(s) => s.is_empty(),
        Value::Array(a) => a.is_empty(),
        Value::Object(o) => o.is_empty(),
    }
}

/// The whole record.
pub fn record(group: &str, name: &str, command: &str, tasks: &str, result: Value) -> Value {
    json!({
        "group": group,
        "name": name,
        "command": command,
        "tasks": tasks.split_whitespace().collect::<Vec<_>>(),
        "date": today(),
        "result": result,
    })
}

/// Today's date (UTC), as YYYY-MM-DD.
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil(i64::try_from(secs / 86_400).unwrap_or(0));
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date `days` after 1970-01-01 (H. Hinnant's
/// `civil_from_days`).
fn civil(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_from_days() {
        assert_eq!(civil(0), (1970, 1, 1));
        assert_eq!(civil(11_016), (2000, 2, 29));
        assert_eq!(civil(20_805), (2026, 12, 18));
    }

    #[test]
    fn outputs_read_by_kind() {
        let per = result(
            Kind::PerStep,
            "plans/a.gwn: 120 instructions per step (4 steps)\nnoise\n",
        )
        .unwrap();
        assert_eq!(
            per,
            json!({"plans/a.gwn": {"instructions": 120, "steps": 4}})
        );
        let s = result(
            Kind::Sizes,
            "mps2-an386 flash 18456\nruntime-rlib 3000\nx\n",
        )
        .unwrap();
        assert_eq!(s, json!({"mps2-an386 flash": 18456, "runtime-rlib": 3000}));
        let f = result(Kind::Fuzz, "fuzz: plan: clean, 1234 runs in 300 s\n").unwrap();
        assert_eq!(f, json!({"plan": {"runs": 1234, "seconds": 300}}));
        assert!(result(Kind::Fuzz, "fuzz: svg: FAILED after 3 s\n").is_err());
        assert_eq!(
            result(Kind::Seconds, "12\n13.5\n").unwrap(),
            json!([12.0, 13.5])
        );
        assert!(empty(&result(Kind::Sizes, "nothing here").unwrap()));
    }
}
