//! Input files and their errors: reading a file, deserializing TOML, and
//! reporting bad input with the file, line and column.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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

/// Where a file's text is, for turning byte spans into lines.
pub struct Source<'a> {
    pub file: &'a Path,
    pub text: &'a str,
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

/// Input files larger than this many bytes are refused before they are
/// read: parsing takes tens of times a file's size in memory.
pub static INPUT_LIMIT: AtomicU64 = AtomicU64::new(DEFAULT_INPUT_LIMIT);

/// 16 MiB: forty times the largest task the benchmarks plan.
pub const DEFAULT_INPUT_LIMIT: u64 = 16 << 20;

/// How a message about the input limit ends.
const LIMIT_NOTE: &str = "(raise it with --max-input-mib)";

/// Why `path` is too large to read, if it is.
pub fn too_large(path: &Path) -> Option<String> {
    let limit = INPUT_LIMIT.load(Ordering::Relaxed);
    let len = std::fs::metadata(path).ok()?.len();
    (len > limit).then(|| {
        format!(
            "{:.1} MiB is larger than the input limit of {} MiB {LIMIT_NOTE}",
            len as f64 / f64::from(1 << 20),
            limit >> 20
        )
    })
}

/// Whether `e` is a file refused for its size (a resource limit, not bad
/// input), wherever it was named (an SVG a task names, say).
pub fn is_too_large(e: &TaskError) -> bool {
    e.message.ends_with(LIMIT_NOTE)
}

/// Reads an input file as text; a failure names the file.
pub fn read_text(path: &Path) -> Result<String, TaskError> {
    let error = |message: String| TaskError {
        file: path.to_path_buf(),
        line: 0,
        column: 0,
        message,
    };
    if let Some(why) = too_large(path) {
        return Err(error(why));
    }
    std::fs::read_to_string(path).map_err(|e| error(format!("cannot read: {e}")))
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
