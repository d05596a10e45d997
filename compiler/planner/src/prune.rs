//! Checks of [`SubsetPruning`]'s contract, for property tests of every game
//! that opts in (and, in part, for debug assertions in the search).

use crate::game::{Expansion, Game, SubsetPruning};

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
pub fn check<G: Game>(game: &G, z: &G::Belief, x: &G::Belief) -> Result<(), String> {
    let Some(p) = game.subset_pruning() else {
        return Ok(());
    };
    if !game.is_subset(z, x) {
        return Err(format!(
            "{z:?} is not a subset of {x:?}: not a pair to check"
        ));
    }
    check_pair(game, p, z, x)
}

fn check_pair<G: Game>(
    game: &G,
    p: &dyn SubsetPruning<G>,
    z: &G::Belief,
    x: &G::Belief,
) -> Result<(), String> {
    let (sz, sx) = (p.signature(z), p.signature(x));
    if sz & !sx != 0 {
        return Err(format!(
            "{z:?} ⊆ {x:?} but its signature {sz:#x} is not within {sx:#x}"
        ));
    }
    let (mut ez, mut ex) = (Expansion::<G>::default(), Expansion::<G>::default());
    game.expand(z, &mut ez);
    game.expand(x, &mut ex);
    if !ez.sensings.is_empty() || !ex.sensings.is_empty() {
        return Err("a game that prunes subsets offers a sensing".into());
    }
    let z_goal = game.goal(z).is_some();
    if game.goal(x).is_some() && !z_goal {
        return Err(format!("{x:?} is in a goal but its subset {z:?} is not"));
    }
    if z_goal {
        return Ok(());
    }
    for (a, r) in &ex.actions {
        if !ez.actions.iter().any(|(_, rz)| game.is_subset(rz, r)) {
            return Err(format!(
                "not monotone: {a:?} takes {x:?} to {r:?}, and no action takes its subset {z:?} inside that"
            ));
        }
    }
    Ok(())
}
