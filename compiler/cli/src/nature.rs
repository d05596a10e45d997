//! `--nature`, as `gwn simulate` and `gwn emulate` both take it.

use crate::io::{Failure, Input};
use gwn_domains::simulate::Nature;
use std::path::PathBuf;

/// `--nature` as given: a word, or `script:FILE`.
#[derive(Clone, Debug, PartialEq)]
pub enum NatureArg {
    Adversarial,
    Random,
    Every,
    /// The file may be empty (`script:`): each command words that itself.
    Script(PathBuf),
}

impl NatureArg {
    /// `None` for anything else; each command's message lists the words in
    /// its own help's order.
    pub fn parse(s: &str) -> Option<NatureArg> {
        Some(match s {
            "adversarial" => NatureArg::Adversarial,
            "random" => NatureArg::Random,
            "every" => NatureArg::Every,
            s => NatureArg::Script(s.strip_prefix("script:")?.into()),
        })
    }

    /// The nature itself, a script read as any input file.
    pub fn nature(self, input: Input) -> Result<Nature, Failure> {
        Ok(match self {
            NatureArg::Adversarial => Nature::Adversarial,
            NatureArg::Random => Nature::Random,
            NatureArg::Every => Nature::Every,
            NatureArg::Script(f) => Nature::Script(input.script(&f)?),
        })
    }
}

/// The lines `simulate` and `emulate` add to their run summaries: the 95%
/// intervals of a random nature, and the stochastic ends.
pub fn run_lines(
    intervals: (Option<[f64; 2]>, Option<[f64; 2]>),
    (hopeful, hopeful_right, gave_up): (usize, usize, usize),
) -> Vec<String> {
    let mut out = Vec::new();
    if let (Some([p0, p1]), Some([m0, m1])) = intervals {
        out.push(format!(
            "95% intervals: success rate {p0:.4} to {p1:.4}, mean steps {m0:.4} to {m1:.4}"
        ));
    }
    if hopeful + gave_up > 0 {
        out.push(format!(
            "{hopeful} hopeful ends ({hopeful_right} with the goal holding); {gave_up} give-ups"
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::NatureArg;

    #[test]
    fn words_and_scripts() {
        assert_eq!(NatureArg::parse("every"), Some(NatureArg::Every));
        assert_eq!(
            NatureArg::parse("script:a/b.txt"),
            Some(NatureArg::Script("a/b.txt".into()))
        );
        assert_eq!(
            NatureArg::parse("script:"),
            Some(NatureArg::Script("".into()))
        );
        for bad in ["Every", "script", "", "adversarial "] {
            assert_eq!(NatureArg::parse(bad), None, "{bad:?}");
        }
    }
}
