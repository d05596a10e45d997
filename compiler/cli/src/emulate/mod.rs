//! `gwn emulate`: the plan on the controller firmware, emulated in QEMU
//! (board mps2-an386) or compiled for the host (`--host`), with the host
//! playing nature from the task's model over the firmware's serial link.
//!
//! The host never checks the plan before the controller boots it: refusing
//! a bad plan is the firmware's job, and the report says what it refused
//! it with.

pub mod host;
mod qemu;
pub mod report;
pub mod session;
pub mod transfer;

use crate::image::Table;
use crate::io::{json, outln, Failure, Input};
use crate::nature::NatureArg;
use gwn_domains::simulate::Nature;
use gwn_runtime::Plan;
use session::{EmulationReport, Inject, Session};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Runs that `every` (and so `adversarial`) nature plays at most, by default.
const EVERY_RUNS: usize = 1000;

#[derive(clap::Args)]
pub struct Args {
    /// The plan file, loaded as it is into the controller's PLAN region.
    plan: PathBuf,
    /// The task whose model plays nature.
    task: PathBuf,
    /// adversarial (every initial state and every choice nature may make,
    /// each combination once: the same as every), every, random, or
    /// script:FILE (one run).
    #[arg(long, default_value = "adversarial")]
    nature: String,
    /// Runs at most (default: 1000 for adversarial and every, which stop
    /// sooner once every combination is covered; 100 for random).
    #[arg(long, value_parser = crate::io::count(10_000_000))]
    runs: Option<usize>,
    /// Seed of the random nature (the same seed, the same runs).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run the controller application compiled for the host instead of the
    /// firmware in QEMU.
    #[arg(long)]
    host: bool,
    /// The mps2-an386 firmware ELF (default: $GWN_FIRMWARE, else
    /// target/firmware/gwn-mps2-an386.elf beside gwn, which scripts/firmware
    /// mps2-an386 builds).
    #[arg(long)]
    firmware: Option<PathBuf>,
    /// qemu-system-arm (default: $GWN_QEMU, else the PATH, else
    /// target/tools/bin from scripts/qemu-setup).
    #[arg(long)]
    qemu: Option<PathBuf>,
    /// Test the controller's fault handling: silent-after=K (answer K acts
    /// and senses, then nothing) or bad-reading=K (the K-th sensing reads
    /// a value the model rules out).
    #[arg(long, value_name = "KIND=K")]
    fault: Vec<String>,
    /// Provision the controller with this public key (KEY.pub from `gwn
    /// keygen`; repeat for several): it then runs only plans signed by one
    /// of them. Without, it runs unsigned plans, as before signing.
    #[arg(long, value_name = "KEY.pub")]
    key: Vec<PathBuf>,
    /// Start the controller with the plan not in its region but uploaded
    /// over the link once it has booted (`gwn upload`), then play the
    /// runs on it. The region is --flash, or blank.
    #[arg(long)]
    upload: bool,
    /// The controller's PLAN region, as `gwn upload --emulated --flash`
    /// leaves it (two slots and the journal): the controller boots the
    /// plan in force there, which must be PLAN. Read only.
    #[arg(long, value_name = "FILE")]
    flash: Option<PathBuf>,
    /// Show the controller's log lines on stderr.
    #[arg(long)]
    verbose: bool,
    /// The report as JSON on stdout (its fields: README, "--json fields").
    #[arg(long)]
    json: bool,
}

/// `adversarial` is `every` here, as the help says.
fn nature(s: &str, input: Input) -> Result<Nature, Failure> {
    match NatureArg::parse(s) {
        Some(NatureArg::Adversarial) => Ok(Nature::Every),
        Some(n) => n.nature(input),
        None => Err(Failure::input(format!(
            "--nature {s}: expected adversarial, every, random or script:FILE"
        ))),
    }
}

