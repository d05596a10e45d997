//! The test suite (`scripts/test`): every crate's tests; the runtime's
//! Cortex-M build; both boards' firmware (and the tray-only variant of the
//! QEMU board); the emulation tests on the mps2-an386 firmware in QEMU; the
//! firmware footprint against firmware/sizes.txt; a 10 s fuzzing smoke per
//! target (scripts/fuzz); the CAN tests on vcan0 in a VM
//! (tests/vcan/run.sh). A failing step does not stop the others. Ends with
//! one line "tests: N passed, M failed" summed over all test binaries.

use crate::run::{self, command, Result};

/// Passed and failed tests, from the lines test binaries print.
#[derive(Default)]
struct Tally {
    passed: u64,
    failed: u64,
}

impl Tally {
    /// Counts `test result: ok. 5 passed; 0 failed; ...` and the vcan
    /// suite's `vcan: suite: 23 passed, 0 failed`.
    fn see(&mut self, line: &str) {
        let words: Vec<&str> = line.split_whitespace().collect();
        let at = match words.as_slice() {
            ["test", "result:", ..] => 3,
            ["vcan:", "suite:", ..] => 2,
            _ => return,
        };
        let number = |i: usize| {
            words
                .get(i)
                .and_then(|w| w.trim_end_matches([';', ',']).parse::<u64>().ok())
                .unwrap_or(0)
        };
        self.passed += number(at);
        self.failed += number(at + 2);
    }
}

/// The suite's state: the tally and whether every step passed.
#[derive(Default)]
struct Suite {
    tally: Tally,
    ok: bool,
}

impl Suite {
    /// A step whose test counts join the tally.
    fn counted(&mut self, program: &str, args: &[&str]) {
        let tally = &mut self.tally;
        match run::tee(&mut command(program, args), &mut |l| tally.see(l)) {
            Ok(true) => {}
            Ok(false) => self.ok = false,
            Err(e) => self.fail(&e),
        }
    }

    /// A step shown as `== COMMAND`.
    fn step(&mut self, program: &str, args: &[&str]) {
        let mut c = command(program, args);
        println!("== {}", run::shown(&c));
        if let Err(e) = run::status(&mut c) {
            self.fail(&e);
        }
    }

    fn fail(&mut self, e: &str) {
        eprintln!("xtask: {e}");
        self.ok = false;
    }
}

pub fn run() -> Result {
    let mut s = Suite {
        ok: true,
        ..Suite::default()
    };
    s.counted("cargo", &["test", "--workspace", "--no-fail-fast"]);
    // The runtime as a controller without stochastic leaves (no `hopeful`).
    s.counted(
        "cargo",
        &["test", "-p", "gwn-runtime", "--no-default-features"],
    );
    if let Err(e) = planner_stays_small() {
        s.fail(&e);
    }
    s.step("scripts/build-thumb", &[]);
    s.step("scripts/firmware", &["mps2-an386"]);
    s.step(
        "scripts/firmware",
        &[
            "mps2-an386",
            "--variant",
            "tray-only",
            "--no-default-features",
            "--features",
            "tray",
        ],
    );
    s.step("scripts/firmware", &["stm32f407"]);
    s.step("scripts/qemu-setup", &[]);
    s.step("firmware/tools/selftest.py", &[]);
    // The same emulation and update cases as `cargo test`, on the firmware
    // in QEMU, and a power cut mid-update there.
    s.counted(
        "cargo",
        &[
            "test",
            "-p",
            "gwn-cli",
            "--test",
            "emulate",
            "--test",
            "update",
            "--",
            "--ignored",
        ],
    );
    println!("== cargo xtask sizes");
    if let Err(e) = crate::sizes::run(false) {
        s.fail(&e);
    }
    // A short smoke of the fuzzers (the loader, the task parsers, the SVG
    // reader), 10 s each.
    s.step("scripts/fuzz", &["10"]);
    // The CAN tests on a real vcan0, in a VM (its console has CRs).
    s.counted("tests/vcan/run.sh", &[]);
    println!(
        "tests: {} passed, {} failed",
        s.tally.passed, s.tally.failed
    );
    if s.ok {
        Ok(())
    } else {
        Err("a step of the suite failed (see above)".into())
    }
}

/// The planner core stays free of the physics engine and the CLI's crates.
fn planner_stays_small() -> Result {
    let mut c = command(
        "cargo",
        &[
            "tree",
            "-q",
            "-p",
            "gwn-planner",
            "-e",
            "normal",
            "--prefix",
            "none",
        ],
    );
    let tree = run::stdout(&mut c)?;
    let heavy: Vec<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| ["rapier2d", "clap", "indicatif"].contains(name))
        .collect();
    if heavy.is_empty() {
        Ok(())
    } else {
        Err(format!("gwn-planner depends on {}", heavy.join(", ")))
    }
}

#[cfg(test)]
mod tests {
    use super::Tally;

    #[test]
    fn tally_reads_test_results_and_the_vcan_suite() {
        let mut t = Tally::default();
        t.see("test result: ok. 5 passed; 0 failed; 1 ignored; 0 measured; 0 filtered out; finished in 0.01s");
        t.see("test result: FAILED. 2 passed; 3 failed; 0 ignored");
        t.see("vcan: suite: 23 passed, 1 failed");
        t.see("running 5 tests");
        assert_eq!((t.passed, t.failed), (30, 4));
    }
}
