//! A part's outline as a CSV file (`[part] outline = "part.csv"`): one
//! vertex a line, `x,y` in mm (spaces around either number allowed), `#`
//! starting a comment to the end of its line, blank lines skipped. Reading
//! it costs a fraction of what parsing the same vertices as a TOML array
//! does, for parts of thousands of vertices.
//!
//! Errors name the CSV file, the line and the column: a line that is not
//! two values, a value that is not a finite number; and, once read, the
//! part's own checks ([`super::Part::new`]) that name vertices are located
//! at the first one's line and give the line of each vertex they name.

use super::geometry::Vec2;
use crate::source::TaskError;
use std::path::{Path, PathBuf};

/// An outline read from CSV, with the line of each vertex.
pub struct Csv {
    pub file: PathBuf,
    pub points: Vec<Vec2>,
    /// The 1-based line of each vertex.
    pub lines: Vec<usize>,
}

impl Csv {
    /// Reads the CSV text of `file`.
    pub fn parse(file: &Path, text: &str) -> Result<Csv, TaskError> {
        let error = |line: usize, column: usize, message: String| TaskError {
            file: file.to_path_buf(),
            line,
            column,
            message,
        };
        let mut points = Vec::new();
        let mut lines = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let data = raw.split_once('#').map_or(raw, |(d, _)| d);
            if data.trim().is_empty() {
                continue;
            }
            let mut xy = [0.0; 2];
            let mut count = 0;
            // The byte where the field starts (its column is counted in
            // characters, on an error only).
            let mut at = 0;
            for field in data.split(',') {
                if let Some(slot) = xy.get_mut(count) {
                    *slot = number(field).map_err(|m| {
                        let lead = field.len() - field.trim_start().len();
                        error(line, data[..at + lead].chars().count() + 1, m)
                    })?;
                }
                count += 1;
                at += field.len() + 1;
            }
            if count != 2 {
                return Err(error(
                    line,
                    1,
                    format!(
                        "expected two numbers, x,y (mm); found {count} value{}",
                        if count == 1 { "" } else { "s" }
                    ),
                ));
            }
            points.push(Vec2::new(xy[0], xy[1]));
            lines.push(line);
        }
        Ok(Csv {
            file: file.to_path_buf(),
            points,
            lines,
        })
    }

    /// An error about the vertices `named` (indexes), at the first one's
    /// line and giving each one's; about the whole outline without any.
    pub fn error(&self, message: String, named: &[usize]) -> TaskError {
        let line_of = |i: &usize| self.lines.get(*i).copied();
        let lines: Vec<String> = named
            .iter()
            .filter_map(|i| line_of(i).map(|l| format!("vertex {i}: line {l}")))
            .collect();
        let message = if lines.is_empty() {
            message
        } else {
            format!("{message} ({})", lines.join("; "))
        };
        TaskError {
            file: self.file.clone(),
            line: named.first().and_then(line_of).unwrap_or(0),
            column: usize::from(!named.is_empty()),
            message,
        }
    }
}

/// One coordinate: a finite number.
fn number(field: &str) -> Result<f64, String> {
    let text = field.trim();
    if text.is_empty() {
        return Err("a value is missing: expected two numbers, x,y (mm)".into());
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("\"{text}\" is not a finite number")),
        Err(_) => Err(format!("\"{text}\" is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Csv, TaskError> {
        Csv::parse(Path::new("part.csv"), text)
    }

    #[test]
    fn comments_blank_lines_and_spaces_are_skipped() {
        let c = parse("# x,y in mm\n0,0\n\n 40 , 0 # corner\r\n10,25\n").unwrap();
        let want = [
            Vec2::new(0.0, 0.0),
            Vec2::new(40.0, 0.0),
            Vec2::new(10.0, 25.0),
        ];
        assert_eq!(c.points, want);
        assert_eq!(c.lines, [2, 4, 5]);
    }

    #[test]
    fn bad_lines_are_refused_at_their_line_and_column() {
        let cases = [
            ("0,0\n1\n", 2, 1, "found 1 value"),
            ("0,0\n1,2,3\n", 2, 1, "found 3 values"),
            ("0,0\n1, abc\n", 2, 4, "\"abc\" is not a number"),
            ("0,0\n1,inf\n", 2, 3, "\"inf\" is not a finite number"),
            ("0,0\nNaN,1\n", 2, 1, "\"NaN\" is not a finite number"),
            ("0,0\n1,\n", 2, 3, "a value is missing"),
            ("0,0\n1;2\n", 2, 1, "\"1;2\" is not a number"),
            ("0,0\n1,\u{b5}m\n", 2, 3, "\"\u{b5}m\" is not a number"),
            ("0,0\n\u{a0}1,x\n", 2, 4, "\"x\" is not a number"),
        ];
        for (text, line, column, what) in cases {
            let e = parse(text).err().expect(text);
            assert_eq!((e.line, e.column), (line, column), "{text:?}: {e}");
            assert!(e.message.contains(what), "{text:?}: {e}");
            assert!(e.to_string().starts_with("part.csv:"), "{e}");
        }
    }

    #[test]
    fn errors_about_vertices_name_their_lines() {
        let c = parse("# a part\n0,0\n40,0\n\n10,25\n").unwrap();
        let e = c.error("vertices 0 and 2 are the same point".into(), &[0, 2]);
        assert_eq!((e.line, e.column), (2, 1));
        assert!(
            e.message.ends_with("(vertex 0: line 2; vertex 2: line 5)"),
            "{e}"
        );
        let whole = c.error("the part has zero area".into(), &[]);
        assert_eq!(whole.to_string(), "part.csv: the part has zero area");
    }
}
