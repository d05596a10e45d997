//! Input files and their errors: reading a file, deserializing TOML, and
//! reporting bad input with the file, line and column.

use gwn_planner::limits::Deadline;
use std::fmt;
use std::io::Read;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Bad input, located in its file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskError {
    pub file: PathBuf,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for TaskError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.file.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

impl std::error::Error for TaskError {}

/// Where a file's text is, for turning byte spans into lines; `limit` is
/// the input limit for the files it names (a part's SVG), and `deadline`
/// the time limit of the command reading it (`gwn plan --time-limit`),
/// which checking a large part honours.
pub struct Source<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub limit: u64,
    pub deadline: Option<Deadline>,
}

impl Source<'_> {
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> TaskError {
        let mut start = span.start.min(self.text.len());
        while !self.text.is_char_boundary(start) {
            start -= 1;
        }
        let before = &self.text[..start];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        TaskError {
            file: self.file.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }

    /// Deserializes the whole file as `T`, locating serde's errors.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, TaskError> {
        toml::from_str(self.text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            self.error(span, e.message().trim().to_string())
        })
    }
}

/// The input limit when none is given (`--max-input-mib`): input files are
/// read up to this many bytes and refused beyond it, as parsing takes tens
/// of times a file's size in memory. 16 MiB: forty times the largest task
/// the benchmarks plan.
pub const DEFAULT_INPUT_LIMIT: u64 = 16 << 20;

/// How a message about the input limit ends.
const LIMIT_NOTE: &str = "(raise it with --max-input-mib)";

/// How a message about the time limit ends (as the planner's do).
const TIME_NOTE: &str = "(--time-limit)";

/// A source's deadline passed while `doing` was under way; the message
/// names --time-limit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the time limit of {seconds} s was reached while {doing} {TIME_NOTE}")]
pub struct TimeLimit {
    pub seconds: f64,
    pub doing: String,
}

/// `Err` once past `deadline` (`None`: no limit); `doing` says what was
/// under way.
pub fn check_deadline(deadline: Option<Deadline>, doing: &str) -> Result<(), TimeLimit> {
    match deadline {
        Some(d) if Instant::now() >= d.at => Err(TimeLimit {
            seconds: d.seconds,
            doing: doing.to_string(),
        }),
        _ => Ok(()),
    }
}

/// Whether `e` is a resource limit reached (the input limit, wherever the
/// file was named, or the time limit while checking input), not bad input.
pub fn is_limit(e: &TaskError) -> bool {
    e.message.ends_with(LIMIT_NOTE) || e.message.ends_with(TIME_NOTE)
}

/// Reads an input file, at most `limit` bytes: the one reader of outside
/// input. The limit bounds what is read, so a device or a pipe that never
/// ends is refused as a large file is; a regular file's size is checked
/// first, so that it is refused unread. A failure names the file.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, TaskError> {
    let error = |message: String| TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        message,
    };
    let cannot = |e: std::io::Error| error(format!("cannot read: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    if let Ok(meta) = file.metadata() {
        if meta.is_file() && meta.len() > limit {
            return Err(error(format!(
                "{:.1} MiB is larger than the input limit of {} MiB {LIMIT_NOTE}",
                meta.len() as f64 / f64::from(1 << 20),
                limit >> 20
            )));
        }
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > limit {
        return Err(error(format!(
            "holds more than the input limit of {} MiB {LIMIT_NOTE}",
            limit >> 20
        )));
    }
    Ok(bytes)
}

/// Reads an input file as text, as [`read_bytes`].
pub fn read_text(path: &Path, limit: u64) -> Result<String, TaskError> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|e| TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        message: format!(
            "cannot read: not UTF-8 text (invalid bytes at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// `[a, b]` in a task file: exactly two numbers. (serde's `[f64; 2]` lets
/// TOML drop extra elements silently.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair(pub [f64; 2]);

impl<'de> serde::Deserialize<'de> for Pair {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Two;
        impl<'de> serde::de::Visitor<'de> for Two {
            type Value = Pair;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("two numbers, [x, y]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Pair, A::Error> {
                use serde::de::Error;
                let mut two = [0.0; 2];
                for (i, v) in two.iter_mut().enumerate() {
                    *v = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                let mut n = 2;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n > 2 {
                    return Err(A::Error::invalid_length(n, &self));
                }
                Ok(Pair(two))
            }
        }
        d.deserialize_seq(Two)
    }
}

#[cfg(test)]
mod tests {
    use super::Pair;

    #[derive(serde::Deserialize)]
    struct P {
        p: Pair,
    }

    #[test]
    fn a_pair_is_exactly_two_numbers() {
        let ok: P = toml::from_str("p = [1, 2.5]").unwrap();
        assert_eq!(ok.p, Pair([1.0, 2.5]));
        for bad in ["p = [0, 0, 99]", "p = [1]", "p = []", "p = [1, \"x\"]"] {
            let e = toml::from_str::<P>(bad).err().expect(bad);
            assert!(e.span().is_some(), "{bad}: {e}");
        }
        let e = toml::from_str::<P>("p = [0, 0, 99]").err().unwrap();
        assert!(e.message().contains("length 3"), "{}", e.message());
    }
}
