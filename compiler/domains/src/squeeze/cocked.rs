//! Shortest sensorless plans with friction: the interval method of
//! [`super::interval`] on a squeeze function whose stops are arcs.
//!
//! # The argument
//! With friction a squeeze leaves an orientation inside a friction cone
//! where it is (the cocked arcs, [`super::mechanics`]) and sends one in a
//! gap between stops to the stop it flows to (or, past a shallow minimum,
//! also to the one beyond). In the jaws' frame and unwrapped over several
//! turns, each orientation `φ` then has a lowest outcome `lo(φ)` and a
//! highest `hi(φ)`, both outcomes themselves: `φ` on a stop, a stop's end
//! in a gap. Where the outcomes are not monotone (shallow minima), the
//! least monotone relation holding them is used instead: `hi` is raised to
//! the running maximum from below and `lo` lowered to the running minimum
//! from above. That only adds outcomes, so its plans are sound; the
//! relation without overshoot (no outcome past a shallow minimum) has
//! fewer, and its plan length bounds the truth from below.
//!
//! With `lo` and `hi` monotone the steps of [`super::interval`] carry
//! over with ticks in place of minima:
//! 1. The set of orientations some `j` squeezes finish at one point is an
//!    arc (`{φ : lo(φ) >= x, hi(φ) <= y}` for the arc `[x, y]` finished in
//!    `j - 1`), and turning the first squeeze turns it. So a set can be
//!    finished in `j` squeezes exactly when its smallest covering arc is no
//!    longer than `L_j`, the longest such arc.
//! 2. `L_0 = 0`, and `L_{j+1}` is the longest `[a, b]` with
//!    `hi(b) - lo(a) <= L_j`. For a given `a` the best `b` is the last
//!    with `hi(b) <= lo(a) + L_j`, a binary search over the pieces. Where
//!    `lo` is constant the length falls as `a` grows, and where `lo(a) = a`
//!    it changes only when `a + L_j` reaches the `hi` of a new piece, so
//!    the longest arc starts at a piece's start or end, at a clamp of
//!    `lo`, or at a piece's `hi` less `L_j`: `O(p log p)` for `p` pieces.
//! 3. The first squeeze leaves the stops, spanning `σ`; the shortest plan
//!    is `1 + min {j : σ <= L_j}` squeezes. Each later squeeze puts the
//!    current set's covering arc in the middle of an arc that gave the
//!    next level down.
//!
//! The planning relation keeps [`MARGIN`] ticks at both ends of each arc
//! (so its `L_j` are a little shorter than the truth's); the lower bound's
//! relation keeps none, so a plan that meets it is shortest all the same.

use super::arcs::{self, Arcs, TICKS};
use super::interval::{best_step, NoPlan, Relax};
use super::mechanics::{Flow, SqueezeFn};

const T: i64 = TICKS as i64;

/// Ticks kept between a set and the ends of the arc that takes it (about
/// 6 µrad on a circle of π): the true outcomes are not on ticks, and
/// `gwn verify` finds plans failing without.
pub const MARGIN: u32 = 32;

/// A piece of the unwrapped relation. On a stop (`ident`) the outcome is
/// `φ` itself, clamped: `lo(φ) = min(φ, lo)`, `hi(φ) = max(φ, hi)`; in a
/// gap the outcomes lie in `[lo, hi]`, both ends included.
#[derive(Clone, Copy, Debug)]
struct Piece {
    start: i64,
    end: i64,
    ident: bool,
    lo: i64,
    hi: i64,
}

impl Piece {
    fn lo_at(&self, x: i64) -> i64 {
        if self.ident {
            x.min(self.lo)
        } else {
            self.lo
        }
    }

    fn hi_at(&self, x: i64) -> i64 {
        if self.ident {
            x.max(self.hi)
        } else {
            self.hi
        }
    }

    fn shifted(self, by: i64) -> Piece {
        Piece {
            start: self.start + by,
            end: self.end + by,
            lo: self.lo + by,
            hi: self.hi + by,
            ..self
        }
    }
}

/// The least monotone relation holding `pieces`' outcomes: `hi` raised to
/// the running maximum from below, `lo` lowered to the running minimum
/// from above.
fn monotone_hull(pieces: &mut [Piece]) {
    let mut top = i64::MIN;
    for p in pieces.iter_mut() {
        p.hi = p.hi.max(top);
        top = p.hi_at(p.end);
    }
    let mut bottom = i64::MAX;
    for p in pieces.iter_mut().rev() {
        p.lo = p.lo.min(bottom);
        bottom = p.lo_at(p.start);
    }
}