fn inject(specs: &[String]) -> Result<Inject, Failure> {
    let mut inject = Inject::default();
    for spec in specs {
        let bad = || {
            Failure::input(format!(
                "--fault {spec}: expected silent-after=K or bad-reading=K, K a count from 1"
            ))
        };
        let (kind, k) = spec.split_once('=').ok_or_else(bad)?;
        let k: usize = k.parse().ok().filter(|k| *k >= 1).ok_or_else(bad)?;
        match kind {
            "silent-after" => inject.silent_after = Some(k),
            "bad-reading" => inject.bad_reading = Some(k),
            _ => return Err(bad()),
        }
    }
    Ok(inject)
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let start = Instant::now();
    let nature = nature(&a.nature, input)?;
    let inject = inject(&a.fault)?;
    let runs = match (&nature, a.runs) {
        (_, Some(0)) => return Err(Failure::input("--runs 0: give at least one run".into())),
        (_, Some(n)) => n,
        (Nature::Every, None) => EVERY_RUNS,
        (_, None) => 100,
    };
    let table = read_table(&a, input)?;
    let keys = crate::keys::read_public(&a.key, input)?;
    let bytes = table.bytes.clone();
    let t = input.task(&a.task)?;
    // For nature only: the controller decides whether the plan is valid.
    let plan = Plan::parse(&bytes).ok();
    let world = match &plan {
        Some(p) => Some(t.world(p, &nature, runs, a.seed)?),
        None => None,
    };
    let mut report = EmulationReport::default();
    // The controller's PLAN region: the plan at its start, or a store
    // (--flash), blank for --upload without one.
    let region = match (a.upload, &a.flash) {
        (false, None) => host::region_with(&table.image),
        (_, flash) => host::read_flash(flash.as_deref(), input)?,
    };
    let (stream, controller) = start_controller(&a, region, &keys)?;
    let mut s = Session::new(stream);
    s.verbose = a.verbose;
    s.inject = inject;
    let play = (plan.as_ref(), world, runs);
    let outcome = drive(&a, &mut s, &table.image, play, &mut report);
    let unplayed = s.unplayed();
    drop(s);
    match controller {
        Controller::Host(thread) => {
            let (status, _) = thread
                .join()
                .map_err(|_| Failure::input("the host controller thread panicked".into()))?;
            report.exit_status = Some(status);
        }
        Controller::Qemu(q, _files) => report.qemu_exit = Some(q.wait(Duration::from_secs(15))?),
    }
    report.seconds = start.elapsed().as_secs_f64();
    report.finish(matches!(nature, Nature::Random));
    if let Err(e) = outcome {
        return Err(Failure::input(format!(
            "emulating {} against {}: {e}",
            a.plan.display(),
            a.task.display()
        )));
    }
    if a.json {
        json(&report)?;
    } else {
        print(&a, &report)?;
    }
    judge(&report, unplayed)
}

/// The emulated controller, to wait for once the session ends.
enum Controller {
    Host(host::Controller),
    /// QEMU, and the files it loaded (kept until it stops).
    Qemu(qemu::Qemu, Vec<tempfile::NamedTempFile>),
}

/// Starts the controller (`--host`: in a thread; else the firmware in
/// QEMU) on `region`, trusting `keys`; the host's end of its link.
fn start_controller(
    a: &Args,
    region: Vec<u8>,
    keys: &[gwn_runtime::envelope::PublicKey],
) -> Result<(std::os::unix::net::UnixStream, Controller), Failure> {
    if a.host {
        let (stream, thread) = host::start(region, keys.to_vec())?;
        return Ok((stream, Controller::Host(thread)));
    }
    let elf = qemu::firmware(a.firmware.as_deref())?;
    let bin = qemu::qemu(a.qemu.as_deref())?;
    // QEMU loads the region raw, from a file, and the keys in the key
    // region's format.
    let raw = raw_copy(&region)?;
    let key_file = match keys.is_empty() {
        true => None,
        false => Some(raw_copy(&crate::keys::region(keys)?)?),
    };
    let (q, stream) =
        qemu::Qemu::start(&bin, &elf, raw.path(), key_file.as_ref().map(|f| f.path()))?;
    Ok((
        stream,
        Controller::Qemu(q, [Some(raw), key_file].into_iter().flatten().collect()),
    ))
}

type Play<'p, 'a> = (
    Option<&'p Plan<'p>>,
    Option<Box<dyn gwn_domains::simulate::World + 'a>>,
    usize,
);

/// The session: the upload first (--upload), then the runs, unless the
/// controller refused the upload.
fn drive<'a, S: session::Stream>(
    a: &Args,
    s: &mut Session<'a, S>,
    image: &[u8],
    (plan, world, runs): Play<'_, 'a>,
    report: &mut EmulationReport,
) -> Result<(), session::SessionError> {
    match upload_first(a, s, (image, plan.map(Plan::id)), report)? {
        true => s.play(plan, world, runs, report),
        false => s.shutdown().map(|_| ()),
    }
}

