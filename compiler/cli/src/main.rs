//! `gwn`: plan manipulation tasks as a game with nature, and check and run
//! the plans. One module per command; each parses its arguments (clap) and
//! reaches the task's domain through `gwn_domains::task::Task`.

mod batch;
mod bench;
#[cfg(feature = "can")]
mod can;
mod dot;
mod emulate;
mod explain;
mod image;
mod info;
mod io;
mod keys;
mod nature;
mod plan;
mod plot;
mod simulate;
mod upload;
mod validate;
mod verify;

use clap::{Parser, Subcommand};
use io::{note, Failure, Kind};
use std::process::ExitCode;

const EXIT_HELP: &str =
    "Exit codes: 0 success; 1 bad input or I/O error; 2 no winning strategy exists; \
3 the plan failed verification, or a simulated, emulated, physics or bench run failed; 4 a resource limit was reached (time, memory, nodes or input size: the message names the flag that raises it); 130 interrupted.";

#[derive(Parser)]
#[command(
    name = "gwn",
    version,
    about = "Sensor-based manipulation planning as a game with nature",
    long_about = "Plans manipulation tasks as a game against nature: the robot chooses actions, \
nature chooses sensor readings and action outcomes. A winning strategy reaches a goal whatever \
nature does, in the fewest worst-case steps. `gwn plan` compiles a task file (TOML) to a decision \
table that the gwn runtime executes on a controller or in simulation.",
    after_help = EXIT_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Refuse input files (tasks, plans, SVGs, scripts) larger than this
    /// (exit 4).
    #[arg(long, global = true, value_name = "MIB", default_value_t = gwn_domains::source::DEFAULT_INPUT_LIMIT >> 20)]
    max_input_mib: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Find the optimal winning strategy for TASK and write it as a table.
    #[command(after_help = EXIT_HELP)]
    Plan(plan::Args),
    /// Print a table as readable text; with --task, with names and the
    /// states possible at each node.
    Explain(explain::Args),
    /// How many bits each sensor's reading and each action give about the
    /// state (the paper's section 7), at the initial belief and after each
    /// first action, under the task's probabilities (uniform where it
    /// gives none).
    Info(info::Args),
    /// Check independently that every initial state and every reading nature
    /// may give ends in a goal, within the table's stated depth.
    #[command(after_help = EXIT_HELP)]
    Verify(verify::Args),
    /// Run the table with the runtime's executor on a simulated rig whose
    /// nature is the task model.
    #[command(after_help = EXIT_HELP)]
    Simulate(simulate::Args),
    /// Check the task's mechanics model against the rapier2d physics engine
    /// (squeeze and tray tasks): random squeezes or tilts, then the compiled
    /// plan executed with physics as nature.
    #[command(after_help = EXIT_HELP)]
    Validate(validate::Args),
    /// Draw a task as SVG files in DIR. Squeeze: the part, its diameter
    /// function (finger separation against orientation), its squeeze
    /// function, and the plan graph with each node's orientations. Tray: the
    /// tray with its beams and start poses, and the plan graphs with and
    /// without sensing, each node a small tray holding its states.
    Plot(plot::Args),
    /// Plan many random polygons in a tray, with and without its beams:
    /// the fraction orientable, the plan lengths and the planning time for
    /// each vertex count.
    Batch(batch::Args),
    /// Squeeze planning timed over many random parts (seeded star-shaped
    /// polygons of each size, sensorless and with a sensor): each part is
    /// written as a task, planned by its own gwn plan process and verified;
    /// prints the median and worst wall time per size and writes
    /// bench.json beside the tasks.
    Bench(bench::Args),
    /// Make an ed25519 key pair for signing plans: the secret in FILE
    /// (mode 0600, never printed, never replaced), the public key in
    /// FILE.pub (provision controllers with it: `gwn emulate --key`).
    Keygen(keys::KeygenArgs),
    /// Sign a plan: an envelope holding the signer's key id, a sequence
    /// number (anti-rollback), the board, the table and the signature over
    /// all of them (`gwn_runtime::envelope`).
    Sign(keys::SignArgs),
    /// Upload a plan into a running controller's store (over --serial or
    /// --can, or into the host build of the controller, --emulated): each chunk
    /// acknowledged, the new plan checked in full (signature, sequence,
    /// board, loader, rig) before the controller switches to it. Exit 0
    /// when it runs the plan, 3 when the controller refused it (it runs
    /// the old one).
    #[command(after_help = EXIT_HELP)]
    Upload(upload::Args),
    /// A cell's controller application (the STM32F407's loop), compiled
    /// for the host, on a SocketCAN interface: it names the plan in force
    /// (with --run, runs it on the gripper over the same bus), then takes
    /// plans from `gwn upload --can` into its store (--flash, a file) as a
    /// controller does, checking each in full before it switches, and
    /// after each one put in force, does so again.
    #[cfg(feature = "can")]
    Controller(can::update::ControllerArgs),
    /// Write the strategy as Graphviz (like the paper's Figure 2).
    Dot(dot::Args),
    /// Run the plan on the controller firmware, emulated in QEMU (board
    /// mps2-an386) or compiled for the host (--host), with the host playing
    /// nature from TASK's model over the firmware's serial link. The plan is
    /// loaded into the controller's PLAN region as it is: the firmware
    /// refuses what it cannot run. Exit 0 when every run reached its goal,
    /// 3 on a refusal or a failed run, 1 when a --fault asked for was never
    /// injected.
    #[command(after_help = EXIT_HELP)]
    Emulate(emulate::Args),
    /// Run a squeeze plan on a gripper over a SocketCAN interface (--can
    /// vcan0) with the runtime's gripper rig, the code a controller runs: a
    /// log line per step, then the goal and grasp, or the fault. Exit 0 when
    /// the goal is reached, 3 on a refusal or a fault.
    #[cfg(feature = "can")]
    #[command(after_help = EXIT_HELP)]
    Run(can::run::Args),
    /// Play a parallel-jaw gripper holding TASK's part on a SocketCAN
    /// interface: the squeeze model as nature, encoder readings with noise
    /// within the task's tolerance, and faults on request (--fault).
    #[cfg(feature = "can")]
    GripperSim(can::sim::Args),
}

