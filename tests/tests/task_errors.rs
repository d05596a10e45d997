//! Bad task files give located errors, never panics.

use gwn_domains::registry::parse;
use gwn_domains::source::TaskError;
use gwn_domains::task::Task;
use proptest::prelude::*;
use std::path::Path;

const GOOD: &str = r#"domain = "finite"
name = "t"
[finite]
states = ["A", "B"]
initial = ["A", "B"]
goals = [["A"]]
[[finite.action]]
name = "GO"
effect = { B = ["A"] }
[[finite.sensor]]
name = "S"
readings = ["0", "1"]
consistent = { A = ["0"], B = ["0", "1"] }
"#;

/// Replaces `from` with `to` in the good file and expects an error on
/// `line` whose message contains `needle`.
fn bad(from: &str, to: &str, line: usize, needle: &str) {
    assert!(GOOD.contains(from), "{from}");
    let text = GOOD.replacen(from, to, 1);
    let e = parse(Path::new("t.toml"), &text).unwrap_err();
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains(needle), "{e}");
    assert!(e.to_string().starts_with(&format!("t.toml:{line}:")), "{e}");
}

#[test]
fn good_file_parses() {
    assert!(parse(Path::new("t.toml"), GOOD).is_ok());
}

#[test]
fn unknown_names() {
    bad(
        r#"initial = ["A", "B"]"#,
        r#"initial = ["A", "C"]"#,
        5,
        "unknown state \"C\"",
    );
    bad(
        r#"goals = [["A"]]"#,
        r#"goals = [["Z"]]"#,
        6,
        "unknown state \"Z\"",
    );
    bad(
        r#"effect = { B = ["A"] }"#,
        r#"effect = { Q = ["A"] }"#,
        9,
        "unknown state \"Q\"",
    );
    bad(
        r#"effect = { B = ["A"] }"#,
        r#"effect = { B = ["Q"] }"#,
        9,
        "unknown state \"Q\"",
    );
    bad(
        r#"B = ["0", "1"] }"#,
        r#"B = ["0", "2"] }"#,
        13,
        "unknown reading \"2\"",
    );
    bad(
        r#"domain = "finite""#,
        r#"domain = "juggling""#,
        1,
        "unknown domain",
    );
}

