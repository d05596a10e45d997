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
            lines.push(format!("{name} leaves {} unchanged", domain.describe(root)));
        } else if lost(r) {
            lines.push(format!(
                "{name} leads to {}, from which nature can still win",
                domain.describe(r)
            ));
        }
    }
    for (s, range) in &exp.sensings {
        let name = domain.sensor_label(s);
        let branches = &exp.branches[range.clone()];
        if let Some((b, _)) = branches.iter().find(|(_, r)| r == root) {
            let states = join_separated(&domain.member_names(root));
            lines.push(format!(
                "{name} can always answer {}, which never separates {states}",
                domain.reading_label(s, *b)
            ));
        } else if let Some((b, r)) = branches.iter().find(|(_, r)| lost(r)) {
            lines.push(format!(
                "{name} may answer {}, leaving {}, from which nature can still win",
                domain.reading_label(s, *b),
                domain.describe(r)
            ));
        }
    }
    if lines.is_empty() {
        lines.push(format!(
            "no action or sensor changes {}",
            domain.describe(root)
        ));
    }
    lines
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
