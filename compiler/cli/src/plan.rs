//! `gwn plan`: search for the optimal strategy and write it as a table.

use crate::image::{self, Base, Format};
use crate::io::{json, note, outln, write, Failure, Input};
use gwn_domains::task::Task;
use gwn_planner::compile::{CompileError, Compiled, Summary};
use gwn_planner::encode::EncodeError;
use gwn_planner::limits::Deadline;
use gwn_planner::search;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// Task file (TOML).
    task: PathBuf,
    /// Where to write the table: a file (replaced atomically, never the
    /// task file), a device, or `-` for stdout.
    #[arg(short, long)]
    output: PathBuf,
    /// bin: the table as it is; hex: Intel HEX at the PLAN address (for
    /// probe-rs download, or QEMU's loader device).
    #[arg(long, value_enum, default_value_t = Format::Bin)]
    format: Format,
    /// The PLAN address: a board (mps2-an386, stm32f407) or an address
    /// (0x08080000). Default: mps2-an386's, 0x00030000. The plan must fit
    /// a plan slot of the board's region (docs/updates.md).
    #[arg(long, value_name = "ADDR|BOARD")]
    base: Option<String>,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    json: bool,
    /// Give up beyond this many belief nodes (exit 4).
    #[arg(long, default_value_t = search::Options::default().max_nodes)]
    max_nodes: usize,
    /// Give up after this many seconds of planning (exit 4).
    #[arg(long, value_name = "SECS", default_value_t = 600.0)]
    time_limit: f64,
    /// Give up when the process holds more than this much memory, or
    /// would (exit 4). The default suits a 24 GB machine running two plans.
    #[arg(long, value_name = "MIB", default_value_t = 8192)]
    memory_limit: u64,
    /// Plan without the task's sensors (a sensorless plan, like the
    /// paper's Figure 7, top).
    #[arg(long)]
    no_sensing: bool,
    /// What the plan is judged by: worst (the fewest worst-case steps),
    /// expected (the least expected steps among plans that always reach a
    /// goal), within:K (the highest probability of ending in the claimed
    /// goal in at most K steps) or chance:P (the fewest worst-case steps
    /// among plans that end in their goal with probability P or more).
    /// Probabilities come from the task, uniform where it gives none.
    #[arg(long, value_name = "OBJ", default_value = "worst")]
    objective: gwn_planner::objective::Objective,
    /// Plans of at most D steps (worst case). For expected the default is
    /// the worst-case optimum plus 2; for chance, 16 or the worst-case
    /// optimum.
    #[arg(long, value_name = "D")]
    max_depth: Option<u32>,
    /// Sign the plan with this secret key (from `gwn keygen`): the output
    /// is the signed envelope (`gwn sign`), with --sequence and --board.
    #[arg(long, value_name = "KEY")]
    sign: Option<PathBuf>,
    #[command(flatten)]
    seal: crate::keys::SealArgs,
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let to_stdout = a.output.as_os_str() == "-";
    if to_stdout && a.json {
        return Err(Failure::input(
            "--json and -o - both write to stdout: give -o a file".into(),
        ));
    }
    let base = image::base(a.base.as_deref())?;
    if !(a.time_limit > 0.0 && a.time_limit <= 1e7) {
        return Err(Failure::input(format!(
            "--time-limit {}: give seconds, more than 0",
            a.time_limit
        )));
    }
    let start = Instant::now();
    let deadline = Deadline::after(start, a.time_limit);
    // The limit covers reading and checking the task, too.
    let input = Input {
        deadline: Some(deadline),
        ..input
    };
    let key = match &a.sign {
        Some(k) => Some(crate::keys::read_secret(k, input)?),
        None => None,
    };
    let t = input.task(&a.task)?;
    let mut compiled = compile(&a, &*t, deadline, start)?;
    check(&*t, &mut compiled, &a.task)?;
    let s = &compiled.summary;
    if let Some(table) = &compiled.table {
        let signed;
        let bytes = match &key {
            Some(k) => {
                signed = crate::keys::seal(table, k, &a.seal)?;
                &signed
            }
            None => table,
        };
        write(
            &a.output,
            &image::image(bytes, a.format, &base)?,
            &[&a.task],
        )?;
    }
    if a.json {
        json(s)?;
    } else if s.solvable {
        let text = lines(&a, s, &base).join("\n");
        // With the table on stdout, the summary goes to stderr.
        if to_stdout {
            note!("{text}");
        } else {
            outln!("{text}")?;
        }
    }
    match &s.reason {
        None => Ok(()),
        Some(why) => Err(Failure::no_strategy(format!(
            "no winning strategy for {}: {why}",
            s.task
        ))),
    }
}

