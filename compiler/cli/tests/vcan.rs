//! The gripper protocol on a real SocketCAN interface (feature
//! `vcan-tests`; the interface is `$GWN_VCAN`, by default `vcan0`, and must
//! be up). Natively: `sudo modprobe vcan; sudo ip link add dev vcan0 type
//! vcan; sudo ip link set up vcan0; cargo test -p gwn-cli --features
//! vcan-tests --test vcan`. Elsewhere `tests/vcan/run.sh` runs them in a VM,
//! with `$GWN` and `$GWN_PLANS` saying where gwn and the plans are.
//!
//! Each test has node ids of its own, so they share the bus as real nodes
//! do, and each ignores the others' traffic.
#![cfg(feature = "vcan-tests")]

use embedded_can::nb::Can;
use embedded_can::{Frame as _, Id, StandardId};
use gwn_domains::squeeze::gripper::SimGripper;
use gwn_domains::squeeze::mechanics::wrap;
use gwn_domains::squeeze::SqueezeTask;
use gwn_runtime::clock::HostClock;
use gwn_runtime::gripper::frame::{self, Command, Message, NodeId, Reply};
use gwn_runtime::gripper::{Calibration, Device, GripperRig, Timing};
use gwn_runtime::{run, Plan};
use socketcan::{CanFrame, CanSocket, Socket};
use std::path::PathBuf;
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

fn iface() -> String {
    std::env::var("GWN_VCAN").unwrap_or_else(|_| "vcan0".into())
}

fn gwn() -> PathBuf {
    std::env::var_os("GWN").map_or_else(|| env!("CARGO_BIN_EXE_gwn").into(), PathBuf::from)
}

fn plans() -> PathBuf {
    std::env::var_os("GWN_PLANS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../plans"),
        PathBuf::from,
    )
}

fn socket() -> CanSocket {
    let s = CanSocket::open(&iface())
        .unwrap_or_else(|e| panic!("{}: {e} (is it up? see this file's header)", iface()));
    s.set_nonblocking(true).unwrap();
    s
}

fn task() -> SqueezeTask {
    let t = gwn_domains::registry::load(&plans().join("squeeze-sensing.toml")).unwrap();
    t.as_any().downcast_ref::<SqueezeTask>().unwrap().clone()
}

fn plan_bytes() -> Vec<u8> {
    std::fs::read(plans().join("squeeze-sensing.gwn")).unwrap()
}

fn calibration() -> Calibration {
    Calibration {
        counts_per_mm: 1000.0,
        max_width_mm: 200.0,
        wrist_min_deg: 0.0,
        wrist_max_deg: 180.0,
    }
}

/// Every kind of message leaves one socket and arrives at another with its
/// identifier, length and bytes, and decodes as it was sent.
#[test]
fn every_message_crosses_the_kernel_unchanged() {
    let node = NodeId::new(0x30).unwrap();
    let (mut tx, mut rx) = (socket(), socket());
    let messages = [
        Message::Command(Command::Squeeze {
            seq: 1,
            angle_mdeg: 123_456,
        }),
        Message::Command(Command::Open { seq: 2 }),
        Message::Command(Command::Read { seq: 3 }),
        Message::Command(Command::Stop { seq: 4 }),
        Message::Command(Command::Clear { seq: 5 }),
        Message::Reply(Reply::Accepted {
            op: frame::SQUEEZE,
            seq: 1,
        }),
        Message::Reply(Reply::Done {
            op: frame::SQUEEZE,
            seq: 1,
            contact: true,
        }),
        Message::Reply(Reply::Separation {
            seq: 3,
            valid: true,
            counts: -70_001,
        }),
        Message::Reply(Reply::Rejected {
            op: frame::OPEN,
            seq: 2,
            code: 57,
        }),
        Message::Fault { code: 57 },
        Message::Heartbeat {
            node: 0x30,
            state: frame::OPERATIONAL,
        },
    ];
    for m in messages {
        let (id, data) = frame::encode(node, &m);
        let sent = CanFrame::new(StandardId::new(id).unwrap(), &data).unwrap();
        nb::block!(tx.transmit(&sent)).unwrap();
        let deadline = Instant::now() + Duration::from_secs(2);
        let got = loop {
            match rx.receive() {
                Ok(f) if f.id() == Id::Standard(StandardId::new(id).unwrap()) => break f,
                Ok(_) | Err(nb::Error::WouldBlock) => {
                    assert!(Instant::now() < deadline, "{m:?} never arrived");
                    std::thread::sleep(Duration::from_millis(1));
                }
                Err(nb::Error::Other(e)) => panic!("{e}"),
            }
        };
        assert_eq!(got.data(), &data[..], "{m:?}");
        assert_eq!(got.dlc(), data.len());
        assert_eq!(frame::decode(node, id, got.data()), Ok(m));
    }
}

