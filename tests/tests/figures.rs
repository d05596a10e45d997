//! The README's measured figures against their records: every block
//! `<!-- figures:GROUP -->` … `<!-- /figures -->` must be exactly what its
//! records in `docs/figures/GROUP/` render to, every group of records must
//! have its block, and each block names the command and task files behind
//! it. `cargo xtask figures` writes the records and then runs this test with
//! `GWN_BLESS=1`, which rewrites the blocks instead of comparing them.
//! Targets are judged here, from the records: "met" or "missed" is never
//! typed by hand.

#[path = "figures/render.rs"]
mod render;
#[path = "figures/render_squeeze.rs"]
mod render_squeeze;
#[path = "figures/render_tray.rs"]
mod render_tray;

use render::Records;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every group's records, by group and name.
fn records() -> BTreeMap<String, Records> {
    let dir = root().join("docs/figures");
    let mut all = BTreeMap::new();
    for group in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let group = group.unwrap().path();
        if !group.is_dir() {
            continue;
        }
        let mut records = Records::new();
        for f in std::fs::read_dir(&group).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == "json") {
                let text = std::fs::read_to_string(&f).unwrap();
                let v: serde_json::Value =
                    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                let name = f.file_stem().unwrap().to_string_lossy().into_owned();
                records.insert(name, v);
            }
        }
        let name = group.file_name().unwrap().to_string_lossy().into_owned();
        all.insert(name, records);
    }
    all
}

const OPEN: &str = "<!-- figures:";
const CLOSE: &str = "<!-- /figures -->";

/// The README's blocks: group, and the byte range of the text inside.
fn blocks(readme: &str) -> Vec<(String, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = readme[at..].find(OPEN) {
        let start = at + i;
        let head_end = start + readme[start..].find("-->").expect("an open marker ends") + 3;
        let group = readme[start + OPEN.len()..head_end - 3].trim().to_string();
        let end = head_end
            + readme[head_end..]
                .find(CLOSE)
                .unwrap_or_else(|| panic!("figures:{group} has no {CLOSE}"));
        out.push((group, head_end..end));
        at = end + CLOSE.len();
    }
    out
}

#[test]
fn every_readme_figure_matches_its_records() {
    let path = root().join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let all = records();
    let blocks = blocks(&readme);
    let named: Vec<&String> = blocks.iter().map(|(g, _)| g).collect();
    for group in all.keys() {
        assert!(
            named.contains(&group),
            "docs/figures/{group} has no <!-- figures:{group} --> block in the README"
        );
    }
    let mut blessed = readme.clone();
    let mut wrong = Vec::new();
    // From the end, so that earlier ranges stay valid while blessing.
    for (group, range) in blocks.iter().rev() {
        let text = render::group(group, &all)
            .unwrap_or_else(|e| panic!("figures:{group}: {e} (docs/figures/{group}/)"));
        let text = format!("\n{text}\n");
        if readme[range.clone()] != text {
            wrong.push(format!(
                "figures:{group}: the README says\n{}\nits records render\n{text}",
                &readme[range.clone()]
            ));
            blessed.replace_range(range.clone(), &text);
        }
    }
    if std::env::var_os("GWN_BLESS").is_some() {
        std::fs::write(&path, blessed).unwrap();
        return;
    }
    assert!(
        wrong.is_empty(),
        "{}\n(cargo xtask figures regenerates the records; GWN_BLESS=1 cargo test -p gwn-tests --test figures rewrites the blocks)",
        wrong.join("\n")
    );
}

/// Each record names a command and the task files it used, and those
/// files are in the repository.
#[test]
fn every_record_names_its_command_and_existing_tasks() {
    for (group, records) in records() {
        assert!(!records.is_empty(), "docs/figures/{group} is empty");
        for (name, r) in records {
            let command = r["command"].as_str().unwrap_or("");
            assert!(!command.is_empty(), "{group}/{name}: no command");
            for t in r["tasks"].as_array().expect("tasks") {
                let t = t.as_str().unwrap();
                assert!(root().join(t).is_file(), "{group}/{name}: no task {t}");
                assert!(
                    command.contains(t),
                    "{group}/{name}: {t} is not in {command}"
                );
            }
        }
    }
}

/// The renderer's own arithmetic: intervals, numbers, the blocks parser.
#[test]
fn the_renderer_formats_what_it_is_given() {
    assert_eq!(render::thousands(1_027_272), "1,027,272");
    assert_eq!(render::thousands(56), "56");
    assert_eq!(render::ms(2.81), "2.8");
    assert_eq!(render::ms(1210.6), "1,211");
    let [lo, hi] = gwn_domains::report::wilson(199, 200);
    assert!(lo > 0.97 && hi < 1.0, "{lo} {hi}");
    assert_eq!(render::share(199, 200), "99.5% (97.2–99.9%)");
    let text = "a <!-- figures:x -->\nold\n<!-- /figures --> b";
    let b = blocks(text);
    assert_eq!(b.len(), 1);
    assert_eq!(b[0].0, "x");
    assert_eq!(&text[b[0].1.clone()], "\nold\n");
}
