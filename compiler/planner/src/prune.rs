//! Checks of [`SubsetPruning`]'s contract, for property tests of every game
//! that opts in (and, in part, for debug assertions in the search).

use crate::game::{Expansion, Game, SubsetPruning};

/// How a game broke the contract (beliefs as `{:?}` writes them).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ContractError {
    #[error("{z} is not a subset of {x}: not a pair to check")]
    NotAPair { z: String, x: String },
    #[error("{z} ⊆ {x} but its signature {sz:#x} is not within {sx:#x}")]
    Signature {
        z: String,
        x: String,
        sz: u64,
        sx: u64,
    },
    #[error("a game that prunes subsets offers a sensing")]
    Sensing,
    #[error("{x} is in a goal but its subset {z} is not")]
    Goal { z: String, x: String },
    #[error("not monotone: {action} takes {x} to {result}, and no action takes its subset {z} inside that")]
    NotMonotone {
        action: String,
        x: String,
        result: String,
        z: String,
    },
}

/// Whether `a ⊆ b` passes the signature filter: `sig(a) & !sig(b) == 0`
/// (true when the game does not prune).
pub fn filters<G: Game + ?Sized>(game: &G, a: &G::Belief, b: &G::Belief) -> bool {
    game.subset_pruning()
        .is_none_or(|p| p.signature(a) & !p.signature(b) == 0)
}

/// Checks the contract on one pair `z ⊆ x` (callers pick such pairs):
/// 1. the signature filter lets the pair through;
/// 2. neither belief has a sensing;
/// 3. goals are closed under subsets: if `x` is in a goal, so is `z`;
/// 4. monotone actions: for every action result `r` of `x`, `z` is won
///    already or some action result of `z` is a subset of `r`.
///
/// Returns what failed, or `Ok` if the game does not opt in.
pub fn check<G: Game>(game: &G, z: &G::Belief, x: &G::Belief) -> Result<(), ContractError> {
    let Some(p) = game.subset_pruning() else {
        return Ok(());
    };
    if !game.is_subset(z, x) {
        return Err(ContractError::NotAPair {
            z: format!("{z:?}"),
            x: format!("{x:?}"),
        });
    }
    check_pair(game, p, z, x)
}

fn check_pair<G: Game>(
    game: &G,
    p: &dyn SubsetPruning<G>,
    z: &G::Belief,
    x: &G::Belief,
) -> Result<(), ContractError> {
    let (sz, sx) = (p.signature(z), p.signature(x));
    if sz & !sx != 0 {
        return Err(ContractError::Signature {
            z: format!("{z:?}"),
            x: format!("{x:?}"),
            sz,
            sx,
        });
    }
    let (mut ez, mut ex) = (Expansion::<G>::default(), Expansion::<G>::default());
    game.expand(z, &mut ez);
    game.expand(x, &mut ex);
    if !ez.sensings.is_empty() || !ex.sensings.is_empty() {
        return Err(ContractError::Sensing);
    }
    let z_goal = game.goal(z).is_some();
    if game.goal(x).is_some() && !z_goal {
        return Err(ContractError::Goal {
            z: format!("{z:?}"),
            x: format!("{x:?}"),
        });
    }
    if z_goal {
        return Ok(());
    }
    for (a, r) in &ex.actions {
        if !ez.actions.iter().any(|(_, rz)| game.is_subset(rz, r)) {
            return Err(ContractError::NotMonotone {
                action: format!("{a:?}"),
                x: format!("{x:?}"),
                result: format!("{r:?}"),
                z: format!("{z:?}"),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::StateSet;

    /// States 0, 1, 2; the goal is {2}. Its one action takes a set of two or
    /// more states to {0} and a single state to {1}: not monotone.
    struct Broken;

    impl Game for Broken {
        type Belief = u64;
        type Action = u8;
        type Sensor = u8;
        fn initial(&self) -> u64 {
            0b011
        }
        fn goal(&self, b: &u64) -> Option<usize> {
            (*b == 0b100).then_some(0)
        }
        fn is_subset(&self, a: &u64, b: &u64) -> bool {
            a.is_subset(b)
        }
        fn expand(&self, b: &u64, out: &mut Expansion<Self>) {
            out.push_action(0, if b.len() >= 2 { 0b001 } else { 0b010 });
        }
        fn subset_pruning(&self) -> Option<&dyn SubsetPruning<Self>> {
            Some(self)
        }
    }

    impl SubsetPruning<Broken> for Broken {
        fn signature(&self, b: &u64) -> u64 {
            *b
        }
    }

    #[test]
    fn a_game_that_breaks_the_contract_is_caught() {
        let e = check(&Broken, &0b001, &0b011).unwrap_err();
        assert!(matches!(e, ContractError::NotMonotone { .. }), "{e}");
        assert!(e.to_string().contains("not monotone"), "{e}");
        // A pair that is not a subset is refused as input.
        assert!(check(&Broken, &0b100, &0b011).is_err());
    }
}
