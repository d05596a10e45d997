//! `gwn emulate`: plans on the controller application, with the host
//! playing nature over its serial link. Every case runs on the application
//! compiled for the host (`--host`); the `qemu_` tests run the same cases
//! on the mps2-an386 firmware in QEMU. Those need `scripts/firmware
//! mps2-an386` (and its tray-only variant) and `scripts/qemu-setup`, so
//! `cargo test` leaves them out and `scripts/test` runs them with
//! `--ignored`; there they fail, never skip, if anything is missing.

use assert_cmd::Command;
use gwn_runtime::table::crc32;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn plan(name: &str) -> PathBuf {
    repo().join("plans").join(name)
}

/// The firmware ELF `scripts/firmware` leaves beside the gwn binary.
fn elf(name: &str) -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_gwn"))
        .parent()
        .unwrap()
        .join("../firmware")
        .join(name)
}

#[derive(Clone, Copy)]
enum On {
    Host,
    Qemu,
}

fn emulate(on: On, plan: &Path, task: &str, extra: &[&str]) -> (i32, serde_json::Value) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gwn"));
    cmd.arg("emulate")
        .arg(plan)
        .arg(repo().join("plans").join(task))
        .arg("--json")
        .args(extra);
    match on {
        On::Host => {
            cmd.arg("--host");
        }
        On::Qemu => {
            cmd.arg("--qemu")
                .arg(repo().join("target/tools/bin/qemu-system-arm"));
            if !extra.contains(&"--firmware") {
                cmd.arg("--firmware").arg(elf("gwn-mps2-an386.elf"));
            }
        }
    }
    let out = cmd.output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let json = serde_json::from_str(&text).unwrap_or_else(|e| {
        panic!(
            "{}: {e}\nstdout: {text}\nstderr: {}",
            plan.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), json)
}

const SHIPPED: &[&str] = &[
    "short-tall",
    "cam-dial",
    "squeeze-triangle",
    "squeeze-sensing",
    "tray-rectangle",
    "tray-triangle",
    "tray-allen-wrench",
];

/// Finite, squeeze and tray plans under adversarial nature: every initial
/// state and every choice of nature, and every run reaches its goal.
fn shipped_plans_reach_their_goals(on: On) {
    for name in SHIPPED {
        let (code, r) = emulate(
            on,
            &plan(&format!("{name}.gwn")),
            &format!("{name}.toml"),
            &[],
        );
        assert_eq!(code, 0, "{name}: {r}");
        assert_eq!(r["successes"], r["runs"], "{name}: {r}");
        assert!(r["runs"].as_u64().unwrap() >= 2, "{name}: {r}");
        assert_eq!(r["exhaustive"], true, "{name}: {r}");
        assert_eq!(r["max_steps"], r["stated_depth"], "{name}: {r}");
        assert_eq!(r["refused"], serde_json::Value::Null);
        assert_eq!(r["faults"], serde_json::json!({}));
        assert_eq!(r["exit_status"], 0);
        if let On::Qemu = on {
            assert_eq!(r["qemu_exit"], 0, "{name}: {r}");
            assert!(r["stack_used"].as_u64().unwrap() > 256, "{name}: {r}");
        }
    }
}

