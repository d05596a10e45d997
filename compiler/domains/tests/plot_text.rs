//! `gwn plot`'s pictures as a person sees them: every task under plans/ is
//! plotted through the public API, each SVG is laid out by usvg with the
//! DejaVu Sans shipped beside this test (tests/fonts/, with its licence),
//! and every text must lie inside the picture and clear of every other.
//!
//! DejaVu Sans is wider than the Helvetica or Arial a viewer would pick, so
//! text that fits here fits there. Set `PLOT_TEXT_KEEP=DIR` to keep the
//! pictures (one folder per task) for a look.

use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How far (px) a text may reach past the edge or into another text.
const SLACK: f32 = 0.5;

const FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

fn options() -> usvg::Options<'static> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    // The pictures ask for Helvetica and Arial first: neither is loaded,
    // so usvg falls through to sans-serif, that is to DejaVu Sans.
    usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: Arc::new(db),
        ..usvg::Options::default()
    }
}

/// A text as laid out: what it says and its box in the picture's units.
struct Placed {
    text: String,
    rect: usvg::Rect,
}

fn texts(group: &usvg::Group, out: &mut Vec<Placed>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => texts(g, out),
            usvg::Node::Text(t) => out.push(Placed {
                text: t.chunks().iter().map(|c| c.text()).collect(),
                rect: t.abs_bounding_box(),
            }),
            _ => {}
        }
    }
}

/// What is wrong with the text of one SVG file, one line per fault.
fn faults(name: &str, svg: &str, opt: &usvg::Options) -> Vec<String> {
    let tree = match usvg::Tree::from_str(svg, opt) {
        Ok(t) => t,
        Err(e) => return vec![format!("{name}: not an SVG usvg reads: {e}")],
    };
    let mut placed = Vec::new();
    texts(tree.root(), &mut placed);
    let mut out = Vec::new();
    // A text usvg could not lay out (no glyphs) is dropped from the tree:
    // count the source's texts so that none goes unchecked.
    let doc = roxmltree::Document::parse(svg).expect("usvg parsed it");
    let written = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter(|n| {
            n.descendants()
                .any(|d| d.is_text() && !d.text().unwrap_or("").trim().is_empty())
        })
        .count();
    if written != placed.len() {
        out.push(format!(
            "{name}: {written} texts written but {} laid out (a font missing?)",
            placed.len()
        ));
    }
    let size = tree.size();
    let (w, h) = (size.width(), size.height());
    for p in &placed {
        let r = p.rect;
        if r.left() < -SLACK || r.top() < -SLACK || r.right() > w + SLACK || r.bottom() > h + SLACK
        {
            out.push(format!(
                "{name}: {:?} at x {:.1}..{:.1}, y {:.1}..{:.1} leaves the {w} x {h} picture",
                p.text,
                r.left(),
                r.right(),
                r.top(),
                r.bottom()
            ));
        }
    }
    for (i, a) in placed.iter().enumerate() {
        for b in &placed[i + 1..] {
            let dx = a.rect.right().min(b.rect.right()) - a.rect.left().max(b.rect.left());
            let dy = a.rect.bottom().min(b.rect.bottom()) - a.rect.top().max(b.rect.top());
            if dx > SLACK && dy > SLACK {
                out.push(format!(
                    "{name}: {:?} and {:?} overlap by {dx:.1} x {dy:.1} px (around x {:.0}, y {:.0})",
                    a.text,
                    b.text,
                    a.rect.left().max(b.rect.left()),
                    a.rect.top().max(b.rect.top())
                ));
            }
        }
    }
    out
}

fn task_files() -> Vec<PathBuf> {
    let plans = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&plans)
        .unwrap_or_else(|e| panic!("{}: {e}", plans.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Plots one task into `dir`, returning its faults and how many pictures
/// it drew; `None` for a domain that draws none.
fn check_task(path: &Path, dir: &Path, opt: &usvg::Options) -> Option<(Vec<String>, usize)> {
    let task =
        gwn_domains::registry::load(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    if task.domain() == "finite" {
        // Finite tasks are drawn by `gwn dot`, not `gwn plot`.
        assert!(task.plot(dir).is_err());
        return None;
    }
    let written = task
        .plot(dir)
        .unwrap_or_else(|e| panic!("{}: plot: {e}", path.display()));
    let stem = path.file_stem().unwrap().to_string_lossy();
    let mut out = Vec::new();
    for file in &written {
        let svg = std::fs::read_to_string(file).unwrap();
        let name = format!("{stem}/{}", file.file_name().unwrap().to_string_lossy());
        out.extend(faults(&name, &svg, opt));
    }
    Some((out, written.len()))
}

#[test]
fn plot_text_stays_inside_and_apart() {
    let files = task_files();
    let keep = std::env::var_os("PLOT_TEXT_KEEP").map(PathBuf::from);
    let tmp = tempfile::tempdir().unwrap();
    let root = keep.clone().unwrap_or_else(|| tmp.path().to_path_buf());
    let opt = options();
    // Two threads: plotting solves each task's plan again.
    let (a, b) = files.split_at(files.len() / 2);
    let run = |part: &[PathBuf]| {
        part.iter()
            .filter_map(|p| {
                let dir = root.join(p.file_stem().unwrap());
                check_task(p, &dir, &opt)
            })
            .collect::<Vec<_>>()
    };
    let results = std::thread::scope(|s| {
        let other = s.spawn(|| run(b));
        let mut r = run(a);
        r.extend(other.join().unwrap());
        r
    });
    let pictures: usize = results.iter().map(|r| r.1).sum();
    let faults: Vec<String> = results.into_iter().flat_map(|r| r.0).collect();
    assert!(pictures >= 10, "only {pictures} pictures plotted");
    assert!(
        faults.is_empty(),
        "{} faults in the text of {pictures} pictures:\n{}",
        faults.len(),
        faults.join("\n")
    );
}