/// The relation tested `w` ticks either side of each orientation, on
/// `pieces` (unwrapped, tiling, sorted): each new piece holds the outcomes
/// of every piece its window meets, cocked (the orientation itself) if it
/// meets a stop. The first and last `w` ticks lack neighbours and keep
/// fewer outcomes; the turns used lie inside.
fn windowed(pieces: &[Piece], w: i64) -> Vec<Piece> {
    let (Some(first), Some(last)) = (pieces.first(), pieces.last()) else {
        return Vec::new();
    };
    let mut cuts: Vec<i64> = pieces
        .iter()
        .flat_map(|p| [p.start - w, p.start + w])
        .filter(|c| *c >= first.start && *c <= last.end)
        .chain([first.start])
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    (0..cuts.len())
        .map(|k| {
            let start = cuts[k];
            let end = cuts.get(k + 1).map_or(last.end, |c| c - 1);
            let i = pieces
                .partition_point(|p| p.start <= start - w)
                .saturating_sub(1);
            let meet = pieces[i..].iter().take_while(|p| p.start <= end + w);
            let (mut ident, mut lo, mut hi) = (false, i64::MAX, i64::MIN);
            for p in meet {
                if p.ident {
                    // Cocked somewhere in the window: the orientation itself.
                    ident = true;
                } else {
                    lo = lo.min(p.lo);
                    hi = hi.max(p.hi);
                }
            }
            if ident {
                // `lo_at(x) = min(x, lo)`: with no gap in the window, `x`.
                lo = lo.min(end);
                hi = hi.max(start);
            }
            Piece {
                start,
                end,
                ident,
                lo,
                hi,
            }
        })
        .collect()
}

/// An arc `[start, start + len]` of the jaws' frame (unwrapped ticks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Good {
    pub start: i64,
    pub len: i64,
}

/// The squeeze function with friction as a monotone relation on ticks.
pub struct Cocked {
    /// Four turns of pieces, the second starting at `base`.
    pieces: Vec<Piece>,
    base: i64,
    /// Ticks kept clear of each end of an arc a set is put in: outcomes
    /// change at the ends, and the true ones are not on ticks.
    margin: i64,
}

/// A sensorless plan: the squeeze angles after the first (world frame)
/// and the sets they leave, and the lengths `L_1, L_2, …` (ticks).
#[derive(Clone, Debug)]
pub struct CockedPlan {
    pub first: Arcs,
    pub squeezes: Vec<(u32, Arcs)>,
    pub good: Vec<i64>,
}

impl Cocked {
    /// The relation of `f` (`Outer` or `Inner`; `Exact` keeps the true
    /// outcomes and needs them monotone). `None` if there is no gap (every
    /// orientation is cocked) or the relation is not monotone. Sets are put
    /// `margin` ticks inside the arcs that take them.
    pub fn new(f: &SqueezeFn, relax: Relax, margin: u32) -> Option<Cocked> {
        let mut lap = Cocked::lap(f, relax != Relax::Inner)?;
        lap.sort_by_key(|p| p.start);
        let first = lap.first()?.start;
        if f.gaps.is_empty() {
            return None;
        }
        let mut pieces: Vec<Piece> = (-1..=2)
            .flat_map(|k| lap.iter().map(move |p| p.shifted(k * T)))
            .collect();
        if f.window > 0 {
            pieces = windowed(&pieces, i64::from(f.window));
        }
        if relax == Relax::Outer {
            monotone_hull(&mut pieces);
        }
        let monotone = pieces.windows(2).all(|w| {
            w[0].end + 1 == w[1].start
                && w[0].lo_at(w[0].end) <= w[1].lo_at(w[1].start)
                && w[0].hi_at(w[0].end) <= w[1].hi_at(w[1].start)
        });
        monotone.then_some(Cocked {
            pieces,
            base: first,
            margin: i64::from(margin),
        })
    }

