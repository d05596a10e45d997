//! Input a careless or hostile user may give: refused with the file, line
//! and value, or planned as accurately as ordinary input.

use gwn_domains::registry::parse;
use gwn_domains::source::TaskError;
use gwn_domains::task::Task;
use gwn_planner::search::Options;
use std::path::Path;

fn task(text: &str) -> Result<Box<dyn Task>, TaskError> {
    parse(Path::new("t.toml"), text)
}

fn refused(text: &str, line: usize, needle: &str) {
    let e = task(text)
        .err()
        .unwrap_or_else(|| panic!("accepted:\n{text}"));
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains(needle), "{e}");
}

fn squeeze(part: &str, rest: &str) -> String {
    format!("domain = \"squeeze\"\nname = \"p\"\n[part]\n{part}\n{rest}")
}

#[test]
fn arrays_of_two_take_exactly_two() {
    refused(
        &squeeze("vertices = [[0, 0, 99], [50, 0], [12, 30]]", ""),
        4,
        "invalid length 3",
    );
    refused(
        &squeeze("vertices = [[0, 0], [50, 0], [12]]", ""),
        4,
        "invalid length 1",
    );
    refused(
        &squeeze(
            "vertices = [[0, 0], [50, 0], [12, 30]]\ncenter_of_mass = [10, 10, 0]",
            "",
        ),
        5,
        "invalid length 3",
    );
    let tray = "domain = \"tray\"\nname = \"t\"\n[part]\nvertices = [[0,0],[40,0],[10,25]]\n\
[tray]\nwidth_mm = 200\nheight_mm = 150\n[[tray.beam]]\nwall = \"south\"\ndistance_mm = [1, 2, 3]\n";
    refused(tray, 10, "invalid length 3");
}

#[test]
fn sizes_beyond_reason_are_refused() {
    refused(
        &squeeze("vertices = [[0, 0], [1e200, 0], [12, 1e200]]", ""),
        4,
        "at most 1e6 mm across",
    );
    refused(
        &squeeze(
            "vertices = [[1e15, 0], [1e15, 1e-3], [1.000000001e15, 0]]",
            "",
        ),
        4,
        "from the origin",
    );
    let tray = "domain = \"tray\"\nname = \"t\"\n[part]\nvertices = [[0,0],[40,0],[10,25]]\n\
[tray]\nwidth_mm = 1e300\nheight_mm = 150\n";
    refused(tray, 6, "at most 1e6 mm (are the sizes in mm?)");
    // No size at all, away from the origin: the duplicate points are named.
    refused(
        &squeeze("vertices = [[5, 5], [5, 5], [5, 5]]", ""),
        4,
        "the same point (5, 5)",
    );
    // A centre of mass that is no number is located on its own line.
    refused(
        &squeeze(
            "vertices = [[0, 0], [50, 0], [12, 30]]\ncenter_of_mass = [nan, 0]",
            "",
        ),
        5,
        "centre of mass (NaN, 0) must be finite",
    );
}

/// The same triangle far from the origin plans as it does at the origin:
/// same steps, same table.
#[test]
fn a_part_far_from_the_origin_plans_as_at_the_origin() {
    let plan = |v: &str| {
        let t = task(&squeeze(&format!("vertices = {v}"), "")).unwrap();
        let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
        let table = c.table.expect("a plan");
        let p = gwn_runtime::Plan::parse(&table).unwrap();
        assert!(t.verify(&p).0.ok, "{v}");
        (c.summary.worst_case_steps, table)
    };
    let near = plan("[[0, 0], [50, 0], [12, 30]]");
    let far = plan("[[100000000, 100000000], [100000050, 100000000], [100000012, 100000030]]");
    assert_eq!(near.0, Some(3));
    assert_eq!(near, far);
}

/// A part whose vertices all lie on a line, to within 1e-12 of its size,
/// is refused for that, not for what the planner then makes of it.
#[test]
fn an_outline_that_is_a_line_is_refused_as_such() {
    refused(
        &squeeze("vertices = [[0, 0], [1e6, 0], [5e5, 1e-7]]", ""),
        4,
        "the outline is a line",
    );
}

#[test]
fn encoder_counts_must_hold_the_bins() {
    let part = "vertices = [[0, 0], [5, 0], [1, 3]]";
    refused(
        &squeeze(
            part,
            "[sensor]\ntolerance_mm = 0\nbins = 255\ncounts_per_mm = 1\n",
        ),
        7,
        "narrower than one encoder count",
    );
    refused(
        &squeeze(
            "vertices = [[0, 0], [50, 0], [12, 30]]",
            "[sensor]\ntolerance_mm = 0\ncounts_per_mm = 1e8\n",
        ),
        7,
        "sensor.counts_per_mm = 1e8 is out of range",
    );
    // The tolerance is the larger term: it takes the blame, at its line.
    refused(
        &squeeze(
            "vertices = [[0, 0], [50, 0], [12, 30]]",
            "[sensor]\ntolerance_mm = 3000\ncounts_per_mm = 1e6\n",
        ),
        6,
        "32-bit range",
    );

    // At the limits' right side, the table loads and verifies.
    let t = task(&squeeze(
        part,
        "[sensor]\ntolerance_mm = 0\nbins = 100\ncounts_per_mm = 1000\n",
    ))
    .unwrap();
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    let table = c.table.expect("a plan");
    assert!(t.verify(&gwn_runtime::Plan::parse(&table).unwrap()).0.ok);
}

#[test]
fn svg_outlines_must_be_closed() {
    let dir = tempfile::tempdir().unwrap();
    let run = |svg: &str| {
        std::fs::write(dir.path().join("p.svg"), svg).unwrap();
        let text = "domain = \"squeeze\"\nname = \"p\"\n[part]\nsvg = \"p.svg\"\n";
        parse(&dir.path().join("p.toml"), text)
    };
    let svg = |body: &str| format!("<svg xmlns=\"http://www.w3.org/2000/svg\">{body}</svg>");
    let e = run(&svg("<polyline points=\"0,0 40,0 40,20 0,20\"/>")).unwrap_err();
    assert!(e.message.contains("<polyline> is open"), "{e}");
    assert!(run(&svg("<polyline points=\"0,0 40,0 40,20 0,20 0,0\"/>")).is_ok());
    let e = run(&svg("<path d=\"M 0 0 L 40 0 L 40 20 L 0 20\"/>")).unwrap_err();
    assert!(e.message.contains("<path> is open"), "{e}");
    assert!(run(&svg("<path d=\"M 0 0 L 40 0 L 40 20 L 0 20 Z\"/>")).is_ok());
}

/// A reason over thousands of states is summarised, not kilobytes long.
#[test]
fn a_large_task_s_reason_is_short() {
    let n = 3000;
    let states: Vec<String> = (0..n).map(|i| format!("\"S{i}\"")).collect();
    let text = format!(
        "domain = \"finite\"\nname = \"big\"\n[finite]\nstates = [{s}]\ninitial = [{s}]\ngoals = [[\"S0\"]]\n\
[[finite.sensor]]\nname = \"DUMB\"\nreadings = [\"0\"]\nconsistent = {{ {c} }}\n",
        s = states.join(", "),
        c = (0..n)
            .map(|i| format!("S{i} = [\"0\"]"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let t = task(&text).unwrap();
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    let why = c.summary.reason.expect("no winning strategy");
    assert!(why.len() < 1000, "{} bytes: {why}", why.len());
    assert!(why.contains("3000 in all"), "{why}");
}
