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