/// Plans a controller must refuse, each with its fault code.
fn bad_plans(dir: &Path) -> Vec<(PathBuf, &'static str, u8, &'static str)> {
    let good = std::fs::read(plan("cam-dial.gwn")).unwrap();
    let mut cases = Vec::new();
    let mut write = |name: &str, bytes: &[u8], task: &'static str, code: u8, what: &'static str| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        cases.push((p, task, code, what));
    };
    let mut flipped = good.clone();
    flipped[20] ^= 0x08;
    write("flipped.gwn", &flipped, "cam-dial.toml", 7, "crc-mismatch");
    write(
        "truncated.gwn",
        &good[..good.len() - 9],
        "cam-dial.toml",
        3,
        "truncated",
    );
    write("empty.gwn", &[], "cam-dial.toml", 2, "no-plan");
    // A future table format: version 4, with a correct CRC.
    let mut future = good.clone();
    assert_eq!(future[4], 1, "the version byte follows the magic");
    future[4] = 4;
    let n = future.len() - 4;
    let crc = crc32(&future[..n]).to_le_bytes();
    future[n..].copy_from_slice(&crc);
    write(
        "future.gwn",
        &future,
        "cam-dial.toml",
        5,
        "unsupported-version",
    );
    // A version-2 table promising a success probability of 2.
    let mut promise = stochastic_table();
    let success = promise.len() - 4 - 40 + 16;
    promise[success..success + 8].copy_from_slice(&2.0f64.to_le_bytes());
    let n = promise.len() - 4;
    let crc = crc32(&promise[..n]).to_le_bytes();
    promise[n..].copy_from_slice(&crc);
    write(
        "promise.gwn",
        &promise,
        "short-tall.toml",
        19,
        "bad-promise",
    );
    // A tray plan whose rig section is no servo calibration.
    let tray = std::fs::read(plan("tray-rectangle.gwn")).unwrap();
    let p = gwn_runtime::Plan::parse(&tray).unwrap();
    let mut rig = p.rig_config().to_vec();
    rig[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    let bad = rebuilt(&p, p.domain(), &rig);
    write(
        "bad-rig.gwn",
        &bad,
        "tray-rectangle.toml",
        17,
        "bad-rig-config",
    );
    // Servos of endless range: every pulse would be the centre one.
    let mut rig = p.rig_config().to_vec();
    rig[24..28].copy_from_slice(&f32::INFINITY.to_le_bytes());
    let endless = rebuilt(&p, p.domain(), &rig);
    let (task, bad) = ("tray-rectangle.toml", "bad-rig-config");
    write("endless-servo.gwn", &endless, task, 17, bad);
    write(
        "no-servos.gwn",
        &rebuilt(&p, p.domain(), &[]),
        task,
        17,
        bad,
    );
    // A squeeze plan relabelled finite, its gripper section dropped; one
    // without its gripper section; one with the tray's servo section.
    let squeeze = std::fs::read(plan("squeeze-sensing.gwn")).unwrap();
    let s = gwn_runtime::Plan::parse(&squeeze).unwrap();
    let task = "squeeze-sensing.toml";
    let finite = rebuilt(&s, gwn_runtime::DomainKind::Finite, &[]);
    write("relabelled.gwn", &finite, task, 15, "foreign-record");
    let bare = rebuilt(&s, s.domain(), &[]);
    write("no-gripper.gwn", &bare, task, 17, "bad-rig-config");
    let crossed = rebuilt(&s, s.domain(), p.rig_config());
    write("tray-section.gwn", &crossed, task, 15, "foreign-record");
    cases
}

/// `plan`'s table again, labelled `domain`, with another rig section.
fn rebuilt(p: &gwn_runtime::Plan<'_>, domain: gwn_runtime::DomainKind, rig: &[u8]) -> Vec<u8> {
    use gwn_runtime::table::{self, Parts, Sections};
    let h = p.header();
    let bytes_of =
        |count: u16, f: &dyn Fn(u16) -> [u8; 8]| -> Vec<u8> { (0..count).flat_map(f).collect() };
    let actions = bytes_of(p.action_count(), &|i| p.action(i).unwrap().encode());
    let sensors = bytes_of(p.sensor_count(), &|i| p.sensor(i).unwrap().encode());
    let nodes: Vec<u8> = (0..p.node_count())
        .flat_map(|i| p.node(i).unwrap().encode())
        .collect();
    let mut edges = Vec::new();
    for i in 0..p.node_count() {
        if let Some(gwn_runtime::Node::Sense { sensor, first_edge }) = p.node(i) {
            let n = p.sensor(sensor).unwrap().branches();
            for b in 0..n {
                let e = p.child(first_edge, b).unwrap_or(table::NO_BRANCH);
                let at = (usize::from(first_edge) + usize::from(b)) * 2;
                if edges.len() < at + 2 {
                    edges.resize(at + 2, 0);
                }
                edges[at..at + 2].copy_from_slice(&e.to_le_bytes());
            }
        }
    }
    let parts = Parts {
        domain,
        goals: h.goals,
        root: h.root,
        max_depth: h.max_depth,
        sections: Sections {
            actions: &actions,
            sensors: &sensors,
            nodes: &nodes,
            edges: &edges,
            data: p.data(),
            rig,
            promise: p.promise_section(),
            identity: &[],
        },
    };
    let mut out = vec![0; table::encoded_len_bound(&parts)];
    let len = table::write(&parts, &mut out).unwrap();
    out.truncate(len);
    out
}

