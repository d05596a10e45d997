//! The `gwn` command line: outputs, `--json` fields and exit codes.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

// Lives in the CLI package's own tests so that cargo builds `gwn` first and
// sets CARGO_BIN_EXE_gwn; from another package the binary may not exist yet.
fn gwn() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gwn"))
}

fn plans_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../plans")
}

fn plan_path(name: &str) -> String {
    plans_dir().join(name).display().to_string()
}

fn json(out: &[u8]) -> serde_json::Value {
    serde_json::from_slice(out).unwrap()
}

#[test]
fn plan_writes_a_table_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("st.gwn");
    let a = gwn()
        .args([
            "plan",
            &plan_path("short-tall.toml"),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ])
        .assert()
        .success();
    let v = json(&a.get_output().stdout);
    assert_eq!(v["solvable"], true);
    assert_eq!(v["worst_case_steps"], 2);
    assert_eq!(v["table_nodes"], 3);
    for field in ["belief_nodes", "table_bytes", "plan_ms"] {
        assert!(v[field].is_number(), "{field}");
    }
    assert_eq!(v["table_bytes"], std::fs::read(&out).unwrap().len());
    // Only the table is left in the directory: the write was atomic.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// `gwn plan` and `gwn explain` name a plan by the same id: its CRC-32.
#[test]
fn plan_and_explain_print_the_same_id() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cd.gwn");
    let a = gwn()
        .args(["plan", &plan_path("cam-dial.toml"), "-o"])
        .arg(&out)
        .arg("--json")
        .assert()
        .success();
    let id = json(&a.get_output().stdout)["plan_id"]
        .as_str()
        .unwrap()
        .to_string();
    let bytes = std::fs::read(&out).unwrap();
    let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap());
    assert_eq!(id, format!("{crc:08x}"));
    let e = gwn().arg("explain").arg(&out).assert().success();
    let text = String::from_utf8(e.get_output().stdout.clone()).unwrap();
    assert!(
        text.starts_with(&format!("plan {id} for the finite domain")),
        "{text}"
    );
    let p = gwn()
        .args(["plan", &plan_path("cam-dial.toml"), "-o"])
        .arg(&out)
        .assert()
        .success();
    let text = String::from_utf8(p.get_output().stdout.clone()).unwrap();
    assert!(text.contains(&format!("plan id {id}")), "{text}");
}

/// `--format hex` places the very table at the board's PLAN address.
#[test]
fn plans_are_written_as_intel_hex_at_the_plan_address() {
    let dir = tempfile::tempdir().unwrap();
    let (bin, hex) = (dir.path().join("t.gwn"), dir.path().join("t.hex"));
    gwn()
        .args(["plan", &plan_path("tray-rectangle.toml"), "-o"])
        .arg(&bin)
        .assert()
        .success();
    for (base, address) in [("stm32f407", 0x0808_0000u32), ("0x00030000", 0x0003_0000)] {
        gwn()
            .args(["plan", &plan_path("tray-rectangle.toml"), "--format", "hex"])
            .args(["--base", base, "-o"])
            .arg(&hex)
            .assert()
            .success();
        let text = std::fs::read_to_string(&hex).unwrap();
        let (mut upper, mut bytes, mut start) = (0u32, Vec::new(), None);
        for record in ihex::Reader::new(&text) {
            match record.unwrap() {
                ihex::Record::ExtendedLinearAddress(h) => upper = u32::from(h) << 16,
                ihex::Record::Data { offset, value } => {
                    let at = upper + u32::from(offset);
                    start.get_or_insert(at);
                    assert_eq!(at, start.unwrap() + bytes.len() as u32);
                    bytes.extend(value);
                }
                ihex::Record::EndOfFile => {}
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(start, Some(address));
        assert_eq!(bytes, std::fs::read(&bin).unwrap());
    }
    let a = gwn()
        .args([
            "plan",
            &plan_path("short-tall.toml"),
            "--base",
            "somewhere",
            "-o",
        ])
        .arg(&hex)
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("--base somewhere") && err.contains("stm32f407"),
        "{err}"
    );
}

#[test]
fn unsolvable_exits_2_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("noisy.gwn");
    let a = gwn()
        .args([
            "plan",
            &plan_path("short-tall-noisy.toml"),
            "-o",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("BEAM can always answer 0, which never separates SHORT from TALL"),
        "{err}"
    );
    assert!(!out.exists());
    let a = gwn()
        .args([
            "plan",
            &plan_path("short-tall-noisy.toml"),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ])
        .assert()
        .code(2);
    let v = json(&a.get_output().stdout);
    assert_eq!(v["solvable"], false);
    assert!(v["worst_case_steps"].is_null());
}

#[test]
fn bad_input_exits_1_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("bad.toml");
    std::fs::write(&task, "domain = \"finite\"\nname = \"x\"\n[finite]\nstates = [\"A\"]\ninitial = [\"B\"]\ngoals = [[\"A\"]]\n").unwrap();
    let a = gwn()
        .args(["plan", task.to_str().unwrap(), "-o", "x.gwn"])
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("bad.toml:5:") && err.contains("unknown state \"B\""),
        "{err}"
    );
    // A plan that is not a table.
    let a = gwn()
        .args(["explain", task.to_str().unwrap()])
        .assert()
        .code(1);
    assert!(String::from_utf8_lossy(&a.get_output().stderr).contains("not a valid plan"));
    gwn()
        .args(["explain", "/no/such/file.gwn"])
        .assert()
        .code(1);
}

