//! Sets of orientations: finite unions of closed arcs on a circle.
//!
//! Angles are integer ticks, [`TICKS`] to one period of the circle (the
//! period is π divided by the part's symmetry, see [`super::mechanics`]), so
//! arithmetic wraps exactly and equal sets hash equal. Computed angles are
//! rounded to the nearest tick (with one period of π, a tick is 0.19 µrad);
//! arcs closer than [`MERGE`] ticks are merged, and containment allows
//! [`SLACK`] ticks. A singleton orientation is an arc of length 0.

pub const BITS: u32 = 24;
pub const TICKS: u32 = 1 << BITS;
pub const MASK: u32 = TICKS - 1;
/// Arcs separated by at most this many ticks merge into one.
pub const MERGE: u32 = 2;
/// Containment tolerance, in ticks.
pub const SLACK: u32 = 4;

/// `a + b` on the circle.
pub fn add(a: u32, b: u32) -> u32 {
    a.wrapping_add(b) & MASK
}

/// `a - b` on the circle, in `0..TICKS`.
pub fn sub(a: u32, b: u32) -> u32 {
    a.wrapping_sub(b) & MASK
}

/// The closed arc from `start` over `len` ticks, counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CircleArc {
    pub start: u32,
    pub len: u32,
}

impl CircleArc {
    pub const FULL: CircleArc = CircleArc {
        start: 0,
        len: MASK,
    };

    pub fn point(at: u32) -> CircleArc {
        CircleArc {
            start: at & MASK,
            len: 0,
        }
    }

    pub fn end(self) -> u32 {
        add(self.start, self.len)
    }

    pub fn is_full(self) -> bool {
        self.len >= MASK
    }

    /// Whether `x` lies in the arc widened by `slack` ticks on each side.
    pub fn contains(self, x: u32, slack: u32) -> bool {
        self.is_full() || sub(x, sub(self.start, slack)) <= self.len.saturating_add(2 * slack)
    }

    /// Whether `other` lies inside this arc widened by `slack`.
    pub fn covers(self, other: CircleArc, slack: u32) -> bool {
        if self.is_full() {
            return true;
        }
        let lo = sub(self.start, slack);
        let span = self.len.saturating_add(2 * slack);
        !other.is_full() && sub(other.start, lo) <= span && sub(other.start, lo) + other.len <= span
    }

    /// The intersection with `other`: up to two arcs.
    pub fn intersect(self, other: CircleArc) -> [Option<CircleArc>; 2] {
        if self.is_full() {
            return [Some(other), None];
        }
        if other.is_full() {
            return [Some(self), None];
        }
        // Work in self's frame: self = [0, a]; other = [s, s + b].
        let (a, b) = (self.len as u64, other.len as u64);
        let s = sub(other.start, self.start) as u64;
        let t = TICKS as u64;
        let mut out = [None, None];
        let mut k = 0;
        // other as [s, s+b] and, wrapped, [s - t, s + b - t].
        for (lo, hi) in [
            (s as i64, (s + b) as i64),
            (s as i64 - t as i64, (s + b) as i64 - t as i64),
        ] {
            let (l, h) = (lo.max(0), hi.min(a as i64));
            if l <= h {
                out[k] = Some(CircleArc {
                    start: add(self.start, l as u32),
                    len: (h - l) as u32,
                });
                k += 1;
            }
        }
        out
    }
}

/// Positions in `starts` (the sorted starts of disjoint arcs round the
/// circle) of the arcs that may meet `phi`: the one holding `phi.start`
/// (the last to start at or before it, round the circle) and those
/// starting inside `phi`. Appended to `out`, in no particular order.
pub fn meeting(starts: &[u32], phi: CircleArc, out: &mut Vec<usize>) {
    let n = starts.len();
    if phi.is_full() || n <= 4 {
        out.extend(0..n);
        return;
    }
    let i = starts.partition_point(|s| *s <= phi.start);
    out.push(if i == 0 { n - 1 } else { i - 1 });
    let end = u64::from(phi.start) + u64::from(phi.len);
    if end < u64::from(TICKS) {
        let j = starts.partition_point(|s| u64::from(*s) <= end);
        out.extend(i..j.max(i));
    } else {
        let j = starts.partition_point(|s| u64::from(*s) <= end - u64::from(TICKS));
        out.extend(i..n);
        out.extend(0..j);
    }
}

