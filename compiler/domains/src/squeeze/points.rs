//! Fast squeezes of finite orientation sets without friction.
//!
//! Without friction every orientation a squeeze leaves is a minimum of the
//! diameter function (a stop of [`SqueezeFn`]), at `α − t` for a minimum
//! `t`. Turned into the jaws' frame (by `−α`) a result is a subset of the
//! minima: a bitset. Expanding a node then costs, per class of jaw angles,
//! one binary search per orientation, and duplicates and supersets among
//! the classes are dropped on bitsets before any [`Arcs`] is built. The
//! results are exactly those of [`SqueezeFn::apply`] turned by `−α` (a test
//! checks this on random parts).

use super::arcs::{self, Arcs, CircleArc};
use super::mechanics::{Flow, SqueezeFn};
use gwn_planner::belief::StateSet;

/// The squeeze function as a table of pieces, each sending its
/// orientations (in the squeeze frame) to one or more minima.
#[derive(Clone, Debug)]
pub struct PointSqueeze {
    /// Minima ticks, ascending.
    minima: Vec<u32>,
    /// Piece starts, ascending; piece `k` ends where piece `k + 1` starts.
    starts: Vec<u32>,
    /// Piece `k` sends to `flat[ranges[k].0..ranges[k].1]` (minima indexes).
    ranges: Vec<(u32, u32)>,
    flat: Vec<u16>,
    /// For each entry of `flat`, the turn of the circle the minimum is in,
    /// seen from the piece's start: -1 below 0, 0, or 1 beyond the period.
    laps: Vec<i8>,
}

/// A piece while the table is built: start, end, and targets as (minimum
/// index, turn).
type Raw = (u32, u32, Vec<(u16, i8)>);

impl PointSqueeze {
    /// `None` when the function has cocked arcs (friction), or its pieces do
    /// not tile the circle (stops closer than two ticks). The pieces are
    /// those of `f` tested [`SqueezeFn::window`] ticks either side.
    pub fn new(f: &SqueezeFn) -> Option<PointSqueeze> {
        if f.stops.is_empty() || f.stops.iter().any(|s| s.len != 0) || f.stops.len() > 1 << 15 {
            return None;
        }
        let minima: Vec<u32> = f.stops.iter().map(|s| s.start).collect();
        let index = |t: u32| minima.binary_search(&t).ok().map(|i| i as u16);
        // A target seen from a piece starting at `from`: below it or above.
        let target = |from: u32, (t, up): (u32, bool)| -> Option<(u16, i8)> {
            let lap = match (up, t > from) {
                (false, true) => -1,
                (true, false) if t < from => 1,
                _ => 0,
            };
            Some((index(t)?, lap))
        };
        let mut pieces: Vec<Raw> = Vec::new();
        for (k, m) in minima.iter().enumerate() {
            let held = f
                .held_targets(k)
                .map(|t| target(*m, t))
                .collect::<Option<_>>()?;
            pieces.push((*m, *m, held));
        }
        for g in &f.gaps {
            let (s, e) = (g.arc.start, g.arc.end());
            let towards = |from: u32, left: bool, right: bool| -> Option<Vec<(u16, i8)>> {
                let l = g.left_targets().filter(|_| left);
                let r = g.right_targets().filter(|_| right);
                l.chain(r).map(|t| target(from, t)).collect()
            };
            match g.flow {
                Flow::Left => pieces.push((s, e, towards(s, true, false)?)),
                Flow::Right => pieces.push((s, e, towards(s, false, true)?)),
                Flow::Split(m) => {
                    if m != s {
                        pieces.push((s, arcs::sub(m, 1), towards(s, true, false)?));
                    }
                    pieces.push((m, m, towards(m, true, true)?));
                    if m != e {
                        let after = arcs::add(m, 1);
                        pieces.push((after, e, towards(after, false, true)?));
                    }
                }
            }
        }
        pieces.sort_by_key(|p| p.0);
        let n = pieces.len();
        let tiles = (0..n).all(|k| arcs::sub(pieces[(k + 1) % n].0, pieces[k].1) == 1);
        if !tiles {
            return None;
        }
        if f.window > 0 {
            pieces = windowed(&pieces, f.window);
        }
        let mut out = PointSqueeze {
            minima,
            starts: Vec::with_capacity(pieces.len()),
            ranges: Vec::with_capacity(pieces.len()),
            flat: Vec::new(),
            laps: Vec::new(),
        };
        for (s, _, mut t) in pieces {
            t.sort_unstable();
            t.dedup();
            let lo = out.flat.len() as u32;
            out.flat.extend(t.iter().map(|(k, _)| *k));
            out.laps.extend(t.iter().map(|(_, l)| *l));
            out.starts.push(s);
            out.ranges.push((lo, out.flat.len() as u32));
        }
        Some(out)
    }

