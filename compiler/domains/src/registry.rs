//! The domains a task file may name, each registered once.

use crate::source::{self, Source, TaskError, DEFAULT_INPUT_LIMIT};
use crate::task::{Registration, Task};
use crate::{finite, squeeze, tray};
use gwn_planner::limits::Deadline;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Every domain. A new one adds its folder and a line here.
pub const DOMAINS: &[Registration] = &[
    finite::REGISTRATION,
    squeeze::REGISTRATION,
    tray::REGISTRATION,
];

/// How task files are read: the domains they may name, and the input limit
/// (bytes) for the task file and the files it names.
#[derive(Clone, Copy)]
pub struct Registry<'a> {
    pub domains: &'a [Registration],
    pub input_limit: u64,
    /// The time limit that reading and checking a task honours (`None`:
    /// none).
    pub deadline: Option<Deadline>,
}

/// Every domain, with the default input limit.
pub const REGISTRY: Registry<'static> = Registry {
    domains: DOMAINS,
    input_limit: DEFAULT_INPUT_LIMIT,
    deadline: None,
};

#[derive(Deserialize)]
struct Head {
    domain: Spanned<String>,
}

impl Registry<'_> {
    /// Every domain, read within `input_limit` bytes.
    pub fn with_limit(input_limit: u64) -> Registry<'static> {
        Registry {
            input_limit,
            ..REGISTRY
        }
    }

    /// Parses task text; `file` is only used in error messages.
    pub fn parse(&self, file: &Path, text: &str) -> Result<Box<dyn Task>, TaskError> {
        let (limit, deadline) = (self.input_limit, self.deadline);
        let src = Source {
            file,
            text,
            limit,
            deadline,
        };
        // Top-level keys come before the first table, so `domain` is in the
        // text before it: parse that alone when it parses (a large part is
        // then parsed once, not twice), else the whole file for its errors.
        let before = text
            .match_indices('\n')
            .find(|(at, _)| text[at + 1..].trim_start().starts_with('['))
            .map_or(text, |(at, _)| &text[..at + 1]);
        let head: Head = match (Source {
            file,
            text: before,
            limit,
            deadline,
        })
        .parse()
        {
            Ok(h) => h,
            Err(_) => src.parse()?,
        };
        let name = head.domain.get_ref().as_str();
        match self.domains.iter().find(|d| d.name == name) {
            Some(d) => (d.parse)(&src),
            None => {
                let names: Vec<&str> = self.domains.iter().map(|d| d.name).collect();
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
    pub fn load(&self, path: &Path) -> Result<Box<dyn Task>, TaskError> {
        self.parse(path, &source::read_text(path, self.input_limit)?)
    }
}

/// [`Registry::parse`] with every domain and the default input limit.
pub fn parse(file: &Path, text: &str) -> Result<Box<dyn Task>, TaskError> {
    REGISTRY.parse(file, text)
}

/// [`Registry::load`] with every domain and the default input limit.
pub fn load(path: &Path) -> Result<Box<dyn Task>, TaskError> {
    REGISTRY.load(path)
}