fn bad_plans_are_refused(on: On) {
    let dir = tempfile::tempdir().unwrap();
    for (p, task, code, name) in bad_plans(dir.path()) {
        let (exit, r) = emulate(on, &p, task, &[]);
        assert_eq!(exit, 3, "{name}: {r}");
        assert_eq!(r["refused"]["code"], code, "{name}: {r}");
        assert_eq!(r["refused"]["name"], name, "{name}: {r}");
        assert_eq!(r["runs"], 0);
        assert_eq!(r["exit_status"], code, "{name}: {r}");
        if let On::Qemu = on {
            assert_eq!(r["qemu_exit"], code, "{name}: {r}");
        }
    }
}

/// A host that stops answering mid-plan: the controller's timeout fault,
/// its safe state, reported; nothing hangs.
fn a_silent_host_ends_in_a_timeout(on: On) {
    let (exit, r) = emulate(
        on,
        &plan("cam-dial.gwn"),
        "cam-dial.toml",
        &["--fault", "silent-after=2"],
    );
    assert_eq!(exit, 3, "{r}");
    assert_eq!(r["faults"], serde_json::json!({"timeout": 1}), "{r}");
    assert_eq!(r["safe_after_faults"], true, "{r}");
    assert_eq!(r["exit_status"], 49, "{r}");
    assert!(r["seconds"].as_f64().unwrap() < 10.0, "{r}");
}

/// A reading outside the model: unexpected-reading, then the safe state.
fn a_reading_outside_the_model_faults(on: On) {
    let (exit, r) = emulate(
        on,
        &plan("short-tall.gwn"),
        "short-tall.toml",
        &["--fault", "bad-reading=1"],
    );
    assert_eq!(exit, 3, "{r}");
    assert_eq!(
        r["faults"],
        serde_json::json!({"unexpected-reading": 1}),
        "{r}"
    );
    assert_eq!(r["safe_after_faults"], true, "{r}");
    assert_eq!(r["exit_status"], 32, "{r}");
    // The other run still reaches its goal.
    assert_eq!(r["successes"], 1, "{r}");
}

/// The Intel HEX image `gwn plan --format hex` writes runs as its table.
fn a_hex_plan_runs(on: On) {
    let dir = tempfile::tempdir().unwrap();
    let hex = dir.path().join("squeeze-sensing.hex");
    let task = plan("squeeze-sensing.toml");
    let a = assert_cmd::Command::new(env!("CARGO_BIN_EXE_gwn"))
        .arg("plan")
        .arg(&task)
        .args(["--format", "hex", "-o"])
        .arg(&hex)
        .assert();
    a.success();
    let (exit, r) = emulate(on, &hex, "squeeze-sensing.toml", &[]);
    assert_eq!(exit, 0, "{r}");
    assert_eq!(r["successes"], r["runs"], "{r}");
    assert_eq!(r["exhaustive"], true, "{r}");
}

/// A stochastic short-tall plan (table version 2): sense BEAM; unbroken
/// (SHORT) ends hopeful of goal SHORT with p 0.95, broken (TALL) gives up.
/// Every run finishes: one hopeful end whose goal holds, one give-up, no
/// fault and no wrong goal, and the controller exits 0.
fn stochastic_table() -> Vec<u8> {
    use gwn_runtime::table::{self, Node, Objective, Parts, Promise, Sections};
    use gwn_runtime::{DomainKind, Sensor};
    let nodes: Vec<u8> = [
        Node::Sense {
            sensor: 0,
            first_edge: 0,
        },
        Node::GiveUp,
        Node::Hopeful { goal: 0, leaf: 0 },
    ]
    .iter()
    .flat_map(|n| n.encode())
    .collect();
    let edges: Vec<u8> = [1u16, 2].iter().flat_map(|e| e.to_le_bytes()).collect();
    let sensor = Sensor::Finite {
        index: 0,
        readings: 2,
    }
    .encode();
    let promise = Promise {
        objective: Objective::Chance { at_least: 0.5 },
        success: 0.475,
        expected_steps: 1.0,
    };
    let mut section = vec![0; Promise::encoded_len(1)];
    promise.encode_into(&[0.95], &mut section).unwrap();
    let parts = Parts {
        domain: DomainKind::Finite,
        goals: 1,
        root: 0,
        max_depth: 1,
        sections: Sections {
            sensors: &sensor,
            nodes: &nodes,
            edges: &edges,
            promise: &section,
            ..Default::default()
        },
    };
    let mut out = vec![0; table::encoded_len_bound(&parts)];
    let n = table::write(&parts, &mut out).unwrap();
    out.truncate(n);
    out
}

