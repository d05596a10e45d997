//! `gwn info`: the bits a sensor's reading gives and the entropy an action
//! leaves, against figures worked out by hand, and the squeeze sensor's
//! sweep over bins and tolerance.

use assert_cmd::Command;
use std::path::PathBuf;

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn task(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name)
        .display()
        .to_string()
}

fn info(name: &str, extra: &[&str]) -> serde_json::Value {
    let a = gwn()
        .args(["info", &task(name), "--json"])
        .args(extra)
        .assert()
        .success();
    serde_json::from_slice(&a.get_output().stdout).unwrap()
}

fn h(ps: &[f64]) -> f64 {
    ps.iter().filter(|p| **p > 0.0).map(|p| -p * p.log2()).sum()
}

/// short-tall-noisy: SHORT or TALL at 1/2 each; the beam reads 1 only for
/// SHORT, 9 times in 10. P(0) = 0.55, and a 0 leaves (1/11, 10/11).
#[test]
fn the_noisy_beam_gives_what_bayes_says() {
    let v = info("short-tall-noisy.toml", &[]);
    assert_eq!(v["entropy_bits"], 1.0);
    let beam = &v["sensors"][0];
    assert_eq!(beam["name"], "BEAM");
    let want = 1.0 - 0.55 * h(&[1.0 / 11.0, 10.0 / 11.0]);
    assert!(
        (beam["bits"].as_f64().unwrap() - want).abs() < 1e-12,
        "{beam}"
    );
    let rotate = &v["actions"][0];
    assert_eq!(rotate["name"], "ROTATE");
    assert!(rotate["gained_bits"].as_f64().unwrap().abs() < 1e-12);
}

/// cam-dial's SLAM leaves the dial at one of two detents: 3 bits to 1.
#[test]
fn an_action_that_funnels_gains_its_bits() {
    let v = info("cam-dial.toml", &[]);
    let slam = v["actions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == "SLAM")
        .unwrap();
    assert!(
        (slam["gained_bits"].as_f64().unwrap() - 2.0).abs() < 1e-12,
        "{slam}"
    );
}

/// A squeeze sensor with no tolerance gives more bits with more bins, up
/// to the entropy the first squeeze leaves; a wide tolerance gives fewer.
#[test]
fn the_squeeze_sensor_sweep_grows_with_bins_and_falls_with_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let v = info(
        "squeeze-sensing.toml",
        &["--plot", dir.path().to_str().unwrap()],
    );
    let after = v["actions"][0]["entropy_bits"].as_f64().unwrap();
    let sweep = v["sweep"].as_array().unwrap();
    let bits = |bins: u64, tol: f64| {
        sweep
            .iter()
            .find(|p| p["bins"] == bins && p["tolerance_mm"].as_f64() == Some(tol))
            .unwrap()["bits"]
            .as_f64()
            .unwrap()
    };
    let exact: Vec<f64> = [2, 4, 8, 16, 32, 64]
        .iter()
        .map(|b| bits(*b, 0.0))
        .collect();
    assert!(exact.windows(2).all(|w| w[0] <= w[1] + 1e-12), "{exact:?}");
    assert!(exact.iter().all(|b| *b <= after + 1e-9));
    assert!(bits(64, 2.0) < bits(64, 0.0));
    let svg = std::fs::read_to_string(dir.path().join("bits.svg")).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 5);
}

/// `gwn explain --info` on the shipped chance plan: the root's sensing
/// gains what `gwn info` says the beam gives, and the ends' probabilities
/// add up to 1.
#[test]
fn explain_info_follows_the_probabilities_through_the_plan() {
    let a = gwn()
        .args([
            "explain",
            &task("short-tall-noisy.chance-0.97.gwn"),
            "--task",
            &task("short-tall-noisy.toml"),
            "--info",
        ])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    let beam = info("short-tall-noisy.toml", &[])["sensors"][0]["bits"]
        .as_f64()
        .unwrap();
    assert!(
        text.contains(&format!(
            "n0  p 1.0000, entropy 1.0000 bits, gains {beam:.4} bits"
        )),
        "{text}"
    );
    let ends: f64 = text
        .lines()
        .filter(|l| l.starts_with('n') && l.contains("  p ") && !l.contains("gains"))
        .map(|l| l.split("  p ").nth(1).unwrap()[..6].parse::<f64>().unwrap())
        .sum();
    assert!((ends - 1.0).abs() < 1e-3, "{ends}\n{text}");
}
