//! What reading a task costs, phase by phase: for each task file given,
//! the median over `--runs` runs (default 21) of reading the file, parsing
//! its TOML, each of the outline checks `Part::new` makes, the whole load
//! (`registry::load`: file, TOML, part and the domain's own set-up), the
//! plan (`Task::compile`, which for the squeeze domain includes its own
//! check of the table), and reading the same vertices as a CSV outline
//! (`[part] outline = "part.csv"`). Then, per phase, the median and the worst of those
//! medians over the files. Times in ms.
//!
//! cargo run --release -p gwn-domains --example reader_phases -- /tmp/rb/n10000-p*.toml

use gwn_domains::part::geometry::{self, Vec2};
use gwn_domains::part::outline::Csv;
use gwn_domains::part::PartSection;
use gwn_domains::source::{self, Source, TaskError};
use gwn_planner::search::Options;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toml::Spanned;

#[derive(serde::Deserialize)]
struct Only {
    part: Spanned<PartSection>,
}

const PHASES: [&str; 14] = [
    "read file",
    "TOML parse",
    "near_duplicate",
    "self_intersection",
    "signed_area",
    "convex_hull",
    "centroid",
    "without_collinear",
    "rotational_symmetry",
    "Part::new (all checks)",
    "registry::load (whole)",
    "compile (plan + check)",
    "CSV: read + parse",
    "CSV: part::load (whole)",
];

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let v = f();
    (v, ms(t))
}

fn plain(m: String) -> TaskError {
    TaskError {
        file: "example".into(),
        line: 0,
        column: 0,
        message: m,
    }
}

/// One run over `path`: each phase's time (ms).
fn run(path: &Path) -> Result<[f64; 14], TaskError> {
    let mut t = [0.0; 14];
    let (text, dt) = timed(|| source::read_text(path, source::DEFAULT_INPUT_LIMIT));
    let text = text?;
    t[0] = dt;
    let src = Source {
        file: path,
        text: &text,
        limit: source::DEFAULT_INPUT_LIMIT,
        deadline: None,
    };
    let (only, dt) = timed(|| src.parse::<Only>());
    t[1] = dt;
    let section = only?.part;
    let dir = path.parent().unwrap_or(Path::new("."));
    let (part, dt) = timed(|| gwn_domains::part::load(&src, &section, dir));
    let part = part?;
    t[9] = dt;
    let p: Vec<Vec2> = part.vertices.clone();
    t[2] = timed(|| geometry::near_duplicate(&p, 1e-9)).1;
    t[3] = timed(|| geometry::self_intersection(&p)).1;
    t[4] = timed(|| geometry::signed_area(&p)).1;
    t[5] = timed(|| geometry::convex_hull(&p)).1;
    t[6] = timed(|| geometry::centroid(&p)).1;
    let size = p
        .iter()
        .flat_map(|v| [v.x.abs(), v.y.abs()])
        .fold(0.0, f64::max);
    let (simple, dt) = timed(|| geometry::without_collinear(&p, 1e-12 * size));
    t[7] = dt;
    let com = part.center_of_mass;
    t[8] = timed(|| geometry::rotational_symmetry(&simple, com, 1e-7 * size)).1;
    let (task, dt) = timed(|| gwn_domains::registry::load(path));
    t[10] = dt;
    let task = task?;
    let (compiled, dt) = timed(|| task.compile(&Options::default(), &mut |_| {}));
    t[11] = dt;
    compiled.map_err(|e| plain(e.to_string()))?;
    (t[12], t[13]) = csv(&p)?;
    Ok(t)
}

/// The same vertices as a CSV outline (written as `gwn bench` writes
/// numbers): reading and parsing it, and the whole `part::load` of
/// `[part] outline = "part.csv"`.
fn csv(p: &[Vec2]) -> Result<(f64, f64), TaskError> {
    let dir = tempfile::tempdir().map_err(|e| plain(e.to_string()))?;
    let file = dir.path().join("part.csv");
    let text: String = p.iter().map(|v| format!("{:?},{:?}\n", v.x, v.y)).collect();
    std::fs::write(&file, text).map_err(|e| plain(e.to_string()))?;
    let (parsed, read) = timed(|| {
        let text = source::read_text(&file, source::DEFAULT_INPUT_LIMIT)?;
        Csv::parse(&file, &text)
    });
    parsed?;
    let task = "[part]\noutline = \"part.csv\"\n";
    let toml_file = dir.path().join("t.toml");
    let src = Source {
        file: &toml_file,
        text: task,
        limit: source::DEFAULT_INPUT_LIMIT,
        deadline: None,
    };
    let (part, whole) = timed(|| {
        let only: Only = src.parse()?;
        gwn_domains::part::load(&src, &only.part, dir.path())
    });
    part?;
    Ok((read, whole))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| !x.is_nan());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut runs = 21;
    let mut files: Vec<PathBuf> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--runs" {
            runs = args.next().ok_or("--runs N")?.parse()?;
        } else {
            files.push(a.into());
        }
    }
    if files.is_empty() {
        return Err("give task files".into());
    }
    // Per file, the median of each phase over the runs.
    let mut per_file: Vec<[f64; 14]> = Vec::new();
    for f in &files {
        let all = (0..runs).map(|_| run(f)).collect::<Result<Vec<_>, _>>()?;
        let mut m = [0.0; 14];
        for (k, slot) in m.iter_mut().enumerate() {
            *slot = median(all.iter().map(|r| r[k]).collect());
        }
        per_file.push(m);
    }
    println!(
        "{} files, {runs} runs each: per phase, the median and the worst of the files' medians (ms)",
        files.len()
    );
    for (k, name) in PHASES.iter().enumerate() {
        let col: Vec<f64> = per_file.iter().map(|m| m[k]).collect();
        if col.iter().all(|x| x.is_nan()) {
            continue;
        }
        let worst = col.iter().copied().fold(f64::NAN, f64::max);
        println!("{name:>24}  {:>8.3}  {:>8.3}", median(col), worst);
    }
    Ok(())
}
