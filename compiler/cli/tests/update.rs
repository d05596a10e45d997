//! Signed plans and updates in the field, end to end through `gwn`:
//! keygen, sign, verify --key, emulate --key on controllers with and
//! without keys, upload over the link with faults on the wire, and a
//! power cut in QEMU with the controller's memory kept. The `qemu_` tests
//! need `scripts/firmware mps2-an386` and `scripts/qemu-setup`; `cargo
//! test` leaves them out and `scripts/test` runs them with `--ignored`.

use assert_cmd::Command;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn plans(name: &str) -> PathBuf {
    repo().join("plans").join(name)
}

fn gwn(args: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gwn"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

macro_rules! args {
    ($($a:expr),* $(,)?) => { &[$(std::ffi::OsStr::new(&$a)),*] };
}

fn qemu_bin() -> PathBuf {
    repo().join("target/tools/bin/qemu-system-arm")
}

fn elf() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_gwn"))
        .parent()
        .unwrap()
        .join("../firmware/gwn-mps2-an386.elf")
}

/// A key pair in `dir`: (secret, public).
fn keygen(dir: &Path, name: &str) -> (PathBuf, PathBuf) {
    let k = dir.join(name);
    let (code, _, err) = gwn(args!["keygen", "-o", k]);
    assert_eq!(code, 0, "{err}");
    (k.clone(), dir.join(format!("{name}.pub")))
}

fn sign(dir: &Path, plan: &str, key: &Path, seq: u32, board: &str) -> PathBuf {
    let signer = key.file_name().unwrap().to_string_lossy();
    let out = dir.join(format!("{plan}-{signer}-{seq}-{board}.signed"));
    let (code, _, err) = gwn(args![
        "sign",
        plans(&format!("{plan}.gwn")),
        "--key",
        key,
        "-o",
        out,
        "--sequence",
        seq.to_string(),
        "--board",
        board
    ]);
    assert_eq!(code, 0, "{err}");
    out
}

#[derive(Clone, Copy)]
enum On {
    Host,
    Qemu,
}

fn emulate(
    on: On,
    plan: &Path,
    task: &str,
    extra: &[&std::ffi::OsStr],
) -> (i32, serde_json::Value) {
    let mut a: Vec<&std::ffi::OsStr> = vec!["emulate".as_ref(), plan.as_os_str()];
    let task = plans(task);
    a.push(task.as_os_str());
    a.push("--json".as_ref());
    let (q, e) = (qemu_bin(), elf());
    match on {
        On::Host => a.push("--host".as_ref()),
        On::Qemu => a.extend([
            "--qemu".as_ref(),
            q.as_os_str(),
            "--firmware".as_ref(),
            e.as_os_str(),
        ]),
    }
    a.extend_from_slice(extra);
    let (code, out, err) = gwn(&a);
    let json = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    (code, json)
}

#[test]
fn keygen_keeps_its_secret_and_never_replaces_it() {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(&k).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    let secret = std::fs::read_to_string(&k).unwrap();
    let (code, out, err) = gwn(args!["keygen", "-o", k]);
    assert_eq!(code, 1, "{err}");
    assert!(!out.contains(&secret[23..]) && !err.contains(&secret[23..]));
    assert_eq!(std::fs::read_to_string(&k).unwrap(), secret);
    // A public key where a secret one belongs, and the reverse.
    let plan = plans("short-tall.gwn");
    let out_file = dir.path().join("x");
    let (code, _, err) = gwn(args!["sign", plan, "--key", p, "-o", out_file]);
    assert_eq!(code, 1);
    assert!(
        err.contains("k.pub:1: a gwn-ed25519-public-key, not a gwn-ed25519-secret-key"),
        "{err}"
    );
}

