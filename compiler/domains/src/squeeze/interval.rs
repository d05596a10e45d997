//! Shortest sensorless plans without friction in polynomial time:
//! Goldberg's interval method ("Orienting polygonal parts without
//! sensors", Algorithmica 10, 1993), on this domain's squeeze function,
//! nondeterministic outcomes included.
//!
//! # The argument
//! Write an orientation as `φ`, the jaws' angle in the part's frame, in
//! ticks. Without friction, a squeeze at angle `α` to the last one maps a
//! set `Φ` to `s(Φ + α)`, where `s` sends each `φ` to one minimum of the
//! diameter function, or to a run of neighbouring minima at an unstable
//! maximum or past a shallow minimum ([`PointSqueeze`]'s pieces). `s` is
//! monotone: the pieces come in order around the circle, and so do the runs
//! they send to.
//! 1. Nothing is known at first, so the first squeeze, at any angle, leaves
//!    the part at one of the minima, `M`.
//! 2. Call an arc *j-good* if some `j` squeezes send every orientation in
//!    it to one and the same minimum. For given angles and a given final
//!    minimum, the orientations that end there form an arc (the preimage of
//!    an arc under a monotone map is an arc), and turning the first angle
//!    turns that arc. So a set can be finished in `j` squeezes exactly when
//!    its smallest covering arc is no longer than the longest j-good arc,
//!    `L_j`: the set's value depends on its span alone.
//! 3. `L_0 = 0`. An arc is (j+1)-good when one squeeze sends it into a
//!    j-good arc. A squeeze leaves only minima, so that is a run `R` of
//!    minima spanning at most `L_j`, and what a squeeze sends into `R` is
//!    the run of pieces whose targets lie in `R`, an arc. `L_{j+1}` is the
//!    longest of these preimages over the runs spanning at most `L_j`:
//!    binary searches over the pieces, `O(m log m)` for `m` minima.
//! 4. The shortest plan is `1 + min {j : σ(M) <= L_j}` squeezes, `σ(M)`
//!    the length of the smallest arc covering `M`. Each squeeze puts the
//!    current set's covering arc inside the preimage that gave `L_j`, in
//!    the middle of the angles that do (away from the pieces' ends), and the
//!    result spans at most `L_{j-1}`. If `L` stops growing short of `σ(M)`,
//!    no plan exists.
//!
//! `L` grows at every step until then, so there are at most as many steps
//! as distinct preimage lengths, and in practice a handful: the whole plan
//! costs `O(k m log m)` for `k` steps. The search over sets of minima
//! ([`super::domain`]) finds plans of the same length wherever it finishes
//! (a test compares them on random parts).

use super::arcs::{self, TICKS};
use super::points::PointSqueeze;
use gwn_planner::belief::{StateSet, Wide};

const T: i64 = TICKS as i64;

/// A piece over the unwrapped circle: ticks grow by `TICKS` and minima
/// indexes by their number at each turn.
#[derive(Clone, Copy, Debug)]
struct Piece {
    start: i64,
    end: i64,
    lo: i64,
    hi: i64,
}

/// The squeeze function's pieces and minima, unwrapped, relative to the
/// first minimum.
pub struct Intervals {
    q: i64,
    /// Minima ticks relative to the first one, ascending.
    rel: Vec<i64>,
    pieces: Vec<Piece>,
}

/// Which monotone relation to plan on ([`Intervals::new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relax {
    /// The true outcomes; `None` unless they are monotone.
    Exact,
    /// More outcomes than the truth (sound: its plans work), monotone.
    Outer,
    /// Fewer (no overshoot past shallow minima): its plan lengths bound the
    /// truth from below (friction only, [`super::cocked`]).
    Inner,
}

/// The longest j-good arc: its length and first tick (relative).
#[derive(Clone, Copy, Debug)]
struct Good {
    len: i64,
    start: i64,
}

