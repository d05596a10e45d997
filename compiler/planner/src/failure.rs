//! Why nature wins: the reason `gwn plan` gives when there is no winning
//! strategy.

use crate::game::{Describe, Expansion};
use crate::search::{Solution, UNSOLVED};

/// Why nature wins from the root: one line for each move the robot has
/// there, naming the outcome that defeats it.
pub fn explain_failure<D: Describe>(domain: &D, solution: &Solution<D>) -> Vec<String> {
    let root = solution.root();
    let lost = |b: &D::Belief| solution.value_of(b).is_none_or(|v| v == UNSOLVED);
    let mut exp = Expansion::<D>::default();
    domain.expand(root, &mut exp);
    let mut lines = Vec::new();
    for (a, r) in &exp.actions {
        let name = domain.action_label(a);
        if r == root {
            lines.push(format!("{name} leaves {} unchanged", short(domain, root)));
        } else if lost(r) {
            lines.push(format!(
                "{name} leads to {}, from which nature can still win",
                short(domain, r)
            ));
        }
    }
    for (s, range) in &exp.sensings {
        let name = domain.sensor_label(s);
        let branches = &exp.branches[range.clone()];
        if let Some((b, _)) = branches.iter().find(|(_, r)| r == root) {
            let states = join_separated(&domain.member_names(root));
            let states = clip(states, domain.member_names(root).len());
            lines.push(format!(
                "{name} can always answer {}, which never separates {states}",
                domain.reading_label(s, *b)
            ));
        } else if let Some((b, r)) = branches.iter().find(|(_, r)| lost(r)) {
            lines.push(format!(
                "{name} may answer {}, leaving {}, from which nature can still win",
                domain.reading_label(s, *b),
                short(domain, r)
            ));
        }
    }
    if lines.len() > MAX_LINES {
        let more = lines.len() - MAX_LINES;
        lines.truncate(MAX_LINES);
        lines.push(format!(
            "and {more} more moves, after each of which nature can also win"
        ));
    }
    if lines.is_empty() {
        lines.push(format!(
            "no action or sensor changes {}",
            short(domain, root)
        ));
    }
    lines
}

/// Moves named in a reason at most; a large task's reason stays readable.
const MAX_LINES: usize = 12;

/// Characters of one set's description at most.
const MAX_SET_CHARS: usize = 200;

/// A belief's description, cut short when long.
fn short<D: Describe>(domain: &D, b: &D::Belief) -> String {
    let text = domain.describe(b);
    if text.len() <= MAX_SET_CHARS {
        return text;
    }
    clip(text, domain.member_names(b).len())
}

/// `text` cut to about [`MAX_SET_CHARS`], saying how many members there
/// are in all.
fn clip(text: String, members: usize) -> String {
    if text.len() <= MAX_SET_CHARS {
        return text;
    }
    let mut end = MAX_SET_CHARS;
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}... ({members} in all)", &text[..end])
}

/// "A from B", "A, B and C".
fn join_separated(names: &[String]) -> String {
    match names {
        [] => "nothing".into(),
        [a] => a.clone(),
        [a, b] => format!("{a} from {b}"),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}