#[test]
fn explain_verify_simulate_dot() {
    let table = plan_path("short-tall.gwn");
    let task = plan_path("short-tall.toml");
    let a = gwn()
        .args(["explain", &table, "--task", &task])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(
        text.contains("SENSE BEAM")
            && text.contains("ROTATE -> n2")
            && text.contains("{SHORT, TALL}"),
        "{text}"
    );

    let a = gwn()
        .args(["verify", &table, &task, "--json"])
        .assert()
        .success();
    let v = json(&a.get_output().stdout);
    assert_eq!(v["ok"], true);
    assert_eq!(v["worst_case_steps"], 2);

    for nature in ["adversarial", "random"] {
        let a = gwn()
            .args([
                "simulate", &table, &task, "--nature", nature, "--trials", "50", "--seed", "3",
                "--json",
            ])
            .assert()
            .success();
        let v = json(&a.get_output().stdout);
        assert_eq!(v["successes"], 50);
        assert_eq!(v["faults"], 0);
    }

    let a = gwn()
        .args(["dot", &table, "--task", &task])
        .assert()
        .success();
    let dot = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(dot.starts_with("digraph") && dot.contains("BEAM=0") && dot.contains("peripheries=2"));
}

#[test]
fn verify_rejects_a_plan_for_another_task() {
    // short-tall's plan ends in {SHORT}; make SHORT's goal unreachable by it.
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("other.toml");
    let text = std::fs::read_to_string(plans_dir().join("short-tall.toml")).unwrap();
    std::fs::write(
        &task,
        text.replace(
            "consistent = { SHORT = [\"1\"], TALL = [\"0\"] }",
            "consistent = { SHORT = [\"0\", \"1\"], TALL = [\"0\"] }",
        ),
    )
    .unwrap();
    let a = gwn()
        .args([
            "verify",
            &plan_path("short-tall.gwn"),
            task.to_str().unwrap(),
        ])
        .assert()
        .code(3);
    let out = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(
        out.contains("claims goal {SHORT} but the state may be {TALL}"),
        "{out}"
    );
    gwn()
        .args([
            "simulate",
            &plan_path("short-tall.gwn"),
            task.to_str().unwrap(),
            "--json",
        ])
        .assert()
        .code(3);
}

#[test]
fn scripted_nature() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("nature.txt");
    std::fs::write(
        &script,
        "# start tall\nstate TALL\nreading 0\noutcome SHORT\n",
    )
    .unwrap();
    let arg = format!("script:{}", script.display());
    let a = gwn()
        .args([
            "simulate",
            &plan_path("short-tall.gwn"),
            &plan_path("short-tall.toml"),
            "--nature",
            &arg,
            "--json",
        ])
        .assert()
        .success();
    let v = json(&a.get_output().stdout);
    assert_eq!(v["trials"], 1);
    assert_eq!(v["max_steps"], 2);
    // A reading the model forbids in that state is a script error.
    std::fs::write(&script, "state TALL\nreading 1\n").unwrap();
    let a = gwn()
        .args([
            "simulate",
            &plan_path("short-tall.gwn"),
            &plan_path("short-tall.toml"),
            "--nature",
            &arg,
        ])
        .assert()
        .code(1);
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("nature.txt:2:") && err.contains("can only read 0"),
        "{err}"
    );
}

#[test]
fn shipped_tables_are_what_plan_writes_today() {
    let dir = plans_dir();
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        check_shipped(&path, &[], "");
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("domain = \"tray\"") {
            // Tray tasks ship their sensorless plan beside the sensing one.
            check_shipped(&path, &["--no-sensing"], ".blind");
        }
        checked += 1;
    }
    assert!(checked >= 11);
    // Stochastic plans ship as X.OBJ.gwn, OBJ the objective with '-' for
    // ':' (short-tall-noisy.chance-0.97.gwn).
    let mut stochastic = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let Some((task, objective)) = name
            .strip_suffix(".gwn")
            .and_then(|s| s.split_once('.'))
            .filter(|(_, o)| *o != "blind")
        else {
            continue;
        };
        let objective = objective.replacen('-', ":", 1);
        let suffix = format!(".{}", objective.replacen(':', "-", 1));
        check_shipped(
            &dir.join(format!("{task}.toml")),
            &["--objective", &objective],
            &suffix,
        );
        stochastic += 1;
    }
    assert!(stochastic >= 1);
}

