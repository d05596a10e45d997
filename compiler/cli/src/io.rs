//! What every command shares: failures with their exit codes, reading
//! plans and tasks, writing outputs and printing.

use gwn_domains::registry::{self, Registry};
use gwn_domains::simulate::Script;
use gwn_domains::{files, source, task::Task};
use gwn_planner::limits::Deadline;
use gwn_runtime::Plan;
use std::io::Write;
use std::path::Path;

/// A failure of a given kind, which decides the exit code; an empty
/// message prints nothing (stdout closed by its reader). `at` names the
/// input at fault, where known (`--json` prints it: README, "--json
/// fields").
pub struct Failure {
    pub kind: Kind,
    pub message: String,
    pub at: At,
}

/// What went wrong, as the exit code tells it (`EXIT_HELP` in main.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Bad input or an I/O error.
    Input,
    /// No winning strategy exists.
    NoStrategy,
    /// The plan failed verification, or a simulated, emulated, physics or
    /// bench run failed.
    Failed,
    /// A resource limit was reached (time, memory, nodes, input size).
    Limit,
    /// Interrupted (Ctrl-C).
    Interrupted,
}

impl Kind {
    /// The exit code: the one place the codes are written.
    pub fn code(self) -> u8 {
        match self {
            Kind::Input => 1,
            Kind::NoStrategy => 2,
            Kind::Failed => 3,
            Kind::Limit => 4,
            Kind::Interrupted => 130,
        }
    }
}

/// The file, line and column (from 1) of a failure's cause.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct At {
    pub file: Option<String>,
    pub line: Option<usize>,
    pub column: Option<usize>,
}

impl Failure {
    /// A failure with no place known.
    pub fn new(kind: Kind, message: String) -> Failure {
        Failure {
            kind,
            message,
            at: At::default(),
        }
    }

    pub fn input(message: String) -> Failure {
        Failure::new(Kind::Input, message)
    }

    pub fn no_strategy(message: String) -> Failure {
        Failure::new(Kind::NoStrategy, message)
    }

    pub fn failed(message: String) -> Failure {
        Failure::new(Kind::Failed, message)
    }

    pub fn limit(message: String) -> Failure {
        Failure::new(Kind::Limit, message)
    }

    pub fn code(&self) -> u8 {
        self.kind.code()
    }

    /// The same failure, blamed on `path` (no line).
    pub fn in_file(mut self, path: &Path) -> Failure {
        self.at.file = Some(path.display().to_string());
        self
    }

    /// A task or script error, with its place.
    pub fn of_task(kind: Kind, e: &source::TaskError) -> Failure {
        let line = (e.line > 0).then_some(e.line);
        Failure {
            kind,
            message: e.to_string(),
            at: At {
                file: Some(e.file.display().to_string()),
                line,
                column: line.and(Some(e.column)),
            },
        }
    }
}

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::input(e.to_string())
    }
}

/// A count from the command line: at least 1, at most `max` (so that
/// totals derived from it cannot overflow, and a typo cannot ask for years).
pub fn count(max: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=max)
}

/// Bad input as a failure: a resource limit reached (the input limit,
/// the time limit), else bad input; located in its file.
pub fn input_failure(e: source::TaskError) -> Failure {
    let kind = if source::is_limit(&e) {
        Kind::Limit
    } else {
        Kind::Input
    };
    Failure::of_task(kind, &e)
}

pub fn parse<'a>(path: &Path, bytes: &'a [u8]) -> Result<Plan<'a>, Failure> {
    Plan::parse(bytes).map_err(|e| {
        Failure::input(format!("{}: not a valid plan: {e}", path.display())).in_file(path)
    })
}

/// How input files are read: within the input limit (`--max-input-mib`),
/// which `main` passes to every command that reads one, and, for a task,
/// within the command's time limit (`gwn plan --time-limit`).
#[derive(Clone, Copy, Debug)]
pub struct Input {
    /// In bytes.
    pub limit: u64,
    pub deadline: Option<Deadline>,
}

impl Input {
    /// Reads an input file (a plan).
    pub fn read(self, path: &Path) -> Result<Vec<u8>, Failure> {
        source::read_bytes(path, self.limit).map_err(input_failure)
    }

    pub fn task(self, path: &Path) -> Result<Box<dyn Task>, Failure> {
        let registry = Registry {
            deadline: self.deadline,
            ..Registry::with_limit(self.limit)
        };
        registry.load(path).map_err(input_failure)
    }

