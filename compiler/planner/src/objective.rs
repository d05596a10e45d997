//! What a plan is judged by: `gwn plan --objective`.

use std::fmt;
use std::str::FromStr;

/// The objective of a plan. Only `Worst` plans need no probabilities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Objective {
    /// The fewest worst-case steps (the paper's, and the default).
    #[default]
    Worst,
    /// Among plans that reach a goal on every run, the least expected
    /// number of steps.
    Expected,
    /// Among plans of at most this many steps, the highest probability
    /// of ending in the goal it claims.
    Within(u32),
    /// The fewest worst-case steps among plans that end in the goal they
    /// claim with at least this probability.
    Chance(f64),
}

impl Objective {
    /// Whether plans of this objective may end where the goal is not
    /// certain.
    pub fn allows_hope(self) -> bool {
        matches!(self, Objective::Within(_) | Objective::Chance(_))
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Objective::Worst => write!(f, "worst"),
            Objective::Expected => write!(f, "expected"),
            Objective::Within(k) => write!(f, "within:{k}"),
            Objective::Chance(p) => write!(f, "chance:{p}"),
        }
    }
}

impl FromStr for Objective {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let usage = "give worst, expected, within:K (K steps at most) or chance:P (0 < P <= 1)";
        match s.split_once(':') {
            None if s == "worst" => Ok(Objective::Worst),
            None if s == "expected" => Ok(Objective::Expected),
            Some(("within", k)) => k
                .parse::<u32>()
                .ok()
                .filter(|k| *k <= MAX_STEPS)
                .map(Objective::Within)
                .ok_or_else(|| {
                    format!("within:{k}: K must be a whole number of steps from 0 to {MAX_STEPS}")
                }),
            Some(("chance", p)) => p
                .parse::<f64>()
                .ok()
                .filter(|p| p.is_finite() && *p > 0.0 && *p <= 1.0)
                .map(Objective::Chance)
                .ok_or_else(|| format!("chance:{p}: P must be a probability above 0, at most 1")),
            _ => Err(format!("unknown objective \"{s}\": {usage}")),
        }
    }
}

/// Steps a stochastic plan may take at most (the table's depth is a
/// `u32`, but the search is exponential in it long before).
pub const MAX_STEPS: u32 = 1000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_read_back_as_written() {
        for s in ["worst", "expected", "within:3", "chance:0.97", "chance:1"] {
            assert_eq!(s.parse::<Objective>().unwrap().to_string(), s);
        }
        for bad in [
            "best", "within", "within:-1", "within:x", "chance:0", "chance:1.5", "chance:nan",
            "worst:2",
        ] {
            assert!(bad.parse::<Objective>().is_err(), "{bad}");
        }
    }
}