    /// One turn of pieces, unsorted: a stop's, and a gap's one to three
    /// (`more`: with the outcomes past a shallow minimum). `None` if a stop
    /// is the whole circle.
    fn lap(f: &SqueezeFn, more: bool) -> Option<Vec<Piece>> {
        let down = |from: i64, t: u32| from - i64::from(arcs::sub(from.rem_euclid(T) as u32, t));
        let up_from = |from: i64, t: u32| from + i64::from(arcs::sub(t, from.rem_euclid(T) as u32));
        let mut lap = Vec::with_capacity(f.stops.len() + f.gaps.len() * 3);
        for s in &f.stops {
            if s.is_full() {
                return None;
            }
            let (start, end) = (i64::from(s.start), i64::from(s.start) + i64::from(s.len));
            lap.push(Piece {
                start,
                end,
                ident: true,
                lo: end,
                hi: start,
            });
        }
        let spread = i64::from(f.spread);
        for g in &f.gaps {
            let s = i64::from(g.arc.start);
            let e = s + i64::from(g.arc.len);
            // The lowest and highest place the targets leave a part at,
            // seen from `from`; `spread` wider with the wrist's error.
            let reach = |from: i64, targets: &mut dyn Iterator<Item = (u32, bool)>| {
                let (lo, hi) = targets
                    .filter(|(t, _)| more || *t == g.left || *t == g.right)
                    .map(|(t, up)| if up { up_from(from, t) } else { down(from, t) })
                    .fold((i64::MAX, i64::MIN), |(a, b), x| (a.min(x), b.max(x)));
                (lo - spread, hi + spread)
            };
            let left = |from: i64| {
                let near = [(g.left, false)];
                if more {
                    reach(from, &mut g.left_targets())
                } else {
                    reach(from, &mut near.into_iter())
                }
            };
            let right = |from: i64| {
                let near = [(g.right, true)];
                if more {
                    reach(from, &mut g.right_targets())
                } else {
                    reach(from, &mut near.into_iter())
                }
            };
            let mut push = |start: i64, end: i64, (lo, hi): (i64, i64)| {
                lap.push(Piece {
                    start,
                    end,
                    ident: false,
                    lo,
                    hi,
                })
            };
            match g.flow {
                Flow::Left => push(s, e, left(s)),
                Flow::Right => push(s, e, right(e)),
                Flow::Split(m) => {
                    let m = s + i64::from(arcs::sub(m, g.arc.start));
                    if m > s {
                        push(s, m - 1, left(s));
                    }
                    push(m, m, (left(m).0.min(right(m).0), left(m).1.max(right(m).1)));
                    if m < e {
                        push(m + 1, e, right(e));
                    }
                }
            }
        }
        Some(lap)
    }

    fn piece(&self, x: i64) -> &Piece {
        let i = self.pieces.partition_point(|p| p.start <= x);
        &self.pieces[i.saturating_sub(1)]
    }

    fn lo(&self, x: i64) -> i64 {
        self.piece(x).lo_at(x)
    }

    /// The last `b` with `hi(b) <= y`.
    fn reach(&self, y: i64) -> Option<i64> {
        let i = self.pieces.partition_point(|p| p.hi_at(p.start) <= y);
        let p = self.pieces.get(i.checked_sub(1)?)?;
        Some(if p.ident { p.end.min(y) } else { p.end })
    }

    /// The arcs one squeeze sends into an arc of length `l`, from the
    /// starts that can be longest (see the module doc), longest first,
    /// each less the margin at both ends.
    pub fn preimages(&self, l: i64) -> Vec<Good> {
        let lap = self.base..self.base + T;
        let mut starts = Vec::with_capacity(self.pieces.len() * 2);
        for p in &self.pieces {
            if lap.contains(&p.start) {
                starts.extend([p.start, p.end]);
                if p.ident && p.lo > p.start && p.lo < p.end {
                    starts.push(p.lo);
                }
            }
            let a = p.hi_at(p.start) - l;
            if lap.contains(&a) {
                starts.push(a);
            }
        }
        starts.sort_unstable();
        starts.dedup();
        let mut out: Vec<Good> = starts
            .into_iter()
            .filter_map(|a| {
                let b = self.reach(self.lo(a) + l)?;
                let len = (b - a).min(T - 1) - 2 * self.margin;
                (len >= 0).then_some(Good {
                    start: a + self.margin,
                    len,
                })
            })
            .collect();
        out.sort_by_key(|g| std::cmp::Reverse(g.len));
        out
    }

    /// `L_0, L_1, …` up to the first at least `sigma`.
    pub fn levels(&self, sigma: i64) -> Result<Vec<i64>, NoPlan> {
        let mut levels = vec![0];
        while let Some(&l) = levels.last().filter(|l| **l < sigma) {
            let next = self.preimages(l).first().map_or(-1, |g| g.len);
            if next <= l {
                return Err(NoPlan::WithFriction {
                    closest: l as f64 * 360.0 / T as f64,
                    span: sigma as f64 * 360.0 / T as f64,
                });
            }
            levels.push(next);
        }
        Ok(levels)
    }

