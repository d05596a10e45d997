//! Belief sets over finitely many world states, as bitsets.
//!
//! A search node is the set of states consistent with what the robot knows.
//! [`StateSet`] is implemented by `u64` (the fast path for up to 64 states)
//! and by [`Wide`] (any number of states, one bit each).

use std::hash::Hash;

pub trait StateSet: Clone + Eq + Hash + std::fmt::Debug {
    /// The empty set over `n` states.
    fn empty(n: usize) -> Self;
    fn insert(&mut self, i: usize);
    fn contains(&self, i: usize) -> bool;
    fn union_with(&mut self, other: &Self);
    fn intersection(&self, other: &Self) -> Self;
    fn is_subset(&self, other: &Self) -> bool;
    fn is_empty(&self) -> bool;
    fn len(&self) -> usize;
    /// Calls `f` with each member, in increasing order.
    fn for_each(&self, f: impl FnMut(usize));
    /// The members folded into one word (bit `i % 64` for member `i`), so
    /// that `a ⊆ b` implies `a.fold() & !b.fold() == 0`.
    fn fold(&self) -> u64;

    fn members(&self) -> Vec<usize> {
        let mut v = Vec::with_capacity(self.len());
        self.for_each(|i| v.push(i));
        v
    }

    fn from_members(n: usize, members: impl IntoIterator<Item = usize>) -> Self {
        let mut s = Self::empty(n);
        for i in members {
            s.insert(i);
        }
        s
    }
}

/// States `0..64` in one machine word.
impl StateSet for u64 {
    fn empty(n: usize) -> Self {
        debug_assert!(n <= 64);
        0
    }
    fn insert(&mut self, i: usize) {
        *self |= 1 << i;
    }
    fn contains(&self, i: usize) -> bool {
        self >> i & 1 == 1
    }
    fn union_with(&mut self, other: &Self) {
        *self |= other;
    }
    fn intersection(&self, other: &Self) -> Self {
        self & other
    }
    fn is_subset(&self, other: &Self) -> bool {
        self & !other == 0
    }
    fn is_empty(&self) -> bool {
        *self == 0
    }
    fn len(&self) -> usize {
        self.count_ones() as usize
    }
    fn fold(&self) -> u64 {
        *self
    }
    fn for_each(&self, mut f: impl FnMut(usize)) {
        let mut w = *self;
        while w != 0 {
            f(w.trailing_zeros() as usize);
            w &= w - 1;
        }
    }
}

/// Any number of states, in `ceil(n / 64)` words.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub struct Wide(Box<[u64]>);

impl StateSet for Wide {
    fn empty(n: usize) -> Self {
        Wide(vec![0; n.div_ceil(64)].into_boxed_slice())
    }
    fn insert(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }
    fn contains(&self, i: usize) -> bool {
        self.0.get(i / 64).is_some_and(|w| w >> (i % 64) & 1 == 1)
    }
    fn union_with(&mut self, other: &Self) {
        for (a, b) in self.0.iter_mut().zip(other.0.iter()) {
            *a |= b;
        }
    }
    fn intersection(&self, other: &Self) -> Self {
        Wide(
            self.0
                .iter()
                .zip(other.0.iter())
                .map(|(a, b)| a & b)
                .collect(),
        )
    }
    fn is_subset(&self, other: &Self) -> bool {
        self.0.iter().zip(other.0.iter()).all(|(a, b)| a & !b == 0)
    }
    fn is_empty(&self) -> bool {
        self.0.iter().all(|w| *w == 0)
    }
    fn len(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }
    fn fold(&self) -> u64 {
        self.0.iter().fold(0, |acc, w| acc | w)
    }
    fn for_each(&self, mut f: impl FnMut(usize)) {
        for (k, w) in self.0.iter().enumerate() {
            w.for_each(|i| f(k * 64 + i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<S: StateSet>(n: usize) {
        let a = S::from_members(n, [0, 3, n - 1]);
        let b = S::from_members(n, [3, n - 1]);
        assert!(b.is_subset(&a) && !a.is_subset(&b));
        assert_eq!(a.len(), 3);
        assert_eq!(a.intersection(&b), b);
        assert_eq!(a.members(), vec![0, 3, n - 1]);
        let mut c = S::empty(n);
        assert!(c.is_empty());
        c.union_with(&b);
        assert_eq!(c, b);
        assert!(!c.contains(0) && c.contains(3));
        assert_eq!(b.fold() & !a.fold(), 0);
        assert_eq!(S::from_members(n, [n - 1]).fold(), 1 << ((n - 1) % 64));
    }

    #[test]
    fn word_and_wide_agree() {
        check::<u64>(64);
        check::<Wide>(64);
        check::<Wide>(1024);
        check::<Wide>(65);
    }
}