/// Why the interval method has no plan.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NoPlan {
    /// Frictionless: the longest good arc stops growing at `closest`
    /// degrees, short of the `span` of the `stable` orientations.
    #[error(
        "no squeeze brings the {stable} stable orientations closer together than an arc of {closest:.3}° \
         (they span {span:.3}° of the {ticks}-tick circle)",
        ticks = TICKS
    )]
    Frictionless {
        stable: i64,
        closest: f64,
        span: f64,
    },
    /// With friction, the same after the first squeeze ([`super::cocked`]).
    #[error(
        "with friction, no squeeze brings the orientations closer together than \
         an arc of {closest:.3}° (after the first squeeze they span {span:.3}°)"
    )]
    WithFriction { closest: f64, span: f64 },
    #[error("internal: a set beyond the levels")]
    BeyondLevels,
    #[error("internal: no arc holds the set")]
    NoArc,
    #[error("internal: a squeeze left a set needing {0} more")]
    NoProgress(usize),
}

/// A sensorless plan: the squeezes after the first (angles relative to
/// the last squeeze) and the minima each one leaves possible.
#[derive(Clone, Debug)]
pub struct IntervalPlan {
    pub squeezes: Vec<(u32, Vec<usize>)>,
    /// The lengths `L_1, L_2, …` computed (ticks).
    pub good: Vec<i64>,
}

impl Intervals {
    /// The pieces of `ps`, each with the run of minima it sends to,
    /// unwrapped: a part flowing left ends below where it starts, flowing
    /// right above. `None` if a piece's targets are not a run of
    /// neighbouring minima or (for [`Relax::Exact`]) the runs are out of
    /// order (then the method does not apply).
    pub fn new(ps: &PointSqueeze, relax: Relax) -> Option<Intervals> {
        let minima = ps.minima_ticks();
        let q = minima.len() as i64;
        let base = *minima.first()?;
        let rel: Vec<i64> = minima.iter().map(|m| arcs::sub(*m, base) as i64).collect();
        let mut lap = Intervals::lap(ps, base)?;
        lap.sort_by_key(|p| p.0);
        let mut pieces = Vec::with_capacity(lap.len() * 4);
        for k in -1..=2 {
            for &(s, lo, hi) in &lap {
                pieces.push(Piece {
                    start: s + k * T,
                    end: 0,
                    lo: lo + k * q,
                    hi: hi + k * q,
                });
            }
        }
        if relax == Relax::Outer {
            // The least monotone relation containing the true one: every
            // piece may also end where an earlier one may end above it, or a
            // later one below it.
            for i in 1..pieces.len() {
                pieces[i].hi = pieces[i].hi.max(pieces[i - 1].hi);
            }
            for i in (0..pieces.len() - 1).rev() {
                pieces[i].lo = pieces[i].lo.min(pieces[i + 1].lo);
            }
            // The laps at either end lack neighbours: use the middle two.
        }
        let n = pieces.len();
        let last_end = pieces.first()?.start + 4 * T - 1;
        for i in 0..n {
            pieces[i].end = pieces.get(i + 1).map_or(last_end, |p| p.start - 1);
        }
        let ordered = pieces
            .windows(2)
            .all(|w| w[0].lo <= w[1].lo && w[0].hi <= w[1].hi && w[0].end >= w[0].start);
        ordered.then_some(Intervals { q, rel, pieces })
    }

    /// One turn of pieces, unsorted, as (start tick, lowest and highest
    /// minimum index it sends to), relative to the first minimum at `base`.
    /// `None` as for [`Intervals::new`].
    fn lap(ps: &PointSqueeze, base: u32) -> Option<Vec<(i64, i64, i64)>> {
        let q = ps.minima() as i64;
        ps.pieces()
            .zip(ps.unwrapped())
            .map(|((start, targets), (_, lo, hi))| {
                let mut sorted: Vec<i64> = Vec::with_capacity(targets.len());
                sorted.extend(targets.iter().map(|k| i64::from(*k)));
                sorted.sort_unstable();
                sorted.dedup();
                // A run of neighbours: as many distinct minima as it spans
                // (or every one, round the circle).
                let run = hi - lo + 1 == sorted.len() as i64 || hi - lo + 1 >= q;
                // Relative to the first minimum: a piece below it belongs
                // to the turn before.
                let s = i64::from(start);
                let turn = i64::from(start < base);
                run.then_some((s - i64::from(base) + turn * T, lo + turn * q, hi + turn * q))
            })
            .collect()
    }