fn main() -> ExitCode {
    let json = wants_json();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout with 0; a usage error is bad input.
        Err(e) => {
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if json {
                // The error without clap's usage lines, on one line.
                let text = e.render().to_string();
                let head = text.split("\n\nUsage:").next().unwrap_or("");
                let words: Vec<&str> = head.split_whitespace().collect();
                let message = words.join(" ").trim_start_matches("error: ").to_string();
                print_error(None, &Failure::input(message));
            }
            let _ = e.print();
            return ExitCode::from(Kind::Input.code());
        }
    };
    let input = io::Input {
        limit: cli.max_input_mib.saturating_mul(1 << 20),
        deadline: None,
    };
    // An interrupt leaves no temporary file behind.
    let _ = ctrlc::set_handler(move || {
        gwn_domains::files::remove_unfinished();
        if json {
            print_error(None, &Failure::new(Kind::Interrupted, "interrupted".into()));
        }
        note!("gwn: interrupted");
        std::process::exit(Kind::Interrupted.code().into());
    });
    let result = match cli.command {
        Command::Plan(a) => plan::run(a, input),
        Command::Explain(a) => explain::run(a, input),
        Command::Info(a) => info::run(a, input),
        Command::Verify(a) => verify::run(a, input),
        Command::Simulate(a) => simulate::run(a, input),
        Command::Validate(a) => validate::run(a, input),
        Command::Plot(a) => plot::run(a, input),
        Command::Batch(a) => batch::run(a, input),
        Command::Bench(a) => bench::run(a),
        Command::Dot(a) => dot::run(a, input),
        Command::Keygen(a) => keys::keygen(a),
        Command::Upload(a) => upload::run(a, input),
        #[cfg(feature = "can")]
        Command::Controller(a) => can::update::controller(a, input),
        Command::Sign(a) => keys::sign(a, input),
        Command::Emulate(a) => emulate::run(a, input),
        #[cfg(feature = "can")]
        Command::Run(a) => can::run::run(a, input),
        #[cfg(feature = "can")]
        Command::GripperSim(a) => can::sim::run(a, input),
    };
    let report = io::take_report();
    let result = match (result, report) {
        (Ok(()), Some(r)) => io::stdout(format!("{r}\n").as_bytes()),
        (result, _) if !json => result,
        (Err(f), r) => {
            // Nothing more on a stdout its reader closed.
            if !f.message.is_empty() {
                print_error(r.as_deref(), &f);
            }
            Err(f)
        }
        (Ok(()), None) => Ok(()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.message.is_empty() {
                note!("gwn: {}", f.message);
            }
            ExitCode::from(f.code())
        }
    }
}

/// `--json` on the command line (before `--`): failures are reported on
/// stdout too, as JSON. Read from the arguments themselves, so that a usage
/// error is reported so as well.
fn wants_json() -> bool {
    std::env::args_os()
        .skip(1)
        .take_while(|a| a != "--")
        .any(|a| a == "--json")
}

/// Prints `report` (a command's pretty-printed JSON object, if it made one)
/// with an `error` field added, or else `{"error": ...}` alone.
fn print_error(report: Option<&str>, f: &Failure) {
    let at = place(f);
    let error = serde_json::json!({ "error": {
        "message": f.message,
        "file": at.file,
        "line": at.line,
        "column": at.column,
        "exit_code": f.code(),
    }});
    let alone = serde_json::to_string_pretty(&error).unwrap_or_default();
    let text = match report.map(str::trim_end) {
        Some(r) if r.starts_with('{') && r.ends_with('}') && r != "{}" => {
            // The inner lines of `alone` are indented for one level already.
            let inner = &alone[2..alone.len() - 2];
            format!("{},\n{inner}\n}}", r[..r.len() - 1].trim_end())
        }
        _ => alone,
    };
    let _ = io::stdout(format!("{text}\n").as_bytes());
}

/// Where the failure is: as the command said, else from the message: the
/// first `FILE:LINE:COLUMN: ` in it (how task errors read), or a leading
/// `FILE: ` for a file that exists.
fn place(f: &Failure) -> io::At {
    if f.at.file.is_some() {
        return f.at.clone();
    }
    let m = &f.message;
    let mut at = io::At::default();
    for (end, _) in m.match_indices(": ") {
        let token = m[..end].rsplit(char::is_whitespace).next().unwrap_or("");
        let mut parts = token.rsplitn(3, ':');
        if let (Some(c), Some(l), Some(file)) = (parts.next(), parts.next(), parts.next()) {
            if let (Ok(l), Ok(c), false) = (l.parse(), c.parse(), file.is_empty()) {
                at.file = Some(file.to_string());
                at.line = Some(l);
                at.column = Some(c);
                return at;
            }
        }
    }
    if let Some((head, _)) = m.split_once(": ") {
        if !head.contains(char::is_whitespace) && std::path::Path::new(head).exists() {
            at.file = Some(head.to_string());
        }
    }
    at
}