    /// A plan on this relation, its sets computed by `f.apply` (the true
    /// outcomes): sound when the relation holds them (exact or outer).
    /// At most `tries` arcs are tried per squeeze, longest first.
    pub fn plan(&self, f: &SqueezeFn, tries: usize) -> Result<CockedPlan, NoPlan> {
        let first = f.apply(&Arcs::full(), 0);
        let levels = self.levels(covering(&first).1)?;
        let squeezes = self.plan_from(f, &levels, first.clone(), tries)?;
        Ok(CockedPlan {
            first,
            squeezes,
            good: levels.into_iter().skip(1).collect(),
        })
    }

    /// The squeeze angles that put a set whose covering arc starts at `c`
    /// and spans `sigma` in the middle of each arc that takes it to level
    /// `l` (at most `tries`, from the longest arc).
    pub fn angles(&self, c: u32, sigma: i64, l: i64, tries: usize) -> Vec<u32> {
        self.preimages(l)
            .iter()
            .filter(|g| g.len >= sigma)
            .take(tries)
            // Jaw-frame φ = α − θ: the set's arc [c, c + σ] lands on
            // [α − c − σ, α − c], centred in the arc g.
            .map(|g| (i64::from(c) + g.start + sigma + (g.len - sigma) / 2).rem_euclid(T) as u32)
            .collect()
    }

    /// From `here` (any set, in any frame) to a point: each squeeze's angle
    /// in that frame and the set it leaves. `levels`: from [`Cocked::levels`].
    pub fn plan_from(
        &self,
        f: &SqueezeFn,
        levels: &[i64],
        mut here: Arcs,
        tries: usize,
    ) -> Result<Vec<(u32, Arcs)>, NoPlan> {
        let needs = |x: &Arcs| {
            let span = covering(x).1;
            (steps(levels, span).unwrap_or(levels.len()), span)
        };
        let mut squeezes = Vec::new();
        while here.as_point().is_none() {
            let (r, sigma) = needs(&here);
            if r == 0 || r >= levels.len() {
                return Err(NoPlan::BeyondLevels);
            }
            let (c, _) = covering(&here);
            let tried = self
                .angles(c, sigma, levels[r - 1], tries)
                .into_iter()
                .map(|alpha| {
                    let next = f.apply(&here, alpha);
                    (needs(&next), alpha, next)
                });
            let (alpha, next) = best_step(tried, r)?;
            squeezes.push((alpha, next.clone()));
            here = next;
        }
        Ok(squeezes)
    }
}

/// Squeezes a set spanning `span` needs by `levels` (from
/// [`Cocked::levels`]); `None` beyond them.
pub fn steps(levels: &[i64], span: i64) -> Option<usize> {
    levels.iter().position(|l| span <= *l)
}

/// The smallest arc covering a set: its first tick and its length.
pub fn covering(x: &Arcs) -> (u32, i64) {
    let a = x.arcs();
    let Some(last) = a.last() else {
        return (0, 0);
    };
    if last.is_full() {
        return (0, T - 1);
    }
    // The widest gap between one arc's end and the next one's start.
    let (gap, after) = (0..a.len())
        .map(|i| {
            let next = a[(i + 1) % a.len()].start;
            (i64::from(arcs::sub(next, a[i].end())), (i + 1) % a.len())
        })
        .max_by_key(|(g, _)| *g)
        .unwrap_or((0, 0));
    let gap = if a.len() == 1 {
        T - i64::from(a[0].len)
    } else {
        gap
    };
    (a[after].start, T - gap)
}

#[cfg(test)]
mod tests {
    use super::super::arcs::CircleArc;
    use super::*;

    #[test]
    fn covering_takes_the_widest_gap_out() {
        let arc = |start, len| CircleArc { start, len };
        assert_eq!(covering(&Arcs::new(vec![arc(10, 0)])), (10, 0));
        assert_eq!(covering(&Arcs::new(vec![arc(10, 5)])), (10, 5));
        // Two arcs near the wrap: the covering arc runs across it.
        let x = Arcs::new(vec![arc(100, 10), arc(TICKS - 50, 20)]);
        assert_eq!(covering(&x), (TICKS - 50, 160));
        assert_eq!(covering(&Arcs::full()).1, T - 1);
    }
}
