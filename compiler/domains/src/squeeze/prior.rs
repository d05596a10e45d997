//! The prior over the part's orientation, `[part] prior`: a
//! piecewise-constant density over the angle in degrees, uniform on the
//! circle when the task gives none.
//!
//! `prior = [[0, 90, 3.0], [90, 360, 1.0]]` gives, from 0° to 90°, three
//! times the density of the rest. The pieces must cover `[0, 360)` without
//! gap or overlap, in any order; densities are relative (normalised here)
//! and may be zero where the part never lies, but not all zero.
//!
//! The squeeze and the sensor cannot tell an orientation `θ` from `θ + P`
//! (the period, [`super::mechanics`]): the planner's circle is `[0, P)` and
//! the prior is folded onto it, each arc's measure the sum over its `2π/P`
//! copies. Measures are exact: sums of overlaps times densities.

use crate::source::{Source, TaskError};
use std::f64::consts::TAU;
use toml::Spanned;

/// The note `gwn plan` prints when the task gives no prior.
pub const UNIFORM_NOTE: &str = "orientation: uniform on the circle";

/// A normalised piecewise-constant density over `[0, 2π)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Prior {
    /// `(from, to, density)`: radians, sorted, covering `[0, 2π)`; the
    /// densities integrate to 1.
    pieces: Vec<(f64, f64, f64)>,
    /// Whether the task gave it (else the uniform default).
    pub given: bool,
}

impl Default for Prior {
    fn default() -> Self {
        Prior::uniform()
    }
}

impl Prior {
    pub fn uniform() -> Prior {
        Prior {
            pieces: vec![(0.0, TAU, 1.0 / TAU)],
            given: false,
        }
    }

    /// From `(from°, to°, relative density)` pieces, checked as the task
    /// file's are ([`parse`]); `Err` says what is wrong.
    pub fn from_degrees(pieces: &[(f64, f64, f64)]) -> Result<Prior, (usize, String)> {
        let mut order: Vec<usize> = (0..pieces.len()).collect();
        for (i, &(a, b, d)) in pieces.iter().enumerate() {
            if !(a.is_finite() && b.is_finite() && d.is_finite()) {
                return Err((i, "every number must be finite".into()));
            }
            if !(0.0..360.0).contains(&a) || b > 360.0 || b <= a {
                return Err((
                    i,
                    format!("[{a}, {b}] is not an interval of degrees with 0 <= from < to <= 360"),
                ));
            }
            if d < 0.0 {
                return Err((i, format!("the density {d} is negative")));
            }
        }
        if pieces.is_empty() {
            return Err((0, "give at least one piece [from, to, density]".into()));
        }
        order.sort_by(|x, y| pieces[*x].0.total_cmp(&pieces[*y].0));
        let mut at = 0.0;
        for &i in &order {
            let (a, b, _) = pieces[i];
            if a > at {
                return Err((i, format!("nothing covers [{at}°, {a}°)")));
            }
            if a < at {
                return Err((
                    i,
                    format!("[{a}°, {b}°] overlaps the piece ending at {at}°"),
                ));
            }
            at = b;
        }
        if at < 360.0 {
            let last = order[order.len() - 1];
            return Err((last, format!("nothing covers [{at}°, 360°)")));
        }
        let total: f64 = pieces.iter().map(|(a, b, d)| (b - a) * d).sum();
        if total <= 0.0 {
            return Err((0, "every density is zero".into()));
        }
        let rad = |x: f64| x.to_radians();
        Ok(Prior {
            pieces: order
                .iter()
                .map(|&i| {
                    let (a, b, d) = pieces[i];
                    // Density per radian, normalised over the circle.
                    (rad(a), rad(b), d / (rad(1.0) * total))
                })
                .collect(),
            given: true,
        })
    }

    /// The largest density (per radian).
    pub fn max_density(&self) -> f64 {
        self.pieces.iter().map(|p| p.2).fold(0.0, f64::max)
    }

    /// Where the density may jump (radians): the pieces' starts.
    pub fn breaks(&self) -> impl Iterator<Item = f64> + '_ {
        self.pieces.iter().map(|p| p.0)
    }

    /// The probability of `[x, x + len]` (radians, `len <= 2π`), on the
    /// circle of `2π`.
    pub fn measure(&self, x: f64, len: f64) -> f64 {
        let x = x.rem_euclid(TAU);
        let len = len.clamp(0.0, TAU);
        let end = x + len;
        let on_line = |lo: f64, hi: f64| -> f64 {
            self.pieces
                .iter()
                .map(|&(a, b, d)| (hi.min(b) - lo.max(a)).max(0.0) * d)
                .sum()
        };
        if end <= TAU {
            on_line(x, end)
        } else {
            on_line(x, TAU) + on_line(0.0, end - TAU)
        }
    }

    /// The probability of `[x, x + len]` on the planner's circle of
    /// `period` (which divides 2π): the sum over its copies.
    pub fn folded(&self, period: f64, x: f64, len: f64) -> f64 {
        let copies = (TAU / period).round().max(1.0) as usize;
        let len = len.clamp(0.0, period);
        (0..copies)
            .map(|j| self.measure(x + j as f64 * period, len))
            .sum()
    }
}