    /// A nature script (`--nature script:FILE`).
    pub fn script(self, path: &Path) -> Result<Script, Failure> {
        Script::load(path, self.limit).map_err(input_failure)
    }

    /// The task at `task_path`, refused unless `plan` is for its domain.
    pub fn task_of(
        self,
        plan_path: &Path,
        plan: &Plan,
        task_path: &Path,
    ) -> Result<Box<dyn Task>, Failure> {
        let t = self.task(task_path)?;
        if t.registration().kind != plan.domain() {
            return Err(Failure::input(format!(
                "{}: a plan for the {} domain, but {} is a {} task",
                plan_path.display(),
                registry::DOMAINS
                    .iter()
                    .find(|d| d.kind == plan.domain())
                    .map_or("unknown", |d| d.name),
                task_path.display(),
                t.domain()
            ))
            .in_file(plan_path));
        }
        Ok(t)
    }

    /// As [`Input::task_of`], and refused unless `plan` passes `verify`
    /// against it: names and states from another task would be nonsense.
    pub fn task_verified(
        self,
        plan_path: &Path,
        plan: &Plan,
        task_path: &Path,
    ) -> Result<Box<dyn Task>, Failure> {
        let t = self.task_of(plan_path, plan, task_path)?;
        let (verdict, _) = t.verify(plan);
        if let Some(problem) = verdict.problems.first() {
            return Err(Failure::input(format!(
                "{} is not a plan for {} ({problem}); without --task the table is shown alone",
                plan_path.display(),
                task_path.display()
            ))
            .in_file(plan_path));
        }
        Ok(t)
    }
}

/// Writes an output: `-` is stdout; a device, pipe or socket (or a link to
/// one) is written as it is; a regular file (through its links) is
/// replaced atomically. Refuses to write over any of `inputs`.
pub fn write(path: &Path, bytes: &[u8], inputs: &[&Path]) -> Result<(), Failure> {
    if path.as_os_str() == "-" {
        return stdout(bytes);
    }
    let cannot =
        |e: std::io::Error| Failure::input(format!("{}: cannot write: {e}", path.display()));
    if let Ok(meta) = std::fs::metadata(path) {
        for input in inputs {
            if same_file(&meta, input) {
                return Err(Failure::input(format!(
                    "{}: is also the input {}; refusing to overwrite it",
                    path.display(),
                    input.display()
                )));
            }
        }
        if meta.is_dir() {
            return Err(Failure::input(format!(
                "{}: is a directory",
                path.display()
            )));
        }
        if !meta.is_file() {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(cannot)?;
            return f.write_all(bytes).and_then(|()| f.flush()).map_err(cannot);
        }
        // A link to a file: replace the file, keep the link.
        let target = std::fs::canonicalize(path).map_err(cannot)?;
        return files::write_atomic(&target, bytes).map_err(cannot);
    }
    files::write_atomic(&dangling_target(path), bytes).map_err(cannot)
}

/// Where a link that points nowhere (yet) points; else `path` itself.
fn dangling_target(path: &Path) -> std::path::PathBuf {
    let mut p = path.to_path_buf();
    // Bounded, as the kernel bounds link chains.
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(to) => p = p.parent().map_or(to.clone(), |d| d.join(&to)),
            Err(_) => break,
        }
    }
    p
}

#[cfg(unix)]
fn same_file(meta: &std::fs::Metadata, other: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(other).is_ok_and(|m| m.dev() == meta.dev() && m.ino() == meta.ino())
}

#[cfg(not(unix))]
fn same_file(_: &std::fs::Metadata, _: &Path) -> bool {
    false
}

/// Writes to stdout. A closed pipe ends the command quietly; another
/// failure (a full disk) is an I/O error.
pub fn stdout(bytes: &[u8]) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Failure::input(String::new())),
        Err(e) => Err(Failure::input(format!("cannot write to stdout: {e}"))),
    }
}

/// `println!` that returns a failure instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::io::stdout(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}
pub(crate) use outln;

/// `eprintln!` that never panics: progress and notes are dropped when
/// stderr cannot be written.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
pub(crate) use note;

/// The command's `--json` report, printed by `main` once the command ends
/// (with the failure in it, if it failed).
static REPORT: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

pub fn json(value: &impl serde::Serialize) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)?;
    *REPORT.lock().unwrap_or_else(|e| e.into_inner()) = Some(text);
    Ok(())
}

/// The report [`json`] kept, if any.
pub fn take_report() -> Option<String> {
    REPORT.lock().unwrap_or_else(|e| e.into_inner()).take()
}
