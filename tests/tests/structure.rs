//! The layout keeps its promises: no module of a crate depends on a
//! sibling that depends back on it (directly or around a longer cycle), and
//! no source file grows past the size a reader takes in.
//!
//! Dependencies are read from the source code (comments, where docs link
//! to the modules that use a module, are left out): every `crate::a::b`
//! and `super::a` path. A path from module `m` to module `t` counts as an arc
//! between the two children of their closest common ancestor that hold
//! them; a module naming its own ancestors or descendants is not an arc.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const CRATES: &[&str] = &[
    "runtime",
    "compiler/planner",
    "compiler/domains",
    "compiler/physics",
    "compiler/cli",
    "firmware/app",
    "firmware/boards/mps2-an386",
    "firmware/boards/stm32f407",
];

/// Lines a source file may have.
const MAX_LINES: usize = 600;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `src/a/b.rs` and `src/a/b/mod.rs` are module `a::b`; `lib.rs` and
/// `main.rs` the crate root (empty path).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The module paths a file names, as written after `crate::` or `super::`
/// (expanding one level of braces).
fn references(text: &str, here: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (prefix, base) in [
        ("crate::", Vec::new()),
        ("super::", here[..here.len().saturating_sub(1)].to_vec()),
    ] {
        let mut rest = text;
        while let Some(i) = rest.find(prefix) {
            // Not inside a longer name (`my_crate::`).
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let paths: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end]
                    .split(',')
                    .map(|s| s.trim().to_string())
                    .collect()
            } else {
                let end = rest
                    .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .unwrap_or(rest.len());
                vec![rest[..end].to_string()]
            };
            for p in paths {
                let mut full = base.clone();
                full.extend(
                    p.split("::")
                        .filter(|s| !s.is_empty() && *s != "self")
                        .map(str::to_string),
                );
                out.push(full);
            }
        }
    }
    out
}

type Arcs = BTreeMap<Vec<String>, BTreeSet<Vec<String>>>;

/// The arcs between sibling modules of one crate.
fn arcs_of(krate: &str) -> Arcs {
    let src = root().join(krate).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut arcs = Arcs::new();
    for f in &files {
        let here = module_of(&src, f);
        let text: String = std::fs::read_to_string(f)
            .unwrap()
            .lines()
            .map(|l| l.split("//").next().unwrap_or("").to_string() + "\n")
            .collect();
        for r in references(&text, &here) {
            // The longest prefix that is a module.
            let target = (0..=r.len())
                .rev()
                .map(|k| r[..k].to_vec())
                .find(|p| modules.contains(p))
                .unwrap_or_default();
            let common = here.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < here.len() && common < target.len() {
                arcs.entry(here[..=common].to_vec())
                    .or_default()
                    .insert(target[..=common].to_vec());
            }
        }
    }
    arcs
}

/// Cycles, as "a -> b -> a": an arc a -> b with a path back from b to a.
fn cycles(arcs: &Arcs) -> Vec<String> {
    let mut found = Vec::new();
    for (a, outs) in arcs {
        for b in outs {
            let mut stack = vec![(b.clone(), vec![a.join("::"), b.join("::")])];
            let mut seen = BTreeSet::new();
            while let Some((m, path)) = stack.pop() {
                if &m == a {
                    found.push(path.join(" -> "));
                    break;
                }
                if !seen.insert(m.clone()) {
                    continue;
                }
                for n in arcs.get(&m).into_iter().flatten() {
                    let mut p = path.clone();
                    p.push(n.join("::"));
                    stack.push((n.clone(), p));
                }
            }
        }
    }
    found
}

#[test]
fn no_module_depends_on_a_sibling_that_depends_back() {
    for krate in CRATES {
        let c = cycles(&arcs_of(krate));
        assert!(c.is_empty(), "{krate}: module cycles: {c:#?}");
    }
}

#[test]
fn the_cycle_check_finds_a_planted_cycle() {
    let m = |s: &str| vec![s.to_string()];
    let mut arcs = Arcs::new();
    arcs.entry(m("a")).or_default().insert(m("b"));
    arcs.entry(m("b")).or_default().insert(m("c"));
    assert!(cycles(&arcs).is_empty());
    arcs.entry(m("c")).or_default().insert(m("a"));
    assert_eq!(cycles(&arcs)[0], "a -> b -> c -> a");
    let here = vec!["a".to_string()];
    let refs = references("use crate::b::X; use super::{c, d::e};", &here);
    assert_eq!(
        refs,
        vec![
            vec!["b".to_string(), "X".to_string()],
            vec!["c".to_string()],
            vec!["d".to_string(), "e".to_string()],
        ]
    );
}

#[test]
fn no_source_file_is_too_long() {
    let mut long = Vec::new();
    for krate in CRATES.iter().chain(&["tests"]) {
        let mut files = Vec::new();
        sources(&root().join(krate), &mut files);
        for f in files {
            let n = std::fs::read_to_string(&f).unwrap().lines().count();
            if n > MAX_LINES {
                long.push(format!("{} ({n} lines)", f.display()));
            }
        }
    }
    assert!(long.is_empty(), "over {MAX_LINES} lines: {long:#?}");
}
