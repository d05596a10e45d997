//! Generated finite tasks, for benchmarks and tests.
//!
//! [`task`] makes a random task. States are `s0..s{n-1}`; every state is initially possible and the goal is
//! `{s0}`. Each action moves every state to a random state no higher than it
//! (sometimes to two, to be nondeterministic), like a part sliding towards a
//! wall, so tasks are usually solvable. Each sensor is a noisy threshold: below
//! its threshold it reads `lo`, above the threshold plus a band it reads `hi`,
//! and inside the band either.

use crate::explicit::{FiniteAction, FiniteSensor, FiniteTask, Odds};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug)]
pub struct Shape {
    pub states: usize,
    pub actions: usize,
    pub sensors: usize,
    /// Chance that a state has two outcomes under an action.
    pub nondeterminism: f64,
    /// Width of each sensor's ambiguous band, as a fraction of the states.
    pub noise: f64,
}

pub fn task(shape: Shape, seed: u64) -> FiniteTask {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = shape.states;
    let actions = (0..shape.actions)
        .map(|a| FiniteAction {
            name: format!("a{a}"),
            effect: (0..n)
                .map(|x| {
                    let mut e = vec![rng.random_range(0..=x)];
                    if rng.random_bool(shape.nondeterminism) {
                        let y = rng.random_range(0..=x);
                        if y != e[0] {
                            e.push(y);
                        }
                    }
                    e.sort_unstable();
                    e
                })
                .collect(),
        })
        .collect();
    let sensors = (0..shape.sensors)
        .map(|s| {
            let band = ((n as f64 * shape.noise) as usize).min(n.saturating_sub(1));
            let t = rng.random_range(0..n.saturating_sub(band).max(1));
            FiniteSensor {
                name: format!("d{s}"),
                readings: vec!["lo".into(), "hi".into()],
                consistent: (0..n)
                    .map(|x| match x {
                        x if x < t => vec![0],
                        x if x < t + band => vec![0, 1],
                        _ => vec![1],
                    })
                    .collect(),
            }
        })
        .collect();
    FiniteTask {
        name: format!("random-{n}-{seed}"),
        states: (0..n).map(|i| format!("s{i}")).collect(),
        initial: (0..n).collect(),
        goals: vec![vec![0]],
        actions,
        sensors,
        odds: Odds::default(),
    }
}

/// Identification of one of `2^bits` states with one noiseless sensor per
/// bit and one goal per state: the optimal plan is a full binary tree of
/// sensings, so its table is mostly `Sense` nodes (the largest records).
pub fn identify(bits: u32) -> FiniteTask {
    let n = 1usize << bits;
    FiniteTask {
        name: format!("identify-{n}"),
        states: (0..n).map(|i| format!("s{i}")).collect(),
        initial: (0..n).collect(),
        goals: (0..n).map(|i| vec![i]).collect(),
        actions: Vec::new(),
        sensors: (0..bits)
            .map(|b| FiniteSensor {
                name: format!("bit{b}"),
                readings: vec!["0".into(), "1".into()],
                consistent: (0..n).map(|x| vec![x >> b & 1]).collect(),
            })
            .collect(),
        odds: Odds::default(),
    }
}
