//! `[part] outline = "part.csv"` (issue 22): an outline read from a CSV
//! file is the part its vertices give, in a tray task and among several
//! parts, and each bad input is refused with its file, line and column.

use gwn_domains::part::{load_all, Entries, PartSection};
use gwn_domains::source::{Source, TaskError};
use gwn_domains::tray::TrayTask;
use serde::Deserialize;
use toml::Spanned;

const L: &str = "[[0,0],[50,0],[50,6],[6,6],[6,20],[0,20]]";
const L_CSV: &str =
    "# the Allen wrench L, mm\n0,0\n50,0\n50, 6\n\n6,6 # inner corner\n6,20\n0,20\n";

fn tray(part: &str) -> String {
    format!(
        "domain = \"tray\"\nname = \"l\"\n[part]\n{part}\n[tray]\nwidth_mm = 300\nheight_mm = 240\n\
         wall_friction = 0.3\ntilt_deg = 10\n[[tray.beam]]\nwall = \"south\"\ndistance_mm = [10, 14]\n\
         [goal]\nkind = \"pose\"\n"
    )
}

/// Writes `files` (name, text) into a new folder, the task as `task.toml`,
/// and loads the task.
fn load(
    task: &str,
    files: &[(&str, &[u8])],
) -> Result<Box<dyn gwn_domains::task::Task>, TaskError> {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let path = dir.path().join("task.toml");
    std::fs::write(&path, task).unwrap();
    gwn_domains::registry::load(&path)
}

fn tray_part(t: &dyn gwn_domains::task::Task) -> gwn_domains::part::Part {
    t.as_any()
        .downcast_ref::<TrayTask>()
        .expect("a tray task")
        .part
        .clone()
}

#[test]
fn a_csv_outline_is_the_part_its_vertices_give() {
    let given = load(&tray(&format!("vertices = {L}")), &[]).unwrap();
    let read = load(&tray("outline = \"l.csv\""), &[("l.csv", L_CSV.as_bytes())]).unwrap();
    let (a, b) = (tray_part(&*given), tray_part(&*read));
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.hull, b.hull);
    assert_eq!(a.center_of_mass, b.center_of_mass);
    assert_eq!(a.symmetry, b.symmetry);
}

#[derive(Deserialize)]
struct File {
    part: Spanned<Entries<PartSection>>,
}

#[test]
fn several_parts_may_each_be_a_csv_outline() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("l.csv"), L_CSV).unwrap();
    let text = "[[part]]\nname = \"L\"\noutline = \"l.csv\"\nmirror = true\n\
                [[part]]\nname = \"tri\"\nvertices = [[0,0],[40,0],[10,25]]\n";
    let src = Source {
        file: &dir.path().join("t.toml"),
        text,
        limit: 1 << 20,
        deadline: None,
    };
    let f: File = src.parse().unwrap();
    let span = f.part.span();
    let c = load_all(&src, &f.part.into_inner().into_vec(span), dir.path()).unwrap();
    let names: Vec<&str> = c.identities.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["L", "L-mirror", "tri"]);
    assert_eq!(c.drawing(0).vertices.len(), 6);
}

/// A CSV file's name and bytes, and where the error is: file name,
/// line, column, and what it says.
type Case<'a> = (&'a str, &'a [u8], &'a str, usize, usize, &'a str);

/// Each bad input: the file named (`task.toml` or the CSV), the line, the
/// column, and what is wrong.
#[test]
fn bad_outlines_are_refused_where_they_are_wrong() {
    let csv = tray("outline = \"p.csv\"");
    let cases: [Case; 8] = [
        (
            "p.csv",
            b"0,0\n50,0\n50\n",
            "p.csv",
            3,
            1,
            "expected two numbers, x,y (mm); found 1 value",
        ),
        (
            "p.csv",
            b"0,0\n50,0\n50,6,1\n",
            "p.csv",
            3,
            1,
            "found 3 values",
        ),
        (
            "p.csv",
            b"0,0\n50,x0\n50,6\n",
            "p.csv",
            2,
            4,
            "\"x0\" is not a number",
        ),
        (
            "p.csv",
            b"0,0\n50,0\ninf,6\n",
            "p.csv",
            3,
            1,
            "\"inf\" is not a finite number",
        ),
        (
            "p.csv",
            b"# two\n0,0\n50,0\n",
            "p.csv",
            0,
            0,
            "a part needs at least 3 vertices, found 2",
        ),
        (
            "p.csv",
            b"0,0\n50,0\n# back\n0,0\n0,20\n",
            "p.csv",
            1,
            1,
            "vertices 0 and 2 are the same point (0, 0) (vertex 0: line 1; vertex 2: line 4)",
        ),
        (
            "p.csv",
            b"0,0\n50,0\n0,20\n50,20\n",
            "p.csv",
            2,
            1,
            "the outline intersects itself: edge 1 (vertices 1-2) crosses edge 3 (vertices 3-0) \
             (vertex 1: line 2; vertex 2: line 3; vertex 3: line 4; vertex 0: line 1)",
        ),
        (
            "p.csv",
            b"0,0\n\xff,1\n",
            "task.toml",
            4,
            11,
            "p.csv: cannot read: not UTF-8 text",
        ),
    ];
    for (name, text, file, line, column, what) in cases {
        let e = load(&csv, &[(name, text)]).unwrap_err();
        let file_name = e.file.file_name().unwrap().to_string_lossy().to_string();
        assert_eq!(
            (file_name.as_str(), e.line, e.column),
            (file, line, column),
            "{what}: {e}"
        );
        assert!(e.message.contains(what), "{what}: {e}");
    }
}

#[test]
fn a_missing_file_and_two_outlines_are_refused_at_the_task_line() {
    let e = load(&tray("outline = \"none.csv\""), &[]).unwrap_err();
    assert!(e.file.ends_with("task.toml"), "{e}");
    assert_eq!((e.line, e.column), (4, 11), "{e}");
    assert!(e.message.contains("none.csv: cannot read"), "{e}");
    let both = tray(&format!("vertices = {L}\noutline = \"l.csv\""));
    let e = load(&both, &[("l.csv", L_CSV.as_bytes())]).unwrap_err();
    assert_eq!(e.line, 5, "{e}");
    assert!(
        e.message
            .contains("give one of part.vertices, part.svg and part.outline, not part.vertices and part.outline"),
        "{e}"
    );
    let e = load(&tray("name_mm = 3"), &[]).unwrap_err();
    assert!(e.message.contains("unknown field `name_mm`"), "{e}");
}
