//! `gwn upload`: a plan into a running controller's store, over its serial
//! link (a tty, or a Unix socket such as QEMU's) or into the controller
//! application compiled for the host (`--emulated`), whose flash a file
//! keeps from one command to the next.

use crate::emulate::host;
use crate::emulate::session::{Session, Stream};
use crate::emulate::transfer::{Faults, UploadReport};
use crate::io::{json, outln, write, Failure, Input};
use std::io::{ErrorKind, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("to").required(true).args(["serial", "emulated", "can"])))]
pub struct Args {
    /// The plan: signed (`gwn sign`, `gwn plan --sign`) or, for a
    /// controller without keys, a bare table; bin or hex.
    plan: PathBuf,
    /// The controller's serial port: a tty (set to raw 115,200 baud with
    /// stty) or a Unix socket (QEMU's `-chardev socket`).
    #[arg(long, value_name = "PATH")]
    serial: Option<PathBuf>,
    /// A SocketCAN interface (vcan0, can0): the update as a CANopen-style
    /// SDO block download to controller --node (docs/can-protocol.md).
    #[arg(long, value_name = "IFACE")]
    can: Option<String>,
    /// With --can: the controller's node id.
    #[arg(long, default_value_t = 1, requires = "can")]
    node: u8,
    /// The controller application compiled for the host, run for this
    /// upload; its PLAN region is --flash.
    #[arg(long)]
    emulated: bool,
    /// With --emulated: the controller's PLAN region (the store: two slots
    /// and the journal), read first (blank if the file does not exist) and
    /// written back after.
    #[arg(long, value_name = "FILE", requires = "emulated")]
    flash: Option<PathBuf>,
    /// With --emulated: a public key the controller trusts (repeat for
    /// several); without, it takes unsigned plans.
    #[arg(long, value_name = "KEY.pub", requires = "emulated")]
    key: Vec<PathBuf>,
    /// Test the controller's recovery, on chunk K (from 0): lose=K (not
    /// sent; the host times out and sends it again), repeat=K (sent twice),
    /// corrupt=K (a byte of its frame flipped), reorder=K (sent after the
    /// next), interleave=K (a second host begins its own update first),
    /// cut=K (the host stops once chunk K is answered, the update
    /// unfinished: with --emulated the controller stops there too and
    /// --flash keeps its memory, as after a power cut; exit 0).
    #[arg(long, value_name = "KIND=K")]
    fault: Vec<String>,
    /// Seconds to wait for a chunk's answer before sending it again.
    #[arg(long, value_name = "SECS", default_value_t = 0.5)]
    ack_timeout: f64,
    /// Show the controller's log lines on stderr.
    #[arg(long)]
    verbose: bool,
    /// The report as JSON on stdout: plan_id, sequence, slot, bytes,
    /// chunks, retries, seconds, refused (null, or code and name),
    /// running, fell_back.
    #[arg(long)]
    json: bool,
}

fn faults(specs: &[String]) -> Result<Faults, Failure> {
    let mut f = Faults::default();
    for spec in specs {
        let bad = || {
            Failure::input(format!(
                "--fault {spec}: expected lose=K, repeat=K, corrupt=K, reorder=K, interleave=K or cut=K, K a chunk number from 0"
            ))
        };
        let (kind, k) = spec.split_once('=').ok_or_else(bad)?;
        let k: usize = k.parse().map_err(|_| bad())?;
        let slot = match kind {
            "lose" => &mut f.lose,
            "repeat" => &mut f.repeat,
            "corrupt" => &mut f.corrupt,
            "reorder" => &mut f.reorder,
            "cut" => &mut f.cut,
            "interleave" => &mut f.interleave,
            _ => return Err(bad()),
        };
        *slot = Some(k);
    }
    Ok(f)
}

