//! `cargo xtask`: the project's workflow where it is Rust's (the rtic
//! convention). Bash keeps what it is good at: apt, QEMU and the VM
//! (scripts/setup, scripts/qemu-setup, tests/vcan/run.sh), and the two
//! commands of the README stay `scripts/demo` and `scripts/test` (which
//! runs `cargo xtask test`).

mod figures;
mod json;
mod record;
mod run;
mod sizes;
mod test;

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask COMMAND

Commands:
  test                  the whole test suite (what scripts/test runs): every
                        crate's tests, the Cortex-M builds, the emulation
                        tests in QEMU, the firmware sizes, a fuzzing smoke
                        and the CAN tests on vcan0 in a VM; ends with the
                        line \"tests: N passed, M failed\"
  sizes [--update]      the firmware footprint against firmware/sizes.txt:
                        a figure more than 10% over its record fails;
                        --update records the figures (needs scripts/firmware
                        for both boards and scripts/qemu-setup first)
  figures [GROUP[/NAME]...]
                        regenerates the README's measured figures (records in
                        docs/figures/GROUP/, then the README's blocks); no
                        GROUP: every group, about an hour
  help                  this text

Exit codes: 0 success; 1 a step failed or bad usage.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (command, rest) = match args.split_first() {
        Some((c, rest)) => (c.as_str(), rest),
        None => ("help", &[][..]),
    };
    run::setup_env();
    let result = match command {
        "test" if rest.is_empty() => test::run(),
        "sizes" => match rest {
            [] => sizes::run(false),
            [u] if u == "--update" => sizes::run(true),
            _ => Err(usage("sizes takes only --update")),
        },
        "figures" => figures::run(rest),
        "help" | "-h" | "--help" => {
            println!("{HELP}");
            Ok(())
        }
        _ => Err(usage(&format!("no command {:?}", args.join(" ")))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

fn usage(what: &str) -> String {
    format!("{what} (cargo xtask help lists the commands)")
}