/// `gwn run --can` against the runtime's gripper in this process, on the
/// squeeze model: the plan ends in the grasp the gripper really has.
#[test]
fn gwn_run_drives_a_gripper_to_the_promised_grasp() {
    let t = task();
    let (gripper, controller) = (NodeId::new(0x21).unwrap(), NodeId::new(0x22).unwrap());
    for start in [0.1, 1.3] {
        let mut d = Device::new(
            socket(),
            HostClock::start(),
            gripper,
            controller,
            SimGripper::new(&t, start, 7),
            20,
            None,
        );
        d.motion_ms = 10;
        let child = Process::new(gwn())
            .args([
                "run",
                "--can",
                &iface(),
                "--node",
                "33",
                "--controller",
                "34",
            ])
            .arg(plans().join("squeeze-sensing.gwn"))
            .arg("--json")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut child = child;
        let status = loop {
            d.poll().unwrap();
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            assert!(Instant::now() < deadline, "gwn run hangs");
            std::thread::sleep(Duration::from_micros(200));
        };
        let out = child.wait_with_output().unwrap();
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(status.success(), "from {start}: {report}");
        let promised = report["grasp_deg"].as_f64().unwrap().to_radians();
        let held = d.mechanism.grasp().unwrap();
        let gap = wrap(promised - held, t.period);
        assert!(
            gap.min(t.period - gap) < 1e-3,
            "from {start}: promised {promised}, held {held}"
        );
        assert_eq!(d.mechanism.squeezes, 2, "{report}");
    }
}