/// With --upload, uploads the plan first; whether the controller then
/// runs it (else the report says why not, and the runs are not played).
fn upload_first<S: session::Stream>(
    a: &Args,
    s: &mut Session<'_, S>,
    (image, plan_id): (&[u8], Option<u32>),
    report: &mut EmulationReport,
) -> Result<bool, session::SessionError> {
    if !a.upload {
        return Ok(true);
    }
    let mut up = transfer::UploadReport {
        plan_id: plan_id.map_or(String::new(), |p| format!("{p:08x}")),
        ..transfer::UploadReport::default()
    };
    let r = s.upload(
        image,
        rand::random(),
        &transfer::Faults::default(),
        Duration::from_millis(500),
        &mut up,
    );
    let go = up.refused.is_none();
    if let Some(refused) = &up.refused {
        report.refused = Some(refused.clone());
    }
    report.upload = Some(up);
    r.map(|()| go)
}

/// The plan file; a HEX image must be at the PLAN address QEMU loads.
fn read_table(a: &Args, input: Input) -> Result<Table, Failure> {
    let table = crate::image::read_plan(input, &a.plan)?;
    let region = gwn_firmware::board::PLAN_REGIONS[0];
    if let Some(at) = table.hex_at.filter(|at| *at != region.start) {
        return Err(Failure::input(format!(
                "{}: an Intel HEX image at {at:#010x}, not at {}'s PLAN region ({:#010x}): write it with --base {}",
                a.plan.display(),
                region.board,
                region.start,
                region.board
            ),
        )
        .in_file(&a.plan));
    }
    Ok(table)
}

/// Exit 3 on a refusal or a failed run (a give-up, or a hopeful end
/// whose goal did not hold, is no failure); 1 when a fault asked for never
/// came (`unplayed` says which).
fn judge(report: &EmulationReport, unplayed: Option<String>) -> Result<(), Failure> {
    let unmet = report.gave_up + report.hopeful - report.hopeful_right;
    let failures = report.runs.saturating_sub(report.successes + unmet);
    let failed = report.refused.is_some()
        || failures > 0
        || report.exit_status != Some(0)
        || report.qemu_exit.is_some_and(|q| q != 0);
    if failed {
        let why = match &report.refused {
            Some(r) => format!("the controller refused the plan: {} ({})", r.name, r.code),
            None => format!("{failures} of {} emulated runs failed", report.runs),
        };
        return Err(Failure::failed(why));
    }
    // A fault test whose fault never came tested nothing.
    if let Some(why) = unplayed {
        return Err(Failure::input(format!("--fault {why}: nothing was tested")));
    }
    Ok(())
}

/// `bytes` in a temporary file.
fn raw_copy(bytes: &[u8]) -> Result<tempfile::NamedTempFile, Failure> {
    let cannot = |e: std::io::Error| Failure::input(format!("cannot write a temporary file: {e}"));
    let mut f = tempfile::NamedTempFile::new().map_err(cannot)?;
    std::io::Write::write_all(&mut f, bytes).map_err(cannot)?;
    Ok(f)
}

fn print(a: &Args, r: &EmulationReport) -> Result<(), Failure> {
    let on = if a.host { "host" } else { "QEMU mps2-an386" };
    match (&r.refused, &r.plan_id) {
        (Some(f), _) => outln!(
            "{on}: the controller refused {}: {} ({})",
            a.plan.display(),
            f.name,
            f.code
        )?,
        (None, id) => {
            outln!(
                "{on}: plan {} ran {} times: {} reached their goal; steps: max {} (plan depth {}); {} wrong goals; faults: {}",
                id.as_deref().unwrap_or("?"),
                r.runs,
                r.successes,
                r.max_steps,
                r.stated_depth,
                r.wrong_goal,
                if r.faults.is_empty() {
                    "none".to_string()
                } else {
                    r.faults
                        .iter()
                        .map(|(k, v)| format!("{v} {k}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            )?;
            let intervals = (r.success_interval, r.mean_steps_interval);
            for line in crate::nature::run_lines(intervals, (r.hopeful, r.hopeful_right, r.gave_up))
                .into_iter()
                .chain(r.identified.lines())
            {
                outln!("{line}")?;
            }
            if r.exhaustive {
                outln!("every initial state and every choice of nature was covered")?;
            }
        }
    }
    if let Some(f) = &r.first_failure {
        outln!("first failure: {f}")?;
    }
    let stack = r
        .stack_used
        .map(|s| format!(", stack used {s} bytes"))
        .unwrap_or_default();
    match r.qemu_exit {
        Some(q) => outln!(
            "controller exit status {}, QEMU exit status {q}{stack}; {:.2} s",
            r.exit_status.map_or("-".into(), |s| s.to_string()),
            r.seconds
        )?,
        None => outln!(
            "controller exit status {}; {:.2} s",
            r.exit_status.map_or("-".into(), |s| s.to_string()),
            r.seconds
        )?,
    }
    Ok(())
}
