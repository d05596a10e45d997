//! The domains a task file may name, each registered once.

use crate::source::{self, Source, TaskError};
use crate::task::{Registration, Task};
use crate::{finite, squeeze, tray};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Every domain. A new one adds its folder and a line here.
pub const DOMAINS: &[Registration] = &[
    finite::REGISTRATION,
    squeeze::REGISTRATION,
    tray::REGISTRATION,
];

#[derive(Deserialize)]
struct Head {
    domain: Spanned<String>,
}

/// Parses task text; `file` is only used in error messages.
pub fn parse(file: &Path, text: &str) -> Result<Box<dyn Task>, TaskError> {
    let src = Source { file, text };
    // Top-level keys come before the first table, so `domain` is in the
    // text before it: parse that alone when it parses (a large part is
    // then parsed once, not twice), else the whole file for its errors.
    let before = text
        .match_indices('\n')
        .find(|(at, _)| text[at + 1..].trim_start().starts_with('['))
        .map_or(text, |(at, _)| &text[..at + 1]);
    let head: Head = match (Source { file, text: before }).parse() {
        Ok(h) => h,
        Err(_) => src.parse()?,
    };
    let name = head.domain.get_ref().as_str();
    match DOMAINS.iter().find(|d| d.name == name) {
        Some(d) => (d.parse)(&src),
        None => {
            let names: Vec<&str> = DOMAINS.iter().map(|d| d.name).collect();
            Err(src.error(
                head.domain.span(),
                format!(
                    "unknown domain \"{name}\"; expected one of: {}",
                    names.join(", ")
                ),
            ))
        }
    }
}

/// Reads and parses a task file.
pub fn load(path: &Path) -> Result<Box<dyn Task>, TaskError> {
    parse(path, &source::read_text(path)?)
}