/// `path`'s table (`X{suffix}.gwn`) and explanation, if shipped, are what
/// `gwn plan {args}` and `gwn explain` write today.
fn check_shipped(path: &Path, args: &[&str], suffix: &str) {
    let stem = path.with_extension("");
    let table = PathBuf::from(format!("{}{suffix}.gwn", stem.display()));
    let explained = PathBuf::from(format!("{}{suffix}.explain.txt", stem.display()));
    let tmp = tempfile::tempdir().unwrap();
    let fresh = tmp.path().join("fresh.gwn");
    let code = gwn()
        .args([
            "plan",
            path.to_str().unwrap(),
            "-o",
            fresh.to_str().unwrap(),
        ])
        .args(args)
        .output()
        .unwrap()
        .status
        .code();
    match code {
        Some(0) => assert_eq!(
            std::fs::read(&fresh).unwrap(),
            std::fs::read(&table).unwrap_or_default(),
            "{} is stale: run scripts/replan",
            table.display()
        ),
        Some(2) => assert!(
            !Path::new(&table).exists(),
            "{} should not exist",
            table.display()
        ),
        other => panic!("gwn plan {} exited {other:?}", path.display()),
    }
    if explained.exists() {
        let out = gwn()
            .args([
                "explain",
                table.to_str().unwrap(),
                "--task",
                path.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            std::fs::read_to_string(&explained).unwrap(),
            "{} is stale: run scripts/replan",
            explained.display()
        );
    }
}

#[test]
fn batch_reports_each_vertex_count() {
    let a = gwn()
        .args([
            "batch",
            "--random",
            "3",
            "--vertices",
            "4",
            "--seed",
            "2",
            "--json",
        ])
        .assert()
        .success();
    let v = json(&a.get_output().stdout);
    let settings = v["settings"].as_array().unwrap();
    assert_eq!(settings.len(), 1);
    let s = &settings[0];
    assert_eq!(s["vertices"], 4);
    assert_eq!(s["parts"], 3);
    for key in ["orientable_with_sensing", "orientable_without"] {
        let f = s[key].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&f), "{key} {f}");
    }
    // The histogram counts the orientable parts.
    let counted: u64 = s["steps_with_sensing"]
        .as_object()
        .unwrap()
        .values()
        .map(|c| c.as_u64().unwrap())
        .sum();
    let f = s["orientable_with_sensing"].as_f64().unwrap();
    assert_eq!(counted as f64, (f * 3.0).round());
    gwn()
        .args(["batch", "--random", "1", "--vertices", "2"])
        .assert()
        .code(1);
    let task = plan_path("short-tall.toml");
    gwn()
        .args(["batch", "--random", "1", "--task", &task])
        .assert()
        .code(1);
}

#[test]
fn plot_draws_a_tray_task() {
    let dir = tempfile::tempdir().unwrap();
    gwn()
        .args([
            "plot",
            &plan_path("tray-rectangle.toml"),
            "-o",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .success();
    let tray = std::fs::read_to_string(dir.path().join("tray.svg")).unwrap();
    // Two beams, each drawn at both ends of its interval; 8 start poses.
    assert_eq!(tray.matches("stroke-dasharray").count(), 4);
    assert_eq!(tray.matches("<polygon").count(), 8);
    let plan = std::fs::read_to_string(dir.path().join("plan.svg")).unwrap();
    assert!(plan.contains("2 steps") && plan.contains("BEAM1-W"));
    // Only sensing orients the rectangle: no sensorless picture.
    assert!(!dir.path().join("plan-blind.svg").exists());
}

/// Plotting into a folder of another task's plots leaves only this task's
/// among the names plot writes; other files stay.
#[test]
fn plot_leaves_no_other_tasks_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let plot = |task: &str| -> Vec<String> {
        gwn()
            .args(["plot", &plan_path(task), "-o", d.to_str().unwrap()])
            .assert()
            .success();
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    // The triangle has a sensorless plan, the rectangle none.
    assert_eq!(
        plot("tray-triangle.toml"),
        ["notes.txt", "plan-blind.svg", "plan.svg", "tray.svg"]
    );
    assert_eq!(
        plot("tray-rectangle.toml"),
        ["notes.txt", "plan.svg", "tray.svg"]
    );
    std::fs::write(d.join("plan-blind.svg"), "<svg/>").unwrap();
    assert_eq!(
        plot("squeeze-rectangle.toml"),
        [
            "diameter.svg",
            "notes.txt",
            "part.svg",
            "plan.svg",
            "squeeze.svg"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "mine"
    );
}
