//! Issue 23: `gwn validate`'s servo flags. Out-of-range acceleration and
//! backlash are refused with exit 1 and a message naming the flag and the
//! value; in range, the plan runs take them.

use assert_cmd::Command;
use std::path::PathBuf;

fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn task() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans/tray-rectangle.toml")
        .display()
        .to_string()
}

fn validate(extra: &[&str]) -> assert_cmd::assert::Assert {
    let t = task();
    let mut args = vec!["validate", &t, "--physics", "--cases", "5"];
    args.extend_from_slice(extra);
    gwn().args(&args).assert()
}

#[test]
fn out_of_range_servo_flags_are_refused() {
    for (flag, value) in [
        ("--servo-accel", "-1"),
        ("--servo-accel", "20000000"),
        ("--servo-backlash-deg", "6"),
        ("--servo-backlash-deg", "-0.5"),
    ] {
        let arg = format!("{flag}={value}");
        let a = validate(&["--plan-trials", "1", &arg]).code(1);
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(
            err.contains(flag) && err.contains(value),
            "{flag} {value}: {err}"
        );
    }
}

/// The rectangle's plan holds with the default servos (accelerating, with
/// backlash) and with servos that neither accelerate nor have backlash.
#[test]
fn the_rectangle_holds_with_accelerating_servos_and_backlash() {
    validate(&["--plan-trials", "10", "--seed", "3"]).success();
    validate(&[
        "--plan-trials",
        "10",
        "--seed",
        "3",
        "--servo-accel",
        "0",
        "--servo-backlash-deg",
        "0",
    ])
    .success();
}