fn a_stochastic_plan_finishes_hopeful_or_gives_up(on: On) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short-tall-hopeful.gwn");
    std::fs::write(&path, stochastic_table()).unwrap();
    let (exit, r) = emulate(on, &path, "short-tall.toml", &[]);
    assert_eq!(exit, 0, "{r}");
    assert_eq!(r["runs"], 2, "{r}");
    assert_eq!(r["exhaustive"], true, "{r}");
    assert_eq!(r["hopeful"], 1, "{r}");
    assert_eq!(r["hopeful_right"], 1, "{r}");
    assert_eq!(r["gave_up"], 1, "{r}");
    assert_eq!(r["successes"], 1, "{r}");
    assert_eq!(r["wrong_goal"], 0, "{r}");
    assert_eq!(r["faults"], serde_json::json!({}), "{r}");
    assert_eq!(r["exit_status"], 0, "{r}");
    assert_eq!(r["first_failure"], serde_json::Value::Null, "{r}");
}

/// A random nature on the controller draws from the task's
/// probabilities: the shipped chance plan's exact figures (success 0.995,
/// 2.055 expected steps: `gwn verify`) lie in the 95% intervals.
fn random_runs_hold_the_exact_figures(on: On) {
    let p = plan("short-tall-noisy.chance-0.97.gwn");
    let extra = ["--nature", "random", "--runs", "2000", "--seed", "3"];
    let (code, r) = emulate(on, &p, "short-tall-noisy.toml", &extra);
    assert_eq!(code, 0, "{r}");
    let inside = |k: &str, x: f64| {
        let i = r[k].as_array().unwrap();
        i[0].as_f64().unwrap() <= x && x <= i[1].as_f64().unwrap()
    };
    assert!(inside("success_interval", 0.995), "{r}");
    assert!(inside("mean_steps_interval", 2.055), "{r}");
}

#[test]
fn host_random_runs_hold_the_exact_figures() {
    random_runs_hold_the_exact_figures(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_random_runs_hold_the_exact_figures() {
    random_runs_hold_the_exact_figures(On::Qemu);
}

#[test]
fn host_stochastic_plan_finishes_hopeful_or_gives_up() {
    a_stochastic_plan_finishes_hopeful_or_gives_up(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_stochastic_plan_finishes_hopeful_or_gives_up() {
    a_stochastic_plan_finishes_hopeful_or_gives_up(On::Qemu);
}

#[test]
fn host_hex_plan_runs() {
    a_hex_plan_runs(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_hex_plan_runs() {
    a_hex_plan_runs(On::Qemu);
}

#[test]
fn host_shipped_plans_reach_their_goals() {
    shipped_plans_reach_their_goals(On::Host);
}

#[test]
fn host_bad_plans_are_refused() {
    bad_plans_are_refused(On::Host);
}

#[test]
fn host_silent_host_ends_in_a_timeout() {
    a_silent_host_ends_in_a_timeout(On::Host);
}

#[test]
fn host_reading_outside_the_model_faults() {
    a_reading_outside_the_model_faults(On::Host);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_shipped_plans_reach_their_goals() {
    shipped_plans_reach_their_goals(On::Qemu);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_bad_plans_are_refused() {
    bad_plans_are_refused(On::Qemu);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_silent_host_ends_in_a_timeout() {
    a_silent_host_ends_in_a_timeout(On::Qemu);
}

#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_reading_outside_the_model_faults() {
    a_reading_outside_the_model_faults(On::Qemu);
}

/// A controller built for tray plans only refuses a finite plan.
#[test]
#[ignore = "needs the firmware and QEMU: scripts/test runs it"]
fn qemu_a_domain_the_board_cannot_run_is_refused() {
    let tray_only = elf("gwn-mps2-an386-tray-only.elf");
    let fw = tray_only.to_str().unwrap();
    let (exit, r) = emulate(
        On::Qemu,
        &plan("cam-dial.gwn"),
        "cam-dial.toml",
        &["--firmware", fw],
    );
    assert_eq!(exit, 3, "{r}");
    assert_eq!(r["refused"]["name"], "wrong-domain", "{r}");
    assert_eq!(r["qemu_exit"], 16, "{r}");
    let (exit, r) = emulate(
        On::Qemu,
        &plan("tray-rectangle.gwn"),
        "tray-rectangle.toml",
        &["--firmware", fw],
    );
    assert_eq!(exit, 0, "{r}");
}
