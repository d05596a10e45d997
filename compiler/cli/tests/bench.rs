//! `gwn bench`: random squeeze tasks written, planned, verified and
//! summarised, with the JSON the README lists.

use assert_cmd::Command;

#[test]
fn bench_plans_and_verifies_every_part() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let a = Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(["bench", "--sizes", "8,40", "--parts", "3", "--bins", "4"])
        .args(["--friction", "0.05", "--json", "--out"])
        .arg(&out)
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(v, file, "bench.json is the report");
    assert_eq!(v["friction"], 0.05);
    let rows = v["rows"].as_array().unwrap();
    // Two sizes, each sensorless and with the sensor.
    assert_eq!(rows.len(), 4);
    for r in rows {
        assert_eq!(r["parts"], 3, "{r}");
        assert_eq!(r["verified"], 3, "{r}");
        assert_eq!(r["timed_out"], 0, "{r}");
        assert!(r["median_wall_ms"].as_f64().unwrap() <= r["worst_wall_ms"].as_f64().unwrap());
    }
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    for r in runs {
        let task = out.join(format!("{}.toml", r["task"].as_str().unwrap()));
        assert!(task.exists(), "{}", task.display());
        assert!(r["steps"].as_u64().unwrap() >= 1, "{r}");
        assert!(r["method"].is_string(), "{r}");
    }
}

/// `--csv-outline` writes each part beside its task and plans the same
/// table as the task's own vertices; `--angle-error-deg` goes into every
/// task, and beyond its range is refused.
#[test]
fn bench_writes_csv_outlines_and_the_wrists_error() {
    let dir = tempfile::tempdir().unwrap();
    let bench = |out: &std::path::Path, extra: &[&str]| {
        let a = Command::new(env!("CARGO_BIN_EXE_gwn"))
            .args(["bench", "--sizes", "30", "--parts", "2", "--bins", "0"])
            .args(["--angle-error-deg", "0.1", "--json", "--out"])
            .arg(out)
            .args(extra)
            .assert()
            .success();
        serde_json::from_slice::<serde_json::Value>(&a.get_output().stdout).unwrap()
    };
    let (csv, toml) = (dir.path().join("csv"), dir.path().join("toml"));
    let v = bench(&csv, &["--csv-outline"]);
    bench(&toml, &[]);
    assert_eq!(v["angle_error_deg"], 0.1);
    assert_eq!(v["csv_outline"], true);
    for k in 0..2 {
        let task = std::fs::read_to_string(csv.join(format!("n30-p{k}.toml"))).unwrap();
        assert!(
            task.contains(&format!("outline = \"n30-p{k}.csv\"")),
            "{task}"
        );
        assert!(task.contains("angle_error_deg = 0.1"), "{task}");
        assert!(!task.contains("vertices"), "{task}");
        let lines = std::fs::read_to_string(csv.join(format!("n30-p{k}.csv"))).unwrap();
        assert_eq!(lines.lines().count(), 30);
        let plan = |d: &std::path::Path| std::fs::read(d.join(format!("n30-p{k}.gwn"))).unwrap();
        assert_eq!(
            plan(&csv),
            plan(&toml),
            "part {k}: the same plan either way"
        );
    }
    let a = Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(["bench", "--angle-error-deg", "1.5", "--out"])
        .arg(dir.path().join("x"))
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("--angle-error-deg 1.5: use 0 to 1"), "{err}");
}