/// A canonical union of arcs: sorted by start, disjoint, gaps above
/// [`MERGE`]; the full circle is the single arc [`CircleArc::FULL`].
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Arcs(Vec<CircleArc>);

impl Arcs {
    pub fn full() -> Arcs {
        Arcs(vec![CircleArc::FULL])
    }

    pub fn arcs(&self) -> &[CircleArc] {
        &self.0
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// A single orientation (within [`SLACK`]).
    pub fn as_point(&self) -> Option<u32> {
        match self.0.as_slice() {
            [a] if a.len <= SLACK => Some(add(a.start, a.len / 2)),
            _ => None,
        }
    }

    /// Normalises any collection of arcs.
    pub fn new(mut arcs: Vec<CircleArc>) -> Arcs {
        if arcs.iter().any(|a| a.is_full()) {
            return Arcs::full();
        }
        arcs.sort_unstable();
        // Merge on the unrolled line, ends as u64 beyond TICKS when wrapping.
        let mut merged: Vec<(u64, u64)> = Vec::with_capacity(arcs.len());
        for a in arcs {
            let (s, e) = (a.start as u64, a.start as u64 + a.len as u64);
            match merged.last_mut() {
                Some((_, le)) if s <= *le + MERGE as u64 => *le = (*le).max(e),
                _ => merged.push((s, e)),
            }
        }
        // Only the last arc can wrap past TICKS; it absorbs the first ones
        // it reaches.
        let t = TICKS as u64;
        while merged.len() > 1 {
            let (fs, fe) = merged[0];
            let last = merged.len() - 1;
            if merged[last].1 + MERGE as u64 >= fs + t {
                merged[last].1 = merged[last].1.max(fe + t);
                merged.remove(0);
            } else {
                break;
            }
        }
        if let [(s, e)] = merged.as_slice() {
            if e - s + MERGE as u64 >= t - 1 {
                return Arcs::full();
            }
        }
        let mut out: Vec<CircleArc> = merged
            .into_iter()
            .map(|(s, e)| CircleArc {
                start: (s % t) as u32,
                len: (e - s).min(t - 1) as u32,
            })
            .collect();
        out.sort_unstable();
        Arcs(out)
    }

    /// The set turned by `r` ticks.
    pub fn rotate(&self, r: u32) -> Arcs {
        if self.0.first().is_some_and(|a| a.is_full()) {
            return self.clone();
        }
        let mut v: Vec<CircleArc> = self
            .0
            .iter()
            .map(|a| CircleArc {
                start: add(a.start, r),
                len: a.len,
            })
            .collect();
        v.sort_unstable();
        Arcs(v)
    }

    /// The set reflected, `x -> c - x`.
    pub fn reflect(&self, c: u32) -> Arcs {
        if self.0.first().is_some_and(|a| a.is_full()) {
            return self.clone();
        }
        let mut v: Vec<CircleArc> = self
            .0
            .iter()
            .map(|a| CircleArc {
                start: sub(c, a.end()),
                len: a.len,
            })
            .collect();
        v.sort_unstable();
        Arcs(v)
    }

    pub fn intersect(&self, other: &Arcs) -> Arcs {
        let mut v = Vec::new();
        for a in &self.0 {
            for b in &other.0 {
                v.extend(a.intersect(*b).into_iter().flatten());
            }
        }
        Arcs::new(v)
    }

    /// Whether every arc of `self` lies within an arc of `other` (with slack).
    pub fn is_subset(&self, other: &Arcs) -> bool {
        self.0.iter().all(|a| other.covers(*a))
    }

    /// Whether one of the arcs covers `a` (within [`SLACK`]).
    fn covers(&self, a: CircleArc) -> bool {
        self.0.iter().any(|b| b.covers(a, SLACK))
    }

    /// Whether some rotation of `self` is a subset of `other`.
    pub fn is_subset_up_to_rotation(&self, other: &Arcs) -> bool {
        let Some(a0) = self.0.first() else {
            return true;
        };
        // A feasible rotation exists iff one aligning a start or an end does.
        other.0.iter().any(|b| {
            [sub(b.start, a0.start), sub(b.end(), a0.end())]
                .into_iter()
                .any(|r| self.rotated_is_subset(r, other))
        })
    }

    fn rotated_is_subset(&self, r: u32, other: &Arcs) -> bool {
        if self.0.first().is_some_and(|a| a.is_full()) {
            return other.0.first().is_some_and(|a| a.is_full());
        }
        self.0.iter().all(|a| {
            other.covers(CircleArc {
                start: add(a.start, r),
                len: a.len,
            })
        })
    }

    /// The rotation `r` that makes `self.rotate(r)` canonical (lexicographic
    /// least sequence of arc lengths and gaps); ties go to the least
    /// `tie(r)`.
    pub fn canonical_rotation(&self, tie: impl Fn(u32) -> u32) -> u32 {
        let n = self.0.len();
        if n == 0 || self.0[0].is_full() {
            return tie_min(&[0], &tie);
        }
        let key = |i: usize| {
            (0..n).flat_map(move |k| {
                let a = self.0[(i + k) % n];
                let b = self.0[(i + k + 1) % n];
                [a.len, sub(b.start, a.end())]
            })
        };
        let mut best: Vec<usize> = vec![0];
        for i in 1..n {
            match key(i).cmp(key(best[0])) {
                std::cmp::Ordering::Less => best = vec![i],
                std::cmp::Ordering::Equal => best.push(i),
                std::cmp::Ordering::Greater => {}
            }
        }
        let rotations: Vec<u32> = best.iter().map(|i| sub(0, self.0[*i].start)).collect();
        tie_min(&rotations, &tie)
    }

    /// Widens every arc longer than [`SLACK`] outwards to multiples of
    /// `grid` ticks; points stay exact.
    pub fn coarsen(&self, grid: u32) -> Arcs {
        if grid <= 1 {
            return self.clone();
        }
        let g = grid as u64;
        let v = self
            .0
            .iter()
            .map(|a| {
                if a.len <= SLACK || a.is_full() {
                    return *a;
                }
                let s = a.start as u64 / g * g;
                let e = (a.start as u64 + a.len as u64).div_ceil(g) * g;
                let len = (e - s).min(MASK as u64) as u32;
                CircleArc {
                    start: s as u32 & MASK,
                    len,
                }
            })
            .collect();
        Arcs::new(v)
    }

    /// Total length in ticks.
    pub fn measure(&self) -> u64 {
        self.0.iter().map(|a| a.len as u64).sum()
    }
}

fn tie_min(rotations: &[u32], tie: &impl Fn(u32) -> u32) -> u32 {
    rotations
        .iter()
        .copied()
        .min_by_key(|r| (tie(*r), *r))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(s: u32, l: u32) -> CircleArc {
        CircleArc { start: s, len: l }
    }

    #[test]
    fn normalise_merges_and_wraps() {
        let a = Arcs::new(vec![arc(10, 5), arc(14, 10), arc(TICKS - 3, 5)]);
        assert_eq!(a.arcs(), &[arc(10, 14), arc(TICKS - 3, 5)]);
        let b = Arcs::new(vec![arc(TICKS - 3, 5), arc(2, 3)]);
        assert_eq!(b.arcs(), &[arc(TICKS - 3, 8)]);
        assert_eq!(
            Arcs::new(vec![arc(0, TICKS / 2), arc(TICKS / 2, TICKS / 2)]),
            Arcs::full()
        );
    }

    #[test]
    fn intersections_on_the_circle() {
        let wrap = arc(TICKS - 10, 20);
        assert_eq!(wrap.intersect(arc(0, 5)), [Some(arc(0, 5)), None]);
        let two = arc(0, TICKS - 20).intersect(arc(TICKS - 30, 40));
        assert_eq!(two.iter().flatten().count(), 2);
        assert_eq!(arc(5, 0).intersect(arc(5, 0)), [Some(arc(5, 0)), None]);
        assert_eq!(arc(5, 3).intersect(arc(9, 3)), [None, None]);
    }

    #[test]
    fn canonical_rotation_is_rotation_invariant() {
        let a = Arcs::new(vec![arc(100, 0), arc(5000, 30), arc(900_000, 0)]);
        let r = a.canonical_rotation(|_| 0);
        for turn in [1, 77, TICKS / 3, TICKS - 1] {
            let b = a.rotate(turn);
            assert_eq!(b.rotate(b.canonical_rotation(|_| 0)), a.rotate(r));
        }
        assert!(a.rotate(12345).is_subset_up_to_rotation(&a));
        let smaller = Arcs::new(vec![arc(100, 0), arc(5010, 5)]);
        assert!(smaller.rotate(999).is_subset_up_to_rotation(&a));
        assert!(!a.is_subset_up_to_rotation(&smaller));
    }
}
