//! The domains a task file may name, each registered once.

use crate::source::{self, Source, TaskError};
use crate::task::Task;
use crate::{finite, squeeze, tray};
use gwn_runtime::DomainKind;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Reads a task file's text into a task of its domain.
pub type Parser = fn(&Source) -> Result<Box<dyn Task>, TaskError>;

/// One domain: the name task files give it, its table kind and its parser.
pub struct Registration {
    pub name: &'static str,
    pub kind: DomainKind,
    pub parse: Parser,
}

/// Every domain. A new one adds its folder and a line here.
pub const DOMAINS: &[Registration] = &[
    finite::REGISTRATION,
    squeeze::REGISTRATION,
    tray::REGISTRATION,
];

/// The name of a table's domain kind.
pub fn name_of(kind: DomainKind) -> &'static str {
    DOMAINS
        .iter()
        .find(|d| d.kind == kind)
        .map_or("unknown", |d| d.name)
}

#[derive(Deserialize)]
struct Head {
    domain: Spanned<String>,
}

/// Parses task text; `file` is only used in error messages.
pub fn parse(file: &Path, text: &str) -> Result<Box<dyn Task>, TaskError> {
    let src = Source { file, text };
    let head: Head = src.parse()?;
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