/// The search, with a progress line a second at most; its failures as
/// exit codes (the search's limits are resource limits).
fn compile(
    a: &Args,
    t: &dyn Task,
    deadline: Deadline,
    start: Instant,
) -> Result<Compiled, Failure> {
    let options = search::Options {
        max_nodes: a.max_nodes,
        sensing: !a.no_sensing,
        objective: a.objective,
        bound: a.max_depth,
        time_limit: Some(deadline),
        memory_limit: Some(
            usize::try_from(a.memory_limit.saturating_mul(1 << 20)).unwrap_or(usize::MAX),
        ),
    };
    let mut shown = start;
    t.compile(&options, &mut |s| {
        if shown.elapsed() >= Duration::from_secs(1) {
            shown = Instant::now();
            note!(
                "gwn: searching: {} belief nodes, {} expanded, {:.0} s",
                s.belief_nodes,
                s.expansions,
                start.elapsed().as_secs_f64()
            );
        }
    })
    .map_err(|e| match e {
        CompileError::Search(e) => Failure::limit(format!("{}: {e}", a.task.display())),
        e @ CompileError::Encode(EncodeError::TooLarge(_)) => Failure::limit(format!(
            "{}: {e} (a smaller task, or fewer bins, plans smaller)",
            a.task.display()
        )),
        e => Failure::input(format!("{}: {e}", a.task.display())),
    })
}

/// The summary of a plan found, as printed.
fn lines(a: &Args, s: &Summary, base: &Base) -> Vec<String> {
    let mut lines = Vec::new();
    let st = &s.stats;
    let placed = match a.format {
        Format::Bin => String::new(),
        Format::Hex => format!(" (Intel HEX at {:#010x})", base.address),
    };
    let proof = match (s.proven_shortest, s.lower_bound) {
        (true, _) => String::new(),
        (false, Some(l)) => format!(" (not proven shortest: at least {l})"),
        (false, None) => " (not proven shortest)".into(),
    };
    lines.push(format!(
        "{}: worst case {} steps{proof}; {} table nodes, {} bytes, plan id {} -> {}{placed}",
        s.task,
        s.worst_case_steps.unwrap_or(0),
        s.table_nodes,
        s.table_bytes,
        s.plan_id.as_deref().unwrap_or("-"),
        if a.output.as_os_str() == "-" {
            "stdout".into()
        } else {
            a.output.display().to_string()
        }
    ));
    lines.push(format!(
        "{}: {} belief nodes ({} expanded, {} in a goal), {} action and {} sensing arcs kept, \
{} dominated or idle actions pruned, {} uninformative sensings skipped, {} subsumed by a smaller node, {:.2} ms",
        s.method, st.belief_nodes, st.expansions, st.goal_nodes, st.action_arcs, st.sensing_arcs, st.pruned_actions, st.skipped_sensings, st.subsumed, s.plan_ms
    ));
    if let (Some(p), Some(e)) = (s.success_probability, s.expected_steps) {
        let within = s
            .depth_bound
            .map_or(String::new(), |d| format!(", optimal within {d} steps"));
        lines.push(format!(
            "objective {}: success probability {p:.6}, expected steps {e:.6}{within}; prior entropy {:.4} bits",
            s.objective,
            s.entropy_bits.unwrap_or(0.0)
        ));
    }
    for d in &s.probability_defaults {
        lines.push(format!("probabilities not given, {d}"));
    }
    if !s.parts.is_empty() {
        lines.push(format!("parts told apart: {}", s.parts.join(", ")));
    }
    lines.extend(s.notes.iter().cloned());
    for r in &s.rejected {
        lines.push(format!(
            "the {} plan was set aside ({}); {} planned it instead",
            r.method,
            summary_of(&r.problems),
            s.method
        ));
    }
    if !st.confusing.is_empty() {
        let kinds: Vec<String> = st
            .confusing
            .iter()
            .map(|(kind, n)| format!("{n} {}", kind.replace('_', "-")))
            .collect();
        lines.push(format!("confusing results pruned: {}", kinds.join(", ")));
    }
    lines
}