pub fn run(a: Args, input: Input) -> Result<(), Failure> {
    let table = crate::image::read_plan(input, &a.plan)?;
    let plan = crate::io::parse(&a.plan, &table.bytes)?;
    let faults = faults(&a.fault)?;
    if !(a.ack_timeout > 0.0 && a.ack_timeout <= 60.0) {
        return Err(Failure::input(format!(
            "--ack-timeout {}: give seconds, above 0 and at most 60",
            a.ack_timeout
        )));
    }
    let wait = Duration::from_secs_f64(a.ack_timeout);
    let mut report = UploadReport {
        plan_id: format!("{:08x}", plan.id()),
        ..UploadReport::default()
    };
    let upload_id: u32 = rand::random();
    let failed = |e| Failure::input(format!("uploading {}: {e}", a.plan.display()));
    if let Some(iface) = &a.can {
        can_upload(iface, a.node, &table.image, &faults, wait, &mut report)?;
    } else if let Some(path) = &a.serial {
        let mut s = Session::new(open_serial(path)?);
        s.verbose = a.verbose;
        s.upload(&table.image, upload_id, &faults, wait, &mut report)
            .map_err(failed)?;
    } else {
        let keys = crate::keys::read_public(&a.key, input)?;
        let region = host::read_flash(a.flash.as_deref(), input)?;
        let (stream, thread) = host::start(region, keys)?;
        let mut s = Session::new(stream);
        s.verbose = a.verbose;
        let r = s.upload(&table.image, upload_id, &faults, wait, &mut report);
        let stopped = r.and_then(|()| s.shutdown());
        drop(s);
        let (_, region) = thread
            .join()
            .map_err(|_| Failure::input("the host controller thread panicked".into()))?;
        stopped.map_err(failed)?;
        if let Some(f) = &a.flash {
            write(f, &region, &[&a.plan])?;
        }
    }
    if a.json {
        json(&report)?;
    } else if faults.cut.is_some() && report.running.is_none() {
        outln!(
            "cut after chunk {} as asked: {} of {} bytes sent, the update unfinished",
            faults.cut.unwrap_or(0),
            (report.chunks * gwn_firmware::protocol::CHUNK).min(report.bytes),
            report.bytes
        )?;
    } else {
        print(&a, &report)?;
    }
    if faults.cut.is_some() && report.refused.is_none() && report.running.is_none() {
        return Ok(());
    }
    match (&report.refused, &report.running) {
        (Some(r), _) => Err(Failure::failed(format!(
            "the controller refused {}: {} ({}); it runs {}",
            a.plan.display(),
            r.name,
            r.code,
            report.running.as_deref().unwrap_or("no plan")
        ))),
        (None, Some(id)) if *id == report.plan_id => Ok(()),
        (None, running) => Err(Failure::failed(format!(
            "the controller took {} but runs {} after it",
            report.plan_id,
            running.as_deref().unwrap_or("no plan")
        ))),
    }
}

#[cfg(feature = "can")]
fn can_upload(
    iface: &str,
    node: u8,
    image: &[u8],
    faults: &Faults,
    wait: Duration,
    report: &mut UploadReport,
) -> Result<(), Failure> {
    crate::can::node(node, "--node")?;
    crate::can::update::upload(iface, node, image, faults, wait, report)
        .map_err(|e| Failure::input(format!("--can {iface}: {e}")))
}

#[cfg(not(feature = "can"))]
fn can_upload(
    iface: &str,
    _: u8,
    _: &[u8],
    _: &Faults,
    _: Duration,
    _: &mut UploadReport,
) -> Result<(), Failure> {
    Err(Failure::input(format!(
        "--can {iface}: this gwn was built without CAN (cargo feature can)"
    )))
}

fn print(a: &Args, r: &UploadReport) -> Result<(), Failure> {
    let to = match (&a.serial, &a.can) {
        (Some(p), _) => p.display().to_string(),
        (None, Some(iface)) => format!("node {} on {iface}", a.node),
        (None, None) => "the emulated controller".into(),
    };
    match (&r.refused, r.slot) {
        (Some(f), _) => outln!(
            "{to}: plan {} refused: {} ({}); {} bytes in {} chunks, {} retries, {:.2} s",
            r.plan_id,
            f.name,
            f.code,
            r.bytes,
            r.chunks,
            r.retries,
            r.seconds
        )?,
        (None, slot) => outln!(
            "{to}: plan {} in force in slot {}, sequence {}; {} bytes in {} chunks, {} retries, {:.2} s",
            r.plan_id,
            slot.map_or("?".into(), |s| s.to_string()),
            r.sequence.unwrap_or(0),
            r.bytes,
            r.chunks,
            r.retries,
            r.seconds
        )?,
    }
    if let Some(f) = &r.fell_back {
        outln!(
            "the controller had fallen back from its other slot: {} ({})",
            f.name,
            f.code
        )?;
    }
    outln!("running: {}", r.running.as_deref().unwrap_or("no plan"))?;
    Ok(())
}

/// A serial port: a Unix socket, or a tty set raw with stty (reads then
/// return after 0.1 s without data, which the link takes as a timeout).
fn open_serial(path: &Path) -> Result<Box<dyn Stream>, Failure> {
    let cannot = |e: std::io::Error| Failure::input(format!("{}: {e}", path.display()));
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if std::os::unix::fs::FileTypeExt::is_socket(&meta.file_type()) {
        let s = std::os::unix::net::UnixStream::connect(path).map_err(cannot)?;
        return Ok(Box::new(s));
    }
    let status = std::process::Command::new("stty")
        .arg("-F")
        .arg(path)
        .args(["115200", "raw", "-echo", "min", "0", "time", "1"])
        .status()
        .map_err(|e| Failure::input(format!("stty: {e}")))?;
    if !status.success() {
        return Err(Failure::input(format!(
            "{}: stty could not set it to raw 115200 baud (is it a tty?)",
            path.display()
        )));
    }
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(cannot)?;
    Ok(Box::new(Tty(f)))
}

struct Tty(std::fs::File);

impl Read for Tty {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self.0.read(buf)? {
            0 => Err(std::io::Error::new(
                ErrorKind::TimedOut,
                "no byte within 0.1 s",
            )),
            n => Ok(n),
        }
    }
}

impl Write for Tty {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

impl Stream for Tty {
    fn set_timeout(&mut self, _: Duration) -> std::io::Result<()> {
        Ok(())
    }
}

impl Stream for Box<dyn Stream> {
    fn set_timeout(&mut self, t: Duration) -> std::io::Result<()> {
        (**self).set_timeout(t)
    }
}
