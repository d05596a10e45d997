//! Probabilities over a game's states (the paper's section 7): a prior
//! instead of a set of initial states, and nature's choices weighted.
//!
//! A [`Weighted`] belief is a support (the [`Game::Belief`] the worst-case
//! search plans over) with a weight on each member. Weights are not
//! normalised: a node's weights are the probability of the history that
//! reached it times each state's probability given that history, so a
//! node's mass is the probability of reaching it and the masses of a
//! sensing's branches add up to their parent's. Two histories that reach
//! the same support may weigh it differently; [`Weighted::key`] tells
//! them apart.

use crate::game::Game;

/// A belief with a weight on each member, in the domain's member order
/// (the order of [`crate::game::Describe::member_names`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Weighted<B> {
    pub support: B,
    pub weights: Vec<f64>,
}

impl<B> Weighted<B> {
    /// The probability of reaching this node.
    pub fn mass(&self) -> f64 {
        self.weights.iter().sum()
    }

    /// The entropy of the state given the node, in bits (0 for a node
    /// of no mass).
    pub fn entropy_bits(&self) -> f64 {
        entropy_bits(&self.weights)
    }
}

impl<B: Clone + Eq + std::hash::Hash> Weighted<B> {
    /// The support and the normalised weights, bit for bit: equal keys
    /// are equal distributions, so the search may share their subtrees.
    /// A node of no mass keys by its support alone.
    pub fn key(&self) -> Key<B> {
        let m = self.mass();
        let bits = if m > 0.0 {
            self.weights.iter().map(|w| (w / m).to_bits()).collect()
        } else {
            Vec::new()
        };
        Key {
            support: self.support.clone(),
            bits,
        }
    }
}

/// See [`Weighted::key`].
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Key<B> {
    support: B,
    bits: Vec<u64>,
}

/// `-Σ p log2 p` of the weights normalised.
pub fn entropy_bits(weights: &[f64]) -> f64 {
    let m: f64 = weights.iter().sum();
    if m <= 0.0 {
        return 0.0;
    }
    let h: f64 = weights
        .iter()
        .filter(|w| **w > 0.0)
        .map(|w| {
            let p = w / m;
            -p * p.log2()
        })
        .sum();
    h.max(0.0)
}

/// A game whose nature plays by known probabilities.
///
/// # Contract
/// The supports follow [`Game`]: `act(w, a).support` is the result the
/// game's expansion gives for `a` from `w.support`, and `sense` gives one
/// entry per branch of that expansion (of no mass where the task says a
/// reading may occur with probability 0), so that a certain plan found
/// with probabilities is also a winning strategy of the worst-case game.
/// `act` keeps the mass; `sense` splits it.
pub trait Chance: Game {
    /// The initial belief, weighted by the prior.
    fn prior(&self) -> Weighted<Self::Belief>;

    /// The weighted result of action `a`.
    fn act(&self, w: &Weighted<Self::Belief>, a: &Self::Action) -> Weighted<Self::Belief>;

    /// The weighted result of each reading of sensor `s` that the game's
    /// expansion lists from `w.support`, into `out`.
    fn sense(
        &self,
        w: &Weighted<Self::Belief>,
        s: &Self::Sensor,
        out: &mut Vec<(u8, Weighted<Self::Belief>)>,
    );

    /// The mass of the members of `w` that lie in goal `g`.
    fn goal_mass(&self, w: &Weighted<Self::Belief>, g: usize) -> f64;

    /// The number of goal sets.
    fn goal_count(&self) -> usize;

    /// A lower bound on the expected steps (given the node is reached) of
    /// every plan from `w` that reaches a goal on every run: never more
    /// than the least such. The expected search skips moves it shows
    /// cannot be best; 0 is always sound.
    fn steps_lower_bound(&self, _w: &Weighted<Self::Belief>) -> f64 {
        0.0
    }

    /// Where the task gave no probabilities, the default taken, in words
    /// (`gwn plan` prints them).
    fn defaults(&self) -> Vec<String> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entropy_of_fair_and_certain() {
        assert!((entropy_bits(&[0.25, 0.25]) - 1.0).abs() < 1e-15);
        assert_eq!(entropy_bits(&[0.0, 0.3]), 0.0);
        assert!((entropy_bits(&[1.0, 1.0, 1.0, 1.0]) - 2.0).abs() < 1e-15);
        assert_eq!(entropy_bits(&[]), 0.0);
    }

    #[test]
    fn keys_ignore_the_mass_but_not_the_shape() {
        let a = Weighted {
            support: 3u64,
            weights: vec![0.1, 0.3],
        };
        let b = Weighted {
            support: 3u64,
            weights: vec![0.2, 0.6],
        };
        let c = Weighted {
            support: 3u64,
            weights: vec![0.3, 0.1],
        };
        assert_eq!(a.key(), b.key());
        assert_ne!(a.key(), c.key());
    }
}