#[test]
fn verify_and_explain_read_the_envelope_and_check_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let (_, other) = keygen(dir.path(), "other");
    let signed = sign(dir.path(), "cam-dial", &k, 42, "mps2-an386");
    let task = plans("cam-dial.toml");
    let (code, out, err) = gwn(args!["verify", signed, task, "--key", p]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("sequence 42, board mps2-an386") && out.contains("signature: ok"),
        "{out}"
    );
    let (code, _, err) = gwn(args!["verify", signed, task, "--key", other]);
    assert_eq!(code, 3);
    assert!(err.contains("not by the key given"), "{err}");
    let (code, _, err) = gwn(args!["verify", plans("cam-dial.gwn"), task, "--key", p]);
    assert_eq!(code, 3);
    assert!(err.contains("not signed"), "{err}");
    // A byte of the table changed: the table itself may still verify, the
    // signature does not.
    let mut bytes = std::fs::read(&signed).unwrap();
    let n = bytes.len();
    bytes[n - 70] ^= 1;
    let tampered = dir.path().join("tampered");
    std::fs::write(&tampered, &bytes).unwrap();
    let (code, _, err) = gwn(args!["verify", tampered, task, "--key", p]);
    assert_eq!(code, 3, "{err}");
    // A cut envelope does not decode, with the file named.
    std::fs::write(&tampered, &bytes[..n - 10]).unwrap();
    let (code, _, err) = gwn(args!["explain", tampered]);
    assert_eq!(code, 1);
    assert!(
        err.contains("bad-envelope") && err.contains("tampered"),
        "{err}"
    );
    let (code, out, _) = gwn(args!["explain", signed]);
    assert_eq!(code, 0);
    assert!(out.starts_with("signed: key "), "{out}");
    // Every command that reads a plan reads a signed one.
    let (code, _, err) = gwn(args!["simulate", signed, task]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn plan_sign_writes_a_signed_plan() {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let out = dir.path().join("p.gwn");
    let task = plans("short-tall.toml");
    let (code, _, err) = gwn(args![
        "plan",
        task,
        "-o",
        out,
        "--sign",
        k,
        "--sequence",
        "7"
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, stdout, err) = gwn(args!["verify", out, task, "--key", p]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("sequence 7"), "{stdout}");
}

fn controllers_check_signatures(on: On) {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let (k2, _) = keygen(dir.path(), "k2");
    let good = sign(dir.path(), "cam-dial", &k, 5, "mps2-an386");
    let mut tampered = std::fs::read(&good).unwrap();
    let n = tampered.len();
    tampered[n - 70] ^= 1;
    let tampered_path = dir.path().join("tampered");
    std::fs::write(&tampered_path, &tampered).unwrap();
    let cases: Vec<(PathBuf, u8)> = vec![
        (good.clone(), 0),
        (plans("cam-dial.gwn"), 22),
        (sign(dir.path(), "cam-dial", &k2, 5, "mps2-an386"), 23),
        (sign(dir.path(), "cam-dial", &k, 5, "stm32f407"), 24),
        (tampered_path, 26),
    ];
    for (plan, want) in &cases {
        let (code, r) = emulate(on, plan, "cam-dial.toml", args!["--key", p]);
        assert_eq!(r["exit_status"], *want, "{}: {r}", plan.display());
        assert_eq!(code, if *want == 0 { 0 } else { 3 }, "{r}");
    }
    // Without keys the controller runs unsigned and signed plans alike.
    for plan in [good, plans("cam-dial.gwn")] {
        let (code, r) = emulate(on, &plan, "cam-dial.toml", &[]);
        assert_eq!((code, &r["exit_status"]), (0, &serde_json::json!(0)), "{r}");
    }
}

#[test]
fn host_controllers_check_signatures() {
    controllers_check_signatures(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_controllers_check_signatures() {
    controllers_check_signatures(On::Qemu);
}

fn uploaded_plans_run(on: On) {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let signed = sign(dir.path(), "tray-beam-calibrate", &k, 3, "mps2-an386");
    let (code, r) = emulate(
        on,
        &signed,
        "tray-beam-calibrate.toml",
        args!["--upload", "--key", p],
    );
    assert_eq!(code, 0, "{r}");
    assert_eq!(r["successes"], r["runs"], "{r}");
    let up = &r["upload"];
    assert_eq!(up["running"], up["plan_id"], "{r}");
    assert_eq!(up["chunks"], 20, "{r}");
    assert_eq!(up["refused"], serde_json::Value::Null);
    // An unsigned plan uploaded to a controller with keys: refused, and
    // nothing runs (the store was blank).
    let unsigned = plans("tray-beam-calibrate.gwn");
    let (code, r) = emulate(
        on,
        &unsigned,
        "tray-beam-calibrate.toml",
        args!["--upload", "--key", p],
    );
    assert_eq!(code, 3, "{r}");
    assert_eq!(r["upload"]["refused"]["name"], "unsigned", "{r}");
    assert_eq!(r["upload"]["running"], serde_json::Value::Null, "{r}");
}

#[test]
fn host_uploaded_plans_run() {
    uploaded_plans_run(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_uploaded_plans_run() {
    uploaded_plans_run(On::Qemu);
}

fn upload(
    plan: &Path,
    flash: &Path,
    key: &Path,
    extra: &[&std::ffi::OsStr],
) -> (i32, serde_json::Value) {
    let mut a: Vec<&std::ffi::OsStr> = vec![
        "upload".as_ref(),
        plan.as_os_str(),
        "--emulated".as_ref(),
        "--flash".as_ref(),
        flash.as_os_str(),
        "--key".as_ref(),
        key.as_os_str(),
        "--json".as_ref(),
        "--ack-timeout".as_ref(),
        "0.2".as_ref(),
    ];
    a.extend_from_slice(extra);
    let (code, out, err) = gwn(&a);
    let json = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"));
    (code, json)
}

#[test]
fn uploads_recover_from_the_wire_and_refusals_keep_the_old_plan() {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let (k2, _) = keygen(dir.path(), "k2");
    let flash = dir.path().join("flash");
    let first = sign(dir.path(), "cam-dial", &k, 10, "mps2-an386");
    let (code, r) = upload(&first, &flash, &p, &[]);
    assert_eq!(code, 0, "{r}");
    let fields = [
        "plan_id", "sequence", "slot", "bytes", "chunks", "retries", "seconds", "refused",
        "running",
    ];
    for f in fields {
        assert!(r.get(f).is_some(), "{f}: {r}");
    }
    let first_id = r["plan_id"].clone();
    let mut seq = 10;
    for fault in [
        "lose=2",
        "repeat=3",
        "corrupt=4",
        "reorder=5",
        "interleave=6",
        "corrupt=0",
    ] {
        seq += 1;
        let plan = sign(dir.path(), "tray-beam-calibrate", &k, seq, "mps2-an386");
        let (code, r) = upload(&plan, &flash, &p, args!["--fault", fault]);
        assert_eq!(code, 0, "{fault}: {r}");
        assert_eq!(r["running"], r["plan_id"], "{fault}: {r}");
        assert_eq!(r["refused"], serde_json::Value::Null, "{fault}: {r}");
        if fault.starts_with("lose") || fault.starts_with("corrupt") {
            assert!(r["retries"].as_u64().unwrap() >= 1, "{fault}: {r}");
        }
    }
    let running = upload(&first, &flash, &p, &[]).1["running"].clone();
    assert_ne!(running, first_id, "a rollback is refused");
    let refusals = [
        (plans("cam-dial.gwn"), "unsigned"),
        (
            sign(dir.path(), "cam-dial", &k2, 99, "mps2-an386"),
            "unknown-key",
        ),
        (
            sign(dir.path(), "cam-dial", &k, 99, "stm32f407"),
            "wrong-board",
        ),
        (
            sign(dir.path(), "cam-dial", &k, 3, "mps2-an386"),
            "rollback",
        ),
    ];
    for (plan, name) in &refusals {
        let (code, r) = upload(plan, &flash, &p, &[]);
        assert_eq!(code, 3, "{name}: {r}");
        assert_eq!(r["refused"]["name"], *name, "{r}");
        assert_eq!(r["running"], running, "{name}: the old plan runs on: {r}");
    }
    // Cut mid-update: the old plan runs after.
    let next = sign(dir.path(), "cam-dial", &k, 100, "mps2-an386");
    let (code, r) = upload(&next, &flash, &p, args!["--fault", "cut=0"]);
    assert_eq!(code, 0, "{r}");
    let (code, r) = upload(&refusals[0].0, &flash, &p, &[]);
    assert_eq!((code, &r["running"]), (3, &running), "{r}");
}

/// QEMU with its UART on a Unix socket (or a pseudo-terminal, as a USB
/// serial adapter's tty would be) and its monitor on a Unix socket, the
/// region and keys loaded.
struct Qemu {
    child: std::process::Child,
    dir: tempfile::TempDir,
    uart: PathBuf,
}

impl Qemu {
    fn with_uart(region: &Path, keys: &Path, pty: bool) -> Qemu {
        let dir = tempfile::tempdir().unwrap();
        let uart = dir.path().join("uart");
        let monitor = dir.path().join("monitor");
        let chardev = if pty {
            "pty,id=u0".to_string()
        } else {
            format!("socket,id=u0,path={},server=on,wait=off", uart.display())
        };
        let mut child = std::process::Command::new(qemu_bin())
            .args(["-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
            .args(["-semihosting-config", "enable=on,target=native", "-chardev"])
            .arg(chardev)
            .args(["-serial", "chardev:u0", "-monitor"])
            .arg(format!("unix:{},server=on,wait=off", monitor.display()))
            .arg("-kernel")
            .arg(elf())
            .arg("-device")
            .arg(format!(
                "loader,file={},addr=0x00030000,force-raw=on",
                region.display()
            ))
            .arg("-device")
            .arg(format!(
                "loader,file={},addr=0x00041000,force-raw=on",
                keys.display()
            ))
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // QEMU's output, read to its end (never closed under it); a pty's
        // name comes on it: "char device redirected to /dev/pts/N (label u0)".
        let (tx, rx) = std::sync::mpsc::channel();
        let out: [Box<dyn std::io::Read + Send>; 2] = [
            Box::new(child.stdout.take().unwrap()),
            Box::new(child.stderr.take().unwrap()),
        ];
        for stream in out {
            let tx = tx.clone();
            std::thread::spawn(move || {
                use std::io::BufRead;
                for line in std::io::BufReader::new(stream)
                    .lines()
                    .map_while(Result::ok)
                {
                    if let Some(at) = line.find("/dev/pts/") {
                        let name = line[at..].split_whitespace().next().unwrap_or("");
                        let _ = tx.send(PathBuf::from(name));
                    }
                }
            });
        }
        let uart = if pty {
            rx.recv_timeout(Duration::from_secs(10))
                .expect("QEMU names its pty")
        } else {
            uart
        };
        for _ in 0..100 {
            if uart.exists() && monitor.exists() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        Qemu { child, dir, uart }
    }

    fn uart(&self) -> PathBuf {
        self.uart.clone()
    }

    /// Stops the machine, saves the PLAN region to `to` and kills QEMU:
    /// a power cut with the memory kept.
    fn cut(mut self, to: &Path) {
        use std::io::{Read, Write};
        let mut m =
            std::os::unix::net::UnixStream::connect(self.dir.path().join("monitor")).unwrap();
        m.set_read_timeout(Some(Duration::from_millis(300)))
            .unwrap();
        let cmd = format!(
            "stop\npmemsave 0x00030000 65536 \"{}\"\nquit\n",
            to.display()
        );
        m.write_all(cmd.as_bytes()).unwrap();
        let mut sink = Vec::new();
        let _ = m.read_to_end(&mut sink);
        let status = self.child.wait().unwrap();
        assert!(status.code().is_some() || !status.success());
        assert_eq!(std::fs::metadata(to).unwrap().len(), 65536);
    }
}

/// An update into the firmware in QEMU, the machine cut off mid-update
/// (after some chunks) and after the commit, restarted from its memory:
/// the old plan runs after the first cut, the new one after the second.
/// The first goes over a Unix socket, the second over a pseudo-terminal.
#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_power_cut_mid_update_leaves_the_old_plan() {
    let dir = tempfile::tempdir().unwrap();
    let (k, p) = keygen(dir.path(), "k");
    let old = sign(dir.path(), "cam-dial", &k, 1, "mps2-an386");
    let new = sign(dir.path(), "tray-beam-calibrate", &k, 2, "mps2-an386");
    // The store with the old plan, and the key region, from the host build.
    let region = dir.path().join("region");
    let (code, r) = upload(&old, &region, &p, &[]);
    assert_eq!(code, 0, "{r}");
    let keys = dir.path().join("keys");
    let pub_hex = std::fs::read_to_string(&p).unwrap();
    let key: Vec<u8> = (0..32)
        .map(|i| u8::from_str_radix(&pub_hex[23 + 2 * i..25 + 2 * i], 16).unwrap())
        .collect();
    let mut key_region = b"GWNK\x01\0\0\0".to_vec();
    key_region.extend_from_slice(&key);
    let crc = gwn_runtime::table::crc32(&key_region);
    key_region.extend_from_slice(&crc.to_le_bytes());
    std::fs::write(&keys, &key_region).unwrap();
    // The second upload over a tty: `gwn upload --serial` sets it raw.
    for (cut, want) in [(Some("cut=9"), "cam-dial"), (None, "tray-beam-calibrate")] {
        let q = Qemu::with_uart(&region, &keys, cut.is_none());
        let mut a = vec![
            "upload".to_string(),
            new.display().to_string(),
            "--serial".into(),
            q.uart().display().to_string(),
        ];
        if let Some(c) = cut {
            a.extend(["--fault".into(), c.into()]);
        }
        let a: Vec<&std::ffi::OsStr> = a.iter().map(std::ffi::OsStr::new).collect();
        let (code, out, err) = gwn(&a);
        assert_eq!(code, 0, "{out}{err}");
        let saved = dir.path().join("saved");
        q.cut(&saved);
        std::fs::copy(&saved, &region).unwrap();
        let task = format!("{want}.toml");
        let plan = if want == "cam-dial" { &old } else { &new };
        let (code, r) = emulate(On::Qemu, plan, &task, args!["--flash", region, "--key", p]);
        assert_eq!(code, 0, "{cut:?}: {r}");
        assert_eq!(r["successes"], r["runs"], "{r}");
    }
}