#[test]
fn empty_sets() {
    bad(
        r#"states = ["A", "B"]"#,
        "states = []",
        4,
        "must not be empty",
    );
    bad(
        r#"initial = ["A", "B"]"#,
        "initial = []",
        5,
        "must not be empty",
    );
    bad(r#"goals = [["A"]]"#, "goals = []", 6, "at least one goal");
    bad(r#"goals = [["A"]]"#, "goals = [[]]", 6, "must not be empty");
    bad(
        r#"effect = { B = ["A"] }"#,
        "effect = { B = [] }",
        9,
        "must not be empty",
    );
    bad(
        r#"readings = ["0", "1"]"#,
        "readings = []",
        12,
        "must not be empty",
    );
}

#[test]
fn duplicates() {
    bad(
        r#"states = ["A", "B"]"#,
        r#"states = ["A", "A"]"#,
        4,
        "duplicate name \"A\"",
    );
    bad(
        r#"initial = ["A", "B"]"#,
        r#"initial = ["A", "A"]"#,
        5,
        "listed twice",
    );
    bad(
        r#"name = "S""#,
        r#"name = "GO""#,
        11,
        "duplicate name \"GO\"",
    );
    bad(
        r#"readings = ["0", "1"]"#,
        r#"readings = ["0", "0"]"#,
        12,
        "duplicate name \"0\"",
    );
}

#[test]
fn states_without_readings() {
    bad(
        r#"consistent = { A = ["0"], B = ["0", "1"] }"#,
        r#"consistent = { A = ["0"] }"#,
        13,
        "state B has no consistent reading",
    );
    bad(
        r#"A = ["0"], B"#,
        r#"A = [], B"#,
        13,
        "state A has no consistent reading",
    );
}

#[test]
fn wrong_types_and_syntax() {
    bad(
        r#"states = ["A", "B"]"#,
        r#"states = ["A", 2]"#,
        4,
        "expected a string",
    );
    bad(r#"goals = [["A"]]"#, r#"goals = ["A"]"#, 6, "");
    bad(r#"name = "t""#, "name = 3", 2, "expected a string");
    bad(r#"name = "GO""#, r#"nam = "GO""#, 8, "unknown field");
    bad(r#"domain = "finite""#, r#"domain = "finite"#, 1, "");
    bad("[finite]", "[finite]\nfoo = 1", 4, "unknown field `foo`");
}

proptest! {
    /// Arbitrary edits of a good file never panic; errors are located.
    #[test]
    fn edits_never_panic(edits in prop::collection::vec((any::<usize>(), any::<char>()), 1..4)) {
        let mut chars: Vec<char> = GOOD.chars().collect();
        for (i, c) in edits {
            let n = chars.len();
            chars[i % n] = c;
        }
        let text: String = chars.into_iter().collect();
        if let Err(e) = parse(Path::new("t.toml"), &text) {
            prop_assert!(e.line >= 1 && e.line <= text.lines().count() + 1, "{}", e);
        }
    }
}

fn squeeze(part: &str) -> Result<Box<dyn Task>, TaskError> {
    let text = format!("domain = \"squeeze\"\nname = \"p\"\n[part]\n{part}\n");
    parse(Path::new("p.toml"), &text)
}

#[test]
fn bad_parts_name_the_vertices() {
    let cases = [
        ("vertices = [[0, 0], [1, 0]]", "at least 3 vertices"),
        (
            "vertices = [[0, 0], [4, 0], [4, 4], [4, 0]]",
            "vertices 1 and 3 are the same point",
        ),
        (
            "vertices = [[0, 0], [4, 4], [4, 0], [0, 4]]",
            "edge 0 (vertices 0-1) crosses edge 2 (vertices 2-3)",
        ),
        ("vertices = [[0, 0], [1, 1], [2, 2]]", "zero area"),
        (
            "vertices = [[0, 0], [4, 0], [nan, 4]]",
            "vertex 2 has a non-finite coordinate",
        ),
        (
            "vertices = [[0, 0], [4, 0], [4, 4]]\ncenter_of_mass = [9, 9]",
            "outside the part's convex hull",
        ),
        ("", "needs vertices"),
    ];
    for (part, needle) in cases {
        let e = squeeze(part).unwrap_err();
        assert!(e.message.contains(needle), "{part}: {e}");
        assert!(e.line >= 3, "{e}");
    }
}

#[test]
fn svg_parts() {
    let dir = tempfile::tempdir().unwrap();
    let task = |svg: &str| {
        std::fs::write(dir.path().join("p.svg"), svg).unwrap();
        let text = "domain = \"squeeze\"\nname = \"p\"\n[part]\nsvg = \"p.svg\"\n";
        parse(&dir.path().join("p.toml"), text)
    };
    let ok = task(
        r#"<svg xmlns="http://www.w3.org/2000/svg"><polygon points="0,0 40,0 40,20 0,20"/></svg>"#,
    );
    let ok = ok.unwrap();
    let t = ok
        .as_any()
        .downcast_ref::<gwn_domains::squeeze::SqueezeTask>();
    assert_eq!(t.map(|t| t.part.vertices.len()), Some(4));
    // Circles and curves are flattened into polygons, not refused.
    let round = task(
        r#"<svg xmlns="http://www.w3.org/2000/svg">
<circle cx="5" cy="5" r="4"/></svg>"#,
    )
    .unwrap();
    let round = round
        .as_any()
        .downcast_ref::<gwn_domains::squeeze::SqueezeTask>();
    assert!(round.is_some_and(|t| t.part.vertices.len() > 8));
    assert!(task(
        r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 C 1 1 2 2 3 0 Z"/></svg>"#
    )
    .is_ok());
    let e = task(
        r#"<svg xmlns="http://www.w3.org/2000/svg">
<text>T</text></svg>"#,
    )
    .unwrap_err();
    assert!(
        e.message.contains("<text> is not read") && e.line == 2,
        "{e}"
    );
}

fn tray(body: &str) -> Result<Box<dyn Task>, TaskError> {
    let text = format!(
        "domain = \"tray\"\nname = \"t\"\n[part]\nvertices = [[0,0],[40,0],[10,25]]\n{body}\n"
    );
    parse(Path::new("t.toml"), &text)
}

#[test]
fn bad_trays_are_located() {
    let ok = "[tray]\nwidth_mm = 200\nheight_mm = 150\n";
    assert!(tray(ok).is_ok());
    let cases = [
        ("[tray]\nwidth_mm = -1\nheight_mm = 150\n", 6, "tray.width_mm = -1 is out of range"),
        ("[tray]\nwidth_mm = 200\nheight_mm = 60\n", 7, "less than 3 part diameters"),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\nwall_friction = -2\n",
            8,
            "wall_friction",
        ),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\ntilt_deg = 95\n",
            8,
            "tilt_deg",
        ),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\n[[tray.beam]]\nwall = \"up\"\ndistance_mm = [1, 2]\n",
            9,
            "unknown wall \"up\"",
        ),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\n[[tray.beam]]\nwall = \"south\"\ndistance_mm = [5, 2]\n",
            10,
            "distance_mm",
        ),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\n[start]\nwalls = [\"east\", \"east\"]\n",
            9,
            "listed twice",
        ),
        (
            "[tray]\nwidth_mm = 200\nheight_mm = 150\n[goal]\nkind = \"grasp\"\n",
            9,
            "\"pose\" or \"orientation\"",
        ),
        ("[tray]\nwidth_mm = 200\n", 5, "height_mm"),
    ];
    for (body, line, needle) in cases {
        let e = tray(body).unwrap_err();
        assert!(e.message.contains(needle), "{body}: {e}");
        assert_eq!(e.line, line, "{body}: {e}");
    }
}

const TRAY: &str = "[tray]\nwidth_mm = 200\nheight_mm = 150\n";

/// `TRAY` with `extra` lines; an error expected on `line` (counted from
/// the file's first), naming `needles`.
fn tray_refused(extra: &str, line: usize, needles: &[&str]) {
    let e = tray(&format!("{TRAY}{extra}"))
        .err()
        .unwrap_or_else(|| panic!("accepted: {extra}"));
    assert_eq!(e.line, line, "{extra}: {e}");
    for n in needles {
        assert!(e.message.contains(n), "{extra}: {e}");
    }
    assert!(!e.message.contains("Some("), "{e}");
}

/// Every number of a tray task, non-finite or out of its physical range,
/// is refused at its own line, naming the key and the value.
#[test]
fn tray_numbers_are_finite_and_in_range() {
    for (key, values) in [
        (
            "servo_min_us",
            &["inf", "-inf", "nan", "1e308", "0", "20000"][..],
        ),
        ("servo_center_us", &["inf", "1e308", "-1"]),
        ("servo_max_us", &["inf", "1e308", "25000"]),
        ("servo_max_deg", &["inf", "1e308", "0", "181"]),
        ("servo_limit_deg", &["inf", "1e308", "-30"]),
    ] {
        for v in values {
            let shown = match *v {
                "nan" => "NaN",
                "1e308" => "1e308",
                other => other,
            };
            tray_refused(
                &format!("[rig]\n{key} = {v}\n"),
                9,
                &[&format!("rig.{key} = {shown}")],
            );
        }
    }
    tray_refused(
        "[rig]\nsettle_ms = 100000000\n",
        9,
        &["rig.settle_ms = 100000000 is out of range"],
    );
    tray_refused("[rig]\nsettle_ms = -5\n", 9, &["rig.settle_ms = -5"]);
    for (key, line) in [("width_mm", 6), ("height_mm", 7)] {
        let text = TRAY.replace(&format!("{key} = "), &format!("{key} = 1e308 #"));
        let e = tray(&text).unwrap_err();
        assert_eq!(e.line, line, "{e}");
        assert!(
            e.message
                .contains(&format!("tray.{key} = 1e308 is out of range")),
            "{e}"
        );
    }
    tray_refused(
        "wall_friction = inf\n",
        8,
        &["tray.wall_friction = inf is not a finite number"],
    );
    tray_refused("tilt_deg = nan\n", 8, &["tray.tilt_deg = NaN"]);
    tray_refused(
        "[[tray.beam]]\nwall = \"south\"\ndistance_mm = [1, inf]\n",
        10,
        &["tray.beam.distance_mm = inf"],
    );
}

/// A calibration whose values are each in range but not in order: the
/// error points at a key the file gives (never 1:1 or tilt_deg's line
/// for a servo key), naming both values and which is a default.
#[test]
fn rig_calibration_errors_point_at_their_keys() {
    tray_refused(
        "[rig]\nservo_min_us = 1600\n",
        9,
        &["servo_min_us = 1600 must be below servo_center_us = 1500 (the default)"],
    );
    tray_refused(
        "[rig]\nservo_min_us = 1000\nservo_center_us = 900\n",
        10,
        &["servo_min_us = 1000 must be below servo_center_us = 900"],
    );
    tray_refused(
        "[rig]\nservo_max_us = 1400\nsettle_ms = 10\n",
        9,
        &["servo_center_us = 1500 (the default) must be below servo_max_us = 1400"],
    );
    tray_refused(
        "[rig]\nsettle_ms = 10\nservo_limit_deg = 50\n",
        10,
        &["servo_limit_deg = 50 must be at most servo_max_deg = 45 (the default)"],
    );
    tray_refused(
        "tilt_deg = 40\n",
        8,
        &["tray.tilt_deg = 40 must be at most servo_limit_deg = 30 (the default)"],
    );
    tray_refused(
        "tilt_deg = 20\n[rig]\nservo_limit_deg = 15\n",
        10,
        &["tray.tilt_deg = 20 must be at most servo_limit_deg = 15"],
    );
    // Against a default: at the key the file gives.
    let e = tray(&format!("{TRAY}[rig]\nservo_max_deg = 20\n")).unwrap_err();
    assert_eq!(e.line, 9, "{e}");
}

fn squeeze_file(gripper: &str, sensor: &str) -> String {
    format!(
        "domain = \"squeeze\"\nname = \"p\"\n[part]\nvertices = [[0,0],[50,0],[12,30]]\n[gripper]\n{gripper}\n[sensor]\n{sensor}\n"
    )
}

/// Every number of a squeeze task, checked at its own line.
#[test]
fn squeeze_numbers_are_finite_and_in_range() {
    let sensor = "tolerance_mm = 1\nbins = 4\ncounts_per_mm = 1000";
    assert!(parse(Path::new("t.toml"), &squeeze_file("friction = 0.2", sensor)).is_ok());
    let run = |gripper: &str, sensor: &str, line: usize, needle: &str| {
        let e = parse(Path::new("t.toml"), &squeeze_file(gripper, sensor)).unwrap_err();
        assert_eq!(e.line, line, "{gripper} {sensor}: {e}");
        assert!(e.message.contains(needle), "{e}");
    };
    run("friction = inf", sensor, 6, "gripper.friction = inf");
    run(
        "friction = 1e308",
        sensor,
        6,
        "gripper.friction = 1e308 is out of range",
    );
    for (from, to, line, needle) in [
        (
            "tolerance_mm = 1",
            "tolerance_mm = inf",
            8,
            "sensor.tolerance_mm = inf",
        ),
        (
            "tolerance_mm = 1",
            "tolerance_mm = 1e308",
            8,
            "sensor.tolerance_mm = 1e308 is out of range",
        ),
        (
            "tolerance_mm = 1",
            "tolerance_mm = -1",
            8,
            "sensor.tolerance_mm = -1",
        ),
        (
            "bins = 4",
            "bins = 1000",
            9,
            "sensor.bins = 1000 is out of range",
        ),
        (
            "counts_per_mm = 1000",
            "counts_per_mm = 1e308",
            10,
            "sensor.counts_per_mm = 1e308",
        ),
        (
            "counts_per_mm = 1000",
            "counts_per_mm = nan",
            10,
            "sensor.counts_per_mm = NaN",
        ),
        (
            "counts_per_mm = 1000",
            "counts_per_mm = 0",
            10,
            "sensor.counts_per_mm = 0",
        ),
    ] {
        run("", &sensor.replace(from, to), line, needle);
    }
    // A huge tolerance with the calibration left out: the tolerance's line.
    run(
        "",
        "tolerance_mm = 1e7",
        8,
        "sensor.tolerance_mm = 1e7 is out of range",
    );
    // Bins too fine with bins left out: blamed on the coarse calibration.
    run(
        "",
        "tolerance_mm = 0\ncounts_per_mm = 0.01",
        9,
        "sensor.bins = 16 (the default)",
    );
}

/// The README's table of ranges is the parsers' (`ranges::RANGES`).
#[test]
fn the_readme_lists_every_range() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md"))
            .unwrap();
    for r in gwn_domains::ranges::RANGES {
        let row = format!("| `{}` | {} | {} |", r.key, r.interval(), r.unit);
        assert!(readme.contains(&row), "README lacks {row}");
    }
}
