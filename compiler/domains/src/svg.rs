//! SVG output shared by the domains' pictures: the page header, text
//! escaping, estimating and wrapping, and writing the files.

use std::path::{Path, PathBuf};

/// The start of a `w` x `h` picture: white background and a title.
pub fn header(w: f64, h: f64, title: &str) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        w / 2.0,
        escape(title)
    )
}

/// A generous estimate of how wide `s` is in a sans-serif font of `size`
/// px: at least as wide as DejaVu Sans (the widest of the usual ones, and
/// what tests/plot_text.rs lays text out with) sets it.
pub fn text_width(s: &str, size: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            ' ' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'i' | 'j' | 'l' | 'I' | 'f' | 't'
            | 'r' | '(' | ')' | '[' | ']' | '/' | '-' => 0.42,
            'm' | 'w' | 'M' | 'W' | '=' | '<' | '>' | '+' | '%' | '@' | '~' => 1.0,
            c if c.is_uppercase() => 0.8,
            _ => 0.66,
        })
        .sum();
    em * size
}

/// The distance between the baselines of two lines of text of `size` px.
pub fn line_height(size: f64) -> f64 {
    size * 1.25
}

/// `s` broken at spaces into lines each at most `width` px wide at `size`
/// px (a single word wider than that stands alone on its line).
pub fn wrap(s: &str, width: f64, size: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in s.split(' ') {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line} {word}"), size) <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Every file name `gwn plot` writes, over all domains.
pub const PLOT_FILES: &[&str] = &[
    "part.svg",
    "diameter.svg",
    "squeeze.svg",
    "plan.svg",
    "tray.svg",
    "plan-blind.svg",
];

/// Writes each `(name, text)` into `dir` (created if need be), atomically,
/// returning the paths; then removes the other [`PLOT_FILES`] there, so
/// that no other task's pictures are left beside these. Other files stay.
pub fn write_files(dir: &Path, files: Vec<(&str, String)>) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let mut paths = Vec::new();
    for (name, text) in &files {
        debug_assert!(PLOT_FILES.contains(name), "{name} is not in PLOT_FILES");
        let path = dir.join(name);
        crate::files::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
        paths.push(path);
    }
    for name in PLOT_FILES
        .iter()
        .filter(|n| !files.iter().any(|(f, _)| f == *n))
    {
        let path = dir.join(name);
        let stale = std::fs::symlink_metadata(&path)
            .is_ok_and(|m| m.file_type().is_file() || m.file_type().is_symlink());
        if stale {
            std::fs::remove_file(&path)
                .map_err(|e| format!("{}: cannot remove a stale plot: {e}", path.display()))?;
        }
    }
    Ok(paths)
}
