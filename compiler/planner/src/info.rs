//! The paper's two questions of section 7, "how much information does a
//! move give me?" and "how many bits am I really getting from my
//! sensor?", answered at the initial belief and after each first action
//! (`gwn info`).
//!
//! A sensing's bits are the mutual information between its reading and
//! the state, `H(X) - Σ_d P(d) H(X | d)`; an action's are the entropy
//! before it minus the entropy it leaves (negative where it spreads the
//! state). Entropies are over the members of a belief, in bits.

use crate::chance::{Chance, Weighted};
use crate::game::{Describe, Expansion};
use serde::Serialize;

/// The `--json` report of `gwn info`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct Info {
    /// The entropy of the prior, in bits.
    pub entropy_bits: f64,
    /// Members of the initial belief.
    pub states: usize,
    /// Every sensor at the initial belief.
    pub sensors: Vec<SensorInfo>,
    /// Every action from the initial belief, with the sensors after it.
    pub actions: Vec<ActionInfo>,
    /// Where the domain can vary its sensor (squeeze tasks): the most bits
    /// a reading gives after one first action, by the sensor's bins and
    /// tolerance.
    pub sweep: Vec<SweepPoint>,
}

/// One setting of a sensor and the most bits it gives after a first
/// action.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SweepPoint {
    pub bins: u8,
    pub tolerance_mm: f64,
    pub bits: f64,
}

impl Info {
    /// The most bits any sensor gives after any first action.
    pub fn best_sensing_bits(&self) -> f64 {
        self.actions
            .iter()
            .flat_map(|a| a.sensors.iter().map(|s| s.bits))
            .fold(0.0, f64::max)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct SensorInfo {
    pub name: String,
    /// The expected bits its reading gives about the state.
    pub bits: f64,
    /// Each reading with its probability.
    pub readings: Vec<(String, f64)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ActionInfo {
    pub name: String,
    /// The entropy it leaves.
    pub entropy_bits: f64,
    /// The entropy before minus after.
    pub gained_bits: f64,
    /// Every sensor once the action is taken.
    pub sensors: Vec<SensorInfo>,
}

/// Bits a sensing with these weighted branches gives at `w`.
pub fn sensing_bits<B>(w: &Weighted<B>, branches: &[(u8, Weighted<B>)]) -> f64 {
    let m = w.mass();
    if m <= 0.0 {
        return 0.0;
    }
    let after: f64 = branches
        .iter()
        .map(|(_, b)| b.mass() / m * b.entropy_bits())
        .sum();
    (w.entropy_bits() - after).max(0.0)
}

fn sensors<D: Chance + Describe>(domain: &D, w: &Weighted<D::Belief>) -> Vec<SensorInfo> {
    let mut exp = Expansion::<D>::default();
    domain.expand(&w.support, &mut exp);
    let m = w.mass();
    let mut out = Vec::new();
    let mut branches = Vec::new();
    for (s, _) in &exp.sensings {
        branches.clear();
        domain.sense(w, s, &mut branches);
        out.push(SensorInfo {
            name: domain.sensor_label(s),
            bits: sensing_bits(w, &branches),
            readings: branches
                .iter()
                .map(|(b, bw)| {
                    let p = if m > 0.0 { bw.mass() / m } else { 0.0 };
                    (domain.reading_label(s, *b), p)
                })
                .collect(),
        });
    }
    out
}

/// The information at the initial belief and after each first action.
pub fn first_moves<D: Chance + Describe>(domain: &D) -> Info {
    let root = domain.prior();
    let h = root.entropy_bits();
    let mut exp = Expansion::<D>::default();
    domain.expand(&root.support, &mut exp);
    let actions = exp
        .actions
        .iter()
        .map(|(a, _)| {
            let after = domain.act(&root, a);
            let ha = after.entropy_bits();
            ActionInfo {
                name: domain.action_label(a),
                entropy_bits: ha,
                gained_bits: h - ha,
                sensors: sensors(domain, &after),
            }
        })
        .collect();
    Info {
        entropy_bits: h,
        states: root.weights.len(),
        sensors: sensors(domain, &root),
        actions,
        sweep: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perfect_bit_gives_one_bit_and_a_blind_one_none() {
        let w = Weighted {
            support: 3u64,
            weights: vec![0.5, 0.5],
        };
        let split = [
            (
                0,
                Weighted {
                    support: 1u64,
                    weights: vec![0.5],
                },
            ),
            (
                1,
                Weighted {
                    support: 2u64,
                    weights: vec![0.5],
                },
            ),
        ];
        assert!((sensing_bits(&w, &split) - 1.0).abs() < 1e-12);
        let blind = [
            (
                0,
                Weighted {
                    support: 3u64,
                    weights: vec![0.25, 0.25],
                },
            ),
            (
                1,
                Weighted {
                    support: 3u64,
                    weights: vec![0.25, 0.25],
                },
            ),
        ];
        assert!(sensing_bits(&w, &blind).abs() < 1e-12);
    }
}