    /// The tick of unwrapped minimum `u`, relative to the first minimum.
    fn pos(&self, u: i64) -> i64 {
        self.rel[u.rem_euclid(self.q) as usize] + u.div_euclid(self.q) * T
    }

    /// For each minimum `i`, the preimage of the longest run from `i`
    /// spanning at most `l`: the (j+1)-good arcs, given `L_j = l`.
    fn preimages(&self, l: i64) -> impl Iterator<Item = Good> + '_ {
        (0..self.q).filter_map(move |i| {
            // The longest run from minimum i spanning at most l (never all
            // of them: that case is finished before).
            let (mut k, mut hi) = (i, i + self.q - 2);
            while k < hi {
                let mid = (k + hi + 1) / 2;
                if self.pos(mid) - self.pos(i) <= l {
                    k = mid;
                } else {
                    hi = mid - 1;
                }
            }
            let p1 = self.pieces.partition_point(|p| p.lo < i);
            let p2 = self.pieces.partition_point(|p| p.hi <= k);
            (p2 > 0 && p1 < p2).then(|| Good {
                len: self.pieces[p2 - 1].end - self.pieces[p1].start,
                start: self.pieces[p1].start,
            })
        })
    }

    /// The longest (j+1)-good arc, given `L_j = l`.
    fn grow(&self, l: i64) -> Good {
        self.preimages(l)
            .fold(Good { len: -1, start: 0 }, |best, g| {
                if g.len > best.len {
                    g
                } else {
                    best
                }
            })
    }

    /// `L_0, L_1, …` up to the first that covers all the minima.
    fn levels(&self) -> Result<Vec<Good>, NoPlan> {
        let all: Vec<usize> = (0..self.q as usize).collect();
        let sigma = self.span(&all).0;
        let mut levels = vec![Good { len: 0, start: 0 }];
        while levels.last().map_or(0, |g| g.len) < sigma {
            let l = levels.last().map_or(0, |g| g.len);
            let next = self.grow(l);
            if next.len <= l {
                return Err(NoPlan::Frictionless {
                    stable: self.q,
                    closest: l as f64 * 360.0 / T as f64,
                    span: sigma as f64 * 360.0 / T as f64,
                });
            }
            levels.push(next);
        }
        Ok(levels)
    }

    /// The fewest squeezes that orient the part from any orientation, under
    /// this relation.
    pub fn steps(&self) -> Result<usize, NoPlan> {
        Ok(self.levels()?.len())
    }

    /// `L_0, L_1, …` (ticks): a set of minima spanning `σ` needs the first
    /// `j` with `σ <= L_j` squeezes, under this relation.
    pub fn good_lengths(&self) -> Result<Vec<i64>, NoPlan> {
        Ok(self.levels()?.iter().map(|g| g.len).collect())
    }

    /// A plan on this relation, its sets computed with the true outcomes
    /// (`ps`): sound when the relation has every true outcome (exact or
    /// outer).
    pub fn plan(&self, ps: &PointSqueeze) -> Result<IntervalPlan, NoPlan> {
        self.plan_from(ps, (0..self.q as usize).collect())
    }

    /// As [`Intervals::plan`], from the minima `set` (indexes) instead of
    /// all of them.
    pub fn plan_from(
        &self,
        ps: &PointSqueeze,
        mut set: Vec<usize>,
    ) -> Result<IntervalPlan, NoPlan> {
        let levels = self.levels()?;
        let needs = |span: i64| {
            levels
                .iter()
                .position(|g| span <= g.len)
                .unwrap_or(levels.len())
        };
        let minima = ps.minima_ticks();

        let mut squeezes = Vec::new();
        while set.len() > 1 {
            let (sigma, first) = self.span(&set);
            let r = needs(sigma);
            if r == 0 || r >= levels.len() {
                return Err(NoPlan::BeyondLevels);
            }
            // Every arc that one squeeze sends into an (r-1)-good arc and
            // that can hold the set, with the set in the middle of it; of
            // the true results, the one needing fewest squeezes, then the
            // narrowest (the relation may overstate what a squeeze leaves).
            let points: Vec<u32> = set.iter().map(|k| arcs::sub(0, minima[*k])).collect();
            let tries = self
                .preimages(levels[r - 1].len)
                .filter(|g| g.len >= sigma)
                .map(|g| {
                    let shift = g.start - first + (g.len - sigma) / 2;
                    let alpha = shift.rem_euclid(T) as u32;
                    let result: Wide = ps.result(&points, alpha);
                    let mut next = Vec::with_capacity(result.len());
                    result.for_each(|k| next.push(k));
                    let span = self.span(&next).0;
                    ((needs(span), span), alpha, next)
                });
            let (alpha, next) = best_step(tries, r)?;
            squeezes.push((alpha, next.clone()));
            set = next;
        }
        Ok(IntervalPlan {
            squeezes,
            good: levels.iter().skip(1).map(|g| g.len).collect(),
        })
    }

    /// The smallest arc covering the minima `set` (indexes): its length and
    /// first tick, relative to the first minimum.
    fn span(&self, set: &[usize]) -> (i64, i64) {
        covering(set.iter().map(|k| self.rel[*k]).collect())
    }
}