/// The runtime's rig in this process against `gwn gripper-sim`: the plan
/// finishes within its stated depth, and the gripper notices when the
/// controller's heartbeat stops.
#[test]
fn the_rig_drives_gwn_gripper_sim() {
    let bytes = plan_bytes();
    let plan = Plan::parse(&bytes).unwrap();
    calibration().check(plan.rig_config()).unwrap();
    let sim = Process::new(gwn())
        .args([
            "gripper-sim",
            "--can",
            &iface(),
            "--node",
            "35",
            "--controller",
            "36",
        ])
        .args(["--orientation", "40", "--idle-secs", "3", "--json"])
        .arg(plans().join("squeeze-sensing.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let gripper = NodeId::new(35).unwrap();
    // The gripper is up once its heartbeat is on the bus.
    let mut watch = socket();
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Ok(f) = watch.receive() {
            if f.id() == Id::Standard(StandardId::new(gripper.heartbeat()).unwrap()) {
                break;
            }
        }
        assert!(Instant::now() < deadline, "gwn gripper-sim never beat");
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut rig = GripperRig::new(
        socket(),
        HostClock::start(),
        gripper,
        NodeId::new(36).unwrap(),
        calibration(),
        Timing::default(),
    );
    let outcome = run(&plan, &mut rig);
    drop(rig);
    let out = sim.wait_with_output().unwrap();
    let o = outcome.unwrap_or_else(|f| panic!("{f:?}"));
    assert!(o.steps <= plan.max_depth(), "{o:?}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["squeezes"], 2, "{summary}");
    // The rig is gone, so the gripper misses its heartbeat.
    assert_eq!(summary["fault"], "heartbeat-lost", "{summary}");
}

/// Runs gwn with `args`; its exit code, stdout and stderr.
fn gwn_out<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (i32, String, String) {
    let out = Process::new(gwn()).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `plans/PLAN.gwn` signed by `key` with sequence `seq`, in `dir`.
fn signed(dir: &std::path::Path, plan: &str, key: &std::path::Path, seq: u32) -> PathBuf {
    let name = key.file_name().unwrap().to_string_lossy();
    let out = dir.join(format!("{plan}-{name}-{seq}"));
    let p = plans().join(format!("{plan}.gwn"));
    let seq = seq.to_string();
    let a: [&std::ffi::OsStr; 8] = [
        "sign".as_ref(),
        p.as_ref(),
        "--key".as_ref(),
        key.as_ref(),
        "-o".as_ref(),
        out.as_ref(),
        "--sequence".as_ref(),
        seq.as_ref(),
    ];
    let (code, _, err) = gwn_out(&a);
    assert_eq!(code, 0, "{err}");
    out
}

/// `gwn upload PLAN --can` to node `node`, with `extra`: its report.
fn can_upload(plan: &std::path::Path, node: &str, extra: &[&str]) -> serde_json::Value {
    let mut a: Vec<std::ffi::OsString> = vec!["upload".into(), plan.into(), "--can".into()];
    a.extend([iface(), "--node".into(), node.into(), "--json".into()].map(Into::into));
    a.extend(["--ack-timeout", "0.3"].map(Into::into));
    a.extend(extra.iter().map(Into::into));
    let (_, out, err) = gwn_out(&a);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"))
}

/// Another node's traffic, a frame every 100 µs on 0x100, until dropped;
/// `stop` says how many frames it sent.
struct Flood(
    std::sync::Arc<std::sync::atomic::AtomicBool>,
    std::thread::JoinHandle<u64>,
);

impl Flood {
    fn start() -> Flood {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut s = socket();
            let f = CanFrame::new(StandardId::new(0x100).unwrap(), &[0xAA; 8]).unwrap();
            let mut n = 0u64;
            while !flag.load(std::sync::atomic::Ordering::Relaxed) {
                n += u64::from(s.transmit(&f).is_ok());
                std::thread::sleep(Duration::from_micros(100));
            }
            n
        });
        Flood(stop, thread)
    }

    fn stop(self) -> u64 {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
        self.1.join().unwrap()
    }
}

/// `gwn controller --can` as node `node`, its store in `flash`, trusting
/// `public`, for at most 90 s.
fn spawn_controller(
    flash: &std::path::Path,
    public: &std::path::Path,
    node: &str,
) -> std::process::Child {
    Process::new(gwn())
        .args([
            "controller",
            "--can",
            &iface(),
            "--node",
            node,
            "--for",
            "90",
        ])
        .arg("--flash")
        .arg(flash)
        .arg("--key")
        .arg(public)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Plan updates over the bus, while another node floods it: `gwn upload
/// --can` into `gwn controller --can` (the controller application's
/// update server), with segments lost, repeated and reordered on the
/// way and a second host's initiate in the middle; then refusals, each
/// leaving the plan in force. The store the controller leaves runs the
/// last plan it took.
#[test]
fn plan_updates_cross_a_flooded_bus() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (key, other) = (d.join("k"), d.join("other"));
    for k in [&key, &other] {
        let (code, _, err) = gwn_out(&["keygen".as_ref(), "-o".as_ref(), k.as_os_str()]);
        assert_eq!(code, 0, "{err}");
    }
    let (flash, public, node) = (d.join("flash"), d.join("k.pub"), "45");
    let mut controller = spawn_controller(&flash, &public, node);
    std::thread::sleep(Duration::from_millis(300));
    let flood = Flood::start();
    let faults: [&[&str]; 4] = [
        &[],
        &["--fault", "lose=5"],
        &["--fault", "repeat=40", "--fault", "reorder=70"],
        &["--fault", "interleave=1"],
    ];
    for (k, f) in faults.iter().enumerate() {
        let r = can_upload(
            &signed(d, "tray-beam-calibrate", &key, 11 + k as u32),
            node,
            f,
        );
        assert_eq!(r["refused"], serde_json::Value::Null, "{f:?}: {r}");
        assert_eq!(r["running"], r["plan_id"], "{f:?}: {r}");
    }
    let small = signed(d, "cam-dial", &key, 20);
    let r = can_upload(&small, node, &[]);
    assert_eq!(r["running"], r["plan_id"], "{r}");
    let last = r["plan_id"].clone();
    for (plan, name, extra) in [
        (plans().join("cam-dial.gwn"), "unsigned", &[][..]),
        (signed(d, "cam-dial", &other, 99), "unknown-key", &[]),
        (signed(d, "tray-beam-calibrate", &key, 3), "rollback", &[]),
        // A segment changed above the bus's own CRC: the end's CRC-32.
        (
            signed(d, "tray-beam-calibrate", &key, 200),
            "crc-mismatch",
            &["--fault", "corrupt=3"],
        ),
    ] {
        let r = can_upload(&plan, node, extra);
        assert_eq!(r["refused"]["name"], name, "{r}");
        assert_eq!(r["running"], last, "{name}: the old plan runs on: {r}");
    }
    let flooded = flood.stop();
    assert!(flooded > 1000, "{flooded} flood frames");
    let _ = controller.kill();
    let out = controller.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        log.contains(&format!("plan {} in force", last.as_str().unwrap())),
        "{log}"
    );
    // The store it kept runs that plan.
    let task = plans().join("cam-dial.toml");
    let a: [&std::ffi::OsStr; 8] = [
        "emulate".as_ref(),
        small.as_ref(),
        task.as_ref(),
        "--host".as_ref(),
        "--flash".as_ref(),
        flash.as_ref(),
        "--key".as_ref(),
        public.as_ref(),
    ];
    let (code, out, err) = gwn_out(&a);
    assert_eq!(code, 0, "{out}{err}");
}

/// A cell's controller on the host (`gwn controller --run`: the loop the
/// STM32F407 firmware runs, `gwn_firmware::cell`). Blank at first, it
/// takes a squeeze plan over the bus and runs it on `gwn gripper-sim` over
/// that same bus, then takes a second (the same task planned without its
/// sensor) and runs that. Its heartbeat between the runs keeps the
/// gripper from taking it for lost.
#[test]
fn a_cell_runs_each_plan_it_takes_on_the_bus_it_shares() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let key = d.join("k");
    let (code, _, err) = gwn_out(&["keygen".as_ref(), "-o".as_ref(), key.as_os_str()]);
    assert_eq!(code, 0, "{err}");
    let task = plans().join("squeeze-sensing.toml");
    let (first, second) = two_squeeze_plans(d, &key);
    let sim = Process::new(gwn())
        .args(["gripper-sim", "--can", &iface(), "--node", "51"])
        .args(["--controller", "52", "--orientation", "40"])
        .args(["--idle-secs", "8", "--json"])
        .arg(&task)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let flash = d.join("flash");
    let controller = Process::new(gwn())
        .args(["controller", "--can", &iface(), "--node", "52", "--run"])
        .args(["--gripper", "51", "--updates", "2", "--for", "90"])
        .arg("--flash")
        .arg(&flash)
        .arg("--key")
        .arg(d.join("k.pub"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let reports = [&first, &second].map(|plan| {
        let r = can_upload(plan, "52", &[]);
        // Longer than the gripper's 500 ms watch between the runs.
        std::thread::sleep(Duration::from_millis(1500));
        r
    });
    let out = controller.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    let mut ids = Vec::new();
    for r in &reports {
        assert_eq!(r["refused"], serde_json::Value::Null, "{r}\n{log}");
        assert_eq!(r["running"], r["plan_id"], "{r}\n{log}");
        let id = r["running"].as_str();
        ids.push(id.unwrap_or_else(|| panic!("{r}\n{log}")).to_string());
    }
    assert_ne!(ids[0], ids[1]);
    // Blank, slot 0 is in force: the first goes to slot 1, the next to 0.
    assert_eq!(
        [&reports[0]["slot"], &reports[1]["slot"]],
        [1, 0],
        "{reports:?}"
    );
    assert!(out.status.success(), "{log}");
    // Blank: refused; then each plan put in force and run to its end.
    assert!(log.contains("host: plan refused"), "{log}");
    for id in &ids {
        let runs = format!("host: plan {id}, domain Squeeze");
        assert!(log.contains(&runs), "{id} did not run: {log}");
    }
    assert_eq!(log.matches("exit status 0").count(), 2, "{log}");
    // Every squeeze of both runs was taken: the gripper had not latched
    // a lost heartbeat between them (it does once the controller exits).
    let summary: serde_json::Value =
        serde_json::from_slice(&sim.wait_with_output().unwrap().stdout).unwrap();
    assert_eq!(summary["squeezes"], 6, "{summary}\n{log}");
}

/// squeeze-sensing's plan and the same task planned without its sensor,
/// signed by `key` with sequences 1 and 2.
fn two_squeeze_plans(d: &std::path::Path, key: &std::path::Path) -> (PathBuf, PathBuf) {
    let task = plans().join("squeeze-sensing.toml");
    let blind = d.join("blind.gwn");
    let a: [&std::ffi::OsStr; 5] = [
        "plan".as_ref(),
        task.as_ref(),
        "--no-sensing".as_ref(),
        "-o".as_ref(),
        blind.as_ref(),
    ];
    let (code, _, err) = gwn_out(&a);
    assert_eq!(code, 0, "{err}");
    let first = signed(d, "squeeze-sensing", key, 1);
    let second = d.join("blind.signed");
    let a: [&std::ffi::OsStr; 8] = [
        "sign".as_ref(),
        blind.as_ref(),
        "--key".as_ref(),
        key.as_ref(),
        "-o".as_ref(),
        second.as_ref(),
        "--sequence".as_ref(),
        "2".as_ref(),
    ];
    let (code, _, err) = gwn_out(&a);
    assert_eq!(code, 0, "{err}");
    (first, second)
}