/// `[part] prior`, checked: the error names the piece and its line.
pub fn parse(src: &Source, prior: &Spanned<Vec<Spanned<Vec<f64>>>>) -> Result<Prior, TaskError> {
    let pieces = prior.get_ref();
    let mut triples = Vec::with_capacity(pieces.len());
    for p in pieces {
        match p.get_ref().as_slice() {
            [a, b, d] => triples.push((*a, *b, *d)),
            other => {
                return Err(src.error(
                    p.span(),
                    format!(
                        "part.prior: a piece is [from_degrees, to_degrees, density], three numbers, not {}",
                        other.len()
                    ),
                ))
            }
        }
    }
    Prior::from_degrees(&triples).map_err(|(i, why)| {
        let span = pieces.get(i).map_or(prior.span(), |p| p.span());
        src.error(span, format!("part.prior: {why}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn pieces_normalise_and_measure_exactly() {
        let p = Prior::from_degrees(&[(90.0, 360.0, 1.0), (0.0, 90.0, 3.0)]).unwrap();
        // 3·90 + 1·270 = 540: the first quarter holds 270/540.
        assert!((p.measure(0.0, PI / 2.0) - 0.5).abs() < 1e-15);
        assert!((p.measure(0.0, TAU) - 1.0).abs() < 1e-15);
        // Wrapping past 2π: [315°, 45°] = 45·1 + 45·3 over 540.
        let w = p.measure(7.0 * PI / 4.0, PI / 2.0);
        assert!((w - 180.0 / 540.0).abs() < 1e-14, "{w}");
        // Folded on a period of π: [0, 90°] and [180°, 270°].
        let f = p.folded(PI, 0.0, PI / 2.0);
        assert!((f - 360.0 / 540.0).abs() < 1e-14, "{f}");
        let u = Prior::uniform();
        assert!((u.folded(PI / 3.0, 0.1, PI / 6.0) - 0.5).abs() < 1e-15);
    }

    fn parse_task(prior: &str) -> Result<crate::squeeze::SqueezeTask, TaskError> {
        let text = format!(
            "domain = \"squeeze\"\nname = \"p\"\n[part]\nvertices = [[0, 0], [50, 0], [12, 30]]\n{prior}\n"
        );
        let src = Source {
            file: std::path::Path::new("p.toml"),
            text: &text,
            limit: crate::source::DEFAULT_INPUT_LIMIT,
            deadline: None,
        };
        crate::squeeze::parse(&src)
    }

    /// In a task file: whole numbers and decimals read alike, a bad piece
    /// is named with its line and column, and no prior is the uniform
    /// default.
    #[test]
    fn the_task_file_prior_is_checked_where_it_is_written() {
        let t = parse_task("prior = [[0, 90, 3.0], [90, 360, 1]]").unwrap();
        assert!(t.prior.given);
        assert!((t.prior.measure(0.0, PI / 2.0) - 0.5).abs() < 1e-15);
        let e = parse_task("prior = [\n  [0, 90, 3.0],\n  [100, 360, 1.0],\n]").unwrap_err();
        assert_eq!((e.line, e.column), (7, 3), "{e:?}");
        assert!(
            e.message.contains("nothing covers [90°, 100°)"),
            "{}",
            e.message
        );
        let e = parse_task("prior = [[0, 360]]").unwrap_err();
        assert!(e.message.contains("three numbers"), "{}", e.message);
        assert_eq!(parse_task("").unwrap().prior, Prior::uniform());
    }

    #[test]
    fn gaps_overlaps_and_bad_numbers_are_refused() {
        for (bad, piece, says) in [
            (
                vec![(0.0, 90.0, 1.0), (100.0, 360.0, 1.0)],
                1,
                "covers [90°, 100°)",
            ),
            (vec![(0.0, 180.0, 1.0), (90.0, 360.0, 1.0)], 1, "overlaps"),
            (vec![(0.0, 300.0, 1.0)], 0, "[300°, 360°)"),
            (vec![(0.0, 360.0, -1.0)], 0, "negative"),
            (vec![(0.0, 360.0, 0.0)], 0, "zero"),
            (vec![(10.0, 5.0, 1.0)], 0, "0 <= from < to"),
            (vec![(0.0, 360.0, f64::NAN)], 0, "finite"),
            (vec![], 0, "at least one"),
        ] {
            let (i, why) = Prior::from_degrees(&bad).unwrap_err();
            assert_eq!(i, piece, "{bad:?}: {why}");
            assert!(why.contains(says), "{bad:?}: {why}");
        }
    }
}