/// Of the squeezes tried from a set needing `r` more, the one whose result
/// needs fewest (then spans least): its angle and result. An error if none
/// was tried or the best does not need fewer, which a sound relation rules
/// out.
pub fn best_step<S>(
    tries: impl Iterator<Item = ((usize, i64), u32, S)>,
    r: usize,
) -> Result<(u32, S), NoPlan> {
    let Some(((r_next, _), alpha, next)) = tries.min_by_key(|(key, ..)| *key) else {
        return Err(NoPlan::NoArc);
    };
    if r_next >= r {
        return Err(NoPlan::NoProgress(r_next));
    }
    Ok((alpha, next))
}

/// The smallest arc covering the ticks `t` (in `[0, TICKS)`, any order):
/// its length and first tick.
fn covering(mut t: Vec<i64>) -> (i64, i64) {
    t.sort_unstable();
    let Some(&lowest) = t.first() else {
        return (0, 0);
    };
    let n = t.len();
    // The widest gap, wrapping from the last tick to the first.
    let (gap, after) = (0..n)
        .map(|i| {
            let next = if i + 1 < n { t[i + 1] } else { lowest + T };
            (next - t[i], (i + 1) % n)
        })
        .max_by_key(|(g, _)| *g)
        .unwrap_or((T, 0));
    (T - gap, t[after])
}

/// The length of the smallest arc covering the ticks `t`.
pub fn span_of(t: impl IntoIterator<Item = u32>) -> i64 {
    covering(t.into_iter().map(i64::from).collect()).0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages are those the method wrote as text before it had a
    /// type: `gwn plan` prints them as the reason nature wins.
    #[test]
    fn no_plan_reads_as_before() {
        let (l, sigma) = (1.0f64 / 3.0, 120.25f64);
        let stuck = NoPlan::Frictionless {
            stable: 4,
            closest: l,
            span: sigma,
        };
        assert_eq!(
            stuck.to_string(),
            format!(
                "no squeeze brings the {} stable orientations closer together than an arc of {:.3}° \
                 (they span {:.3}° of the {TICKS}-tick circle)",
                4, l, sigma
            )
        );
        let cocked = NoPlan::WithFriction {
            closest: l,
            span: sigma,
        };
        assert_eq!(
            cocked.to_string(),
            format!(
                "with friction, no squeeze brings the orientations closer together than \
                 an arc of {:.3}° (after the first squeeze they span {:.3}°)",
                l, sigma
            )
        );
        assert_eq!(
            NoPlan::NoProgress(2).to_string(),
            "internal: a squeeze left a set needing 2 more"
        );
    }
}