    /// Each piece's start and the lowest and highest minimum it sends to,
    /// unwrapped: minimum `k` in turn `l` is `k + l·q` for `q` minima.
    pub fn unwrapped(&self) -> impl Iterator<Item = (u32, i64, i64)> + '_ {
        let q = self.minima.len() as i64;
        self.starts
            .iter()
            .zip(&self.ranges)
            .map(move |(s, (lo, hi))| {
                let (lo, hi) = (*lo as usize, *hi as usize);
                let u = self.flat[lo..hi]
                    .iter()
                    .zip(&self.laps[lo..hi])
                    .map(|(k, l)| i64::from(*k) + i64::from(*l) * q);
                let (a, b) = u.fold((i64::MAX, i64::MIN), |(a, b), x| (a.min(x), b.max(x)));
                (*s, a, b)
            })
    }

    pub fn minima(&self) -> usize {
        self.minima.len()
    }

    /// The minima's ticks, ascending (in the squeeze frame).
    pub fn minima_ticks(&self) -> &[u32] {
        &self.minima
    }

    /// The pieces in order: each one's first tick and the minima (indexes,
    /// ascending) it sends its orientations to. A piece ends where the next
    /// one starts.
    pub fn pieces(&self) -> impl Iterator<Item = (u32, &[u16])> + '_ {
        self.starts
            .iter()
            .zip(&self.ranges)
            .map(|(s, (lo, hi))| (*s, &self.flat[*lo as usize..*hi as usize]))
    }

    /// The minima a squeeze-frame orientation `phi` settles to.
    pub fn targets(&self, phi: u32) -> &[u16] {
        // The piece with the greatest start <= phi; before the first start,
        // the last piece (it wraps).
        let k = match self.starts.partition_point(|s| *s <= phi) {
            0 => self.starts.len() - 1,
            k => k - 1,
        };
        let (lo, hi) = self.ranges[k];
        &self.flat[lo as usize..hi as usize]
    }

    /// The minima a squeeze at `alpha` sends the orientations `points` to.
    pub fn result<S: StateSet>(&self, points: &[u32], alpha: u32) -> S {
        let mut s = S::empty(self.minima.len());
        for p in points {
            for t in self.targets(arcs::sub(alpha, *p)) {
                s.insert(*t as usize);
            }
        }
        s
    }

    /// The minima (mod 64) of a set in the jaws' frame; all bits for a set
    /// that is not made of minima.
    pub fn signature(&self, x: &Arcs) -> u64 {
        let mut sig = 0u64;
        for a in x.arcs() {
            match self.minima.binary_search(&arcs::sub(0, a.start)) {
                Ok(k) if a.len == 0 => sig |= 1 << (k % 64),
                _ => return u64::MAX,
            }
        }
        sig
    }

    /// A result as orientations in the jaws' frame.
    pub fn arcs<S: StateSet>(&self, s: &S) -> Arcs {
        let mut v = Vec::with_capacity(s.len());
        s.for_each(|k| v.push(CircleArc::point(arcs::sub(0, self.minima[k]))));
        Arcs::new(v)
    }
}

