//! The documents against the code they describe: the fault-code tables of
//! `docs/firmware.md` (all codes) and `docs/can-protocol.md` (the
//! gripper's), and the CAN example trace, whose frames must decode. The
//! VM suite (`tests/vcan/suite.sh`) checks the same trace against candump.

use gwn_runtime::gripper::frame::{self, Message, NodeId};
use gwn_runtime::Code;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn doc(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Rows `| 49 | `timeout` | ...`: number to name.
fn code_rows(text: &str) -> BTreeMap<u8, String> {
    let mut rows = BTreeMap::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if let [_, n, name, ..] = cells[..] {
            if let (Ok(n), Some(name)) = (n.parse::<u8>(), name.strip_prefix('`')) {
                let name = name.trim_end_matches('`').to_string();
                assert!(rows.insert(n, name).is_none(), "code {n} twice: {line}");
            }
        }
    }
    rows
}

fn check_rows(doc_name: &str, rows: &BTreeMap<u8, String>) {
    for (n, name) in rows {
        let code = Code::from_number(*n).unwrap_or_else(|| panic!("{doc_name}: no code {n}"));
        assert_eq!(code.name(), name, "{doc_name}: code {n}");
    }
}

#[test]
fn the_firmware_doc_lists_every_fault_code() {
    let rows = code_rows(&doc("firmware.md"));
    check_rows("firmware.md", &rows);
    for c in Code::ALL {
        assert!(
            rows.contains_key(&c.number()),
            "firmware.md lacks {}",
            c.name()
        );
    }
}

#[test]
fn the_can_protocol_doc_names_its_codes_right() {
    let rows = code_rows(&doc("can-protocol.md"));
    assert!(rows.len() >= 10, "{rows:?}");
    check_rows("can-protocol.md", &rows);
}

/// The example's frames, as candump -L writes them, are the gripper
/// protocol's (node 0x10): each decodes, commands alternate with their
/// replies, and sequence numbers count up.
#[test]
fn the_can_example_trace_decodes() {
    let text = doc("can-protocol.md");
    let start = text.find("<!-- trace:begin -->").unwrap();
    let end = text.find("<!-- trace:end -->").unwrap();
    let node = NodeId::new(0x10).unwrap();
    let mut seq = 0;
    let mut frames = 0;
    for line in text[start..end]
        .lines()
        .filter_map(|l| l.strip_prefix("vcan0 "))
    {
        let (id, data) = line.split_once('#').unwrap();
        let id = u16::from_str_radix(id, 16).unwrap();
        let bytes: Vec<u8> = (0..data.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&data[i..i + 2], 16).unwrap())
            .collect();
        match frame::decode(node, id, &bytes) {
            Ok(Message::Command(c)) => {
                assert_eq!(c.seq(), seq + 1, "{line}");
                seq = c.seq();
            }
            Ok(Message::Reply(r)) => assert_eq!(r.seq(), seq, "{line}"),
            other => panic!("{line}: {other:?}"),
        }
        frames += 1;
    }
    assert!(frames >= 6, "only {frames} frames in the example");
}

/// The README's figures on the shipped tables, and the step counts task
/// files state in their comments, recomputed from `plans/`.
#[test]
fn the_readme_s_table_figures_are_the_shipped_plans() {
    use gwn_runtime::table::Wire;
    use gwn_runtime::Plan;
    let readme =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../README.md"))
            .unwrap();
    let plans = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../plans");
    let (mut header, mut per_node, mut size) =
        ((usize::MAX, 0), (f64::MAX, 0.0f64), (usize::MAX, 0));
    let mut depth = BTreeMap::new();
    for entry in std::fs::read_dir(&plans).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "gwn") {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        let plan = Plan::parse(&bytes).unwrap();
        let wire: Wire<'_> = postcard::from_bytes(&bytes[..bytes.len() - 4]).unwrap();
        let h = postcard::to_allocvec(&wire.header).unwrap().len();
        let b = bytes.len() as f64 / f64::from(plan.node_count());
        header = (header.0.min(h), header.1.max(h));
        per_node = (per_node.0.min(b), per_node.1.max(b));
        size = (size.0.min(bytes.len()), size.1.max(bytes.len()));
        depth.insert(
            path.file_stem().unwrap().to_string_lossy().into_owned(),
            plan.max_depth(),
        );
    }
    let claims = [
        format!("{}–{}-byte header", header.0, header.1),
        format!("{:.1}–{:.1} bytes per node", per_node.0, per_node.1),
        format!("shipped plans are {} to {}", size.0, size.1),
    ];
    let flat = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    for c in claims {
        assert!(flat.contains(&c), "the README should say \"{c}\"");
    }
    // The shipped tray table: `| part (`tray-X`) | N steps… | N steps or no plan… |`.
    let mut rows = 0;
    for line in readme.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let [_, part, with, without, _] = cells[..] else {
            continue;
        };
        let Some(stem) = part.split('`').nth(1).filter(|s| s.starts_with("tray-")) else {
            continue;
        };
        rows += 1;
        for (cell, plan) in [(with, stem.to_string()), (without, format!("{stem}.blind"))] {
            let said = cell.split(' ').next().unwrap_or("");
            match depth.get(&plan) {
                Some(d) => assert!(
                    cell.starts_with(&format!("{d} steps")),
                    "README: {stem}: \"{cell}\", but {plan}.gwn takes {d} steps"
                ),
                None => assert_eq!(said, "no", "README: {stem}: {plan}.gwn is not shipped"),
            }
        }
    }
    assert_eq!(rows, 5, "the README's table of shipped tray plans");
    let trapezoid = std::fs::read_to_string(plans.join("tray-trapezoid.toml")).unwrap();
    let said = format!(
        "{} steps with the two # beams, {} blind",
        depth["tray-trapezoid"], depth["tray-trapezoid.blind"]
    );
    let flat = trapezoid.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&said),
        "tray-trapezoid.toml should say \"{said}\""
    );
}