/// The rule of `gwn plan`: a table is written only once the domain's
/// independent check (`gwn verify`) passes it. Domains that check their
/// own candidates (squeeze, trying another method on failure) mark the
/// table checked; the others are checked here.
fn check(
    t: &dyn gwn_domains::task::Task,
    c: &mut gwn_planner::compile::Compiled,
    task: &Path,
) -> Result<(), Failure> {
    let Some(table) = &c.table else { return Ok(()) };
    if !c.summary.checked && c.summary.rejected.is_empty() {
        let plan = gwn_runtime::Plan::parse(table).map_err(|e| {
            Failure::failed(format!("{}: the table does not load: {e}", task.display()))
        })?;
        let (v, _) = t.verify(&plan);
        if v.ok {
            c.summary.checked = true;
        } else {
            c.summary.rejected.push(gwn_planner::compile::Rejected {
                method: c.summary.method,
                problems: v.problems,
            });
        }
    }
    if c.summary.checked {
        return Ok(());
    }
    let mut lines = vec![format!(
        "{}: no plan written: every plan found fails the independent check (gwn verify)",
        task.display()
    )];
    for r in &c.summary.rejected {
        lines.push(format!("the {} plan:", r.method));
        lines.extend(
            r.problems
                .iter()
                .take(10)
                .map(|p| format!("  problem: {p}")),
        );
        if r.problems.len() > 10 {
            lines.push(format!("  and {} more problems", r.problems.len() - 10));
        }
    }
    Err(Failure::failed(lines.join("\n")))
}

/// "N problems: the first", for one line.
fn summary_of(problems: &[String]) -> String {
    match problems {
        [] => "no problems listed".into(),
        [one] => format!("1 problem: {one}"),
        [first, ..] => format!("{} problems, the first: {first}", problems.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gwn_planner::search::Options;

    fn load(name: &str) -> Box<dyn gwn_domains::task::Task> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans");
        gwn_domains::registry::load(&dir.join(name)).unwrap()
    }

    /// A table the check rejects is refused (exit 3) with its problems, and
    /// one it passes is marked checked.
    #[test]
    fn a_table_that_fails_verify_is_refused() {
        let (short_tall, cam) = (load("short-tall.toml"), load("cam-dial.toml"));
        let mut c = short_tall
            .compile(&Options::default(), &mut |_| {})
            .unwrap();
        let mut good = c.clone();
        assert!(check(&*short_tall, &mut good, Path::new("short-tall.toml")).is_ok());
        assert!(good.summary.checked);
        let Err(Failure { kind, message, .. }) = check(&*cam, &mut c, Path::new("cam-dial.toml"))
        else {
            panic!("a table for another task passed");
        };
        assert_eq!(kind.code(), 3);
        assert!(message.contains("no plan written"), "{message}");
        assert!(message.contains("problem: "), "{message}");
        assert!(!c.summary.checked);
    }
}