/// The pieces of the relation tested `w` ticks either side: each new piece
/// sends to every target of the pieces its window meets. `pieces` tile
/// the circle, sorted by start.
fn windowed(pieces: &[Raw], w: u32) -> Vec<Raw> {
    let t = i64::from(arcs::TICKS);
    // Three turns of pieces, unwrapped, each with its turn added.
    let line: Vec<(i64, &Raw, i8)> = (-1i8..=1)
        .flat_map(|l| {
            pieces
                .iter()
                .map(move |p| (i64::from(p.0) + i64::from(l) * t, p, l))
        })
        .collect();
    let mut cuts: Vec<u32> = pieces
        .iter()
        .flat_map(|p| [arcs::sub(p.0, w), arcs::add(p.0, w)])
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    let m = cuts.len();
    let w = i64::from(w);
    (0..m)
        .map(|k| {
            let z = i64::from(cuts[k]);
            let len = if m == 1 {
                t
            } else {
                i64::from(arcs::sub(cuts[(k + 1) % m], cuts[k]))
            };
            let (from, to) = (z - w, z + len - 1 + w);
            let first = line.partition_point(|(s, ..)| *s <= from).saturating_sub(1);
            let mut targets = Vec::new();
            for (_, p, l) in line[first..].iter().take_while(|(s, ..)| *s <= to) {
                targets.extend(p.2.iter().map(|(i, pl)| (*i, pl + l)));
            }
            (cuts[k], arcs::add(cuts[k], (len - 1) as u32), targets)
        })
        .collect()
}

/// Of `results`, the distinct ones minimal under ⊆, smallest first; ties
/// keep the earlier one.
pub fn minimal<S: StateSet, A>(mut results: Vec<(S, A)>) -> Vec<(S, A)> {
    results.sort_by_key(|(s, _)| s.len());
    let mut kept: Vec<(S, A)> = Vec::new();
    for (s, a) in results {
        if !kept.iter().any(|(k, _)| k.is_subset(&s)) {
            kept.push((s, a));
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::geometry::random_polygon;
    use crate::part::Part;
    use crate::squeeze::mechanics::{period, Diameter};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn agrees_with_apply_on_random_parts() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut checked = 0;
        for n in [3, 5, 8, 20, 60] {
            for _ in 0..10 {
                let pts = random_polygon(n, 30.0, &mut rng);
                let Ok(part) = Part::new(pts, None, None, |m| crate::source::TaskError {
                    file: "test".into(),
                    line: 0,
                    column: 0,
                    message: m,
                }) else {
                    continue;
                };
                let d = Diameter::new(&part.hull, period(part.symmetry));
                let f = SqueezeFn::new(&d, 0.0, &crate::squeeze::mechanics::Contact::default());
                let ps = PointSqueeze::new(&f).expect("frictionless pieces tile");
                for _ in 0..50 {
                    let k = rng.random_range(1..6);
                    let pts: Vec<u32> = (0..k).map(|_| rng.random_range(0..arcs::TICKS)).collect();
                    let x = Arcs::new(pts.iter().map(|p| CircleArc::point(*p)).collect());
                    let points: Vec<u32> = x.arcs().iter().map(|a| a.start).collect();
                    let alpha = rng.random_range(0..arcs::TICKS);
                    let fast = ps.arcs(&ps.result::<gwn_planner::belief::Wide>(&points, alpha));
                    let slow = f.apply(&x, alpha).rotate(arcs::sub(0, alpha));
                    assert_eq!(fast, slow, "n {n} alpha {alpha} x {x:?}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn friction_has_no_point_table() {
        let sq = [
            crate::part::geometry::Vec2::new(0.0, 0.0),
            crate::part::geometry::Vec2::new(40.0, 0.0),
            crate::part::geometry::Vec2::new(40.0, 10.0),
            crate::part::geometry::Vec2::new(0.0, 10.0),
        ];
        let d = Diameter::new(&sq, std::f64::consts::PI);
        assert!(PointSqueeze::new(&SqueezeFn::new(
            &d,
            0.5,
            &crate::squeeze::mechanics::Contact::default()
        ))
        .is_none());
        assert!(PointSqueeze::new(&SqueezeFn::new(
            &d,
            0.0,
            &crate::squeeze::mechanics::Contact::default()
        ))
        .is_some());
    }

    #[test]
    fn minimal_keeps_an_antichain() {
        let r: Vec<(u64, u8)> = vec![(0b111, 0), (0b011, 1), (0b110, 2), (0b011, 3), (0b1000, 4)];
        let kept: Vec<u8> = minimal(r).into_iter().map(|(_, a)| a).collect();
        assert_eq!(kept, vec![4, 1, 2]);
    }
}
