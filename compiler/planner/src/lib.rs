//! The planner core of gwn: beliefs as bitsets, the interface a task domain
//! implements, the AND/OR game search for the strategy with the fewest
//! worst-case steps, and the encoder of that strategy as a `gwn_runtime`
//! decision table. It knows no domain and no physics.
//!
//! Modules: [`belief`] (bitset beliefs), [`game`] (the traits a domain
//! implements: [`Game`], [`Encode`], [`Describe`], the opt-in
//! [`SubsetPruning`]), [`search`] (the planner), [`failure`] (why nature
//! wins), [`prune`] (checks of the subset-pruning contract), [`encode`]
//! (strategy to table), [`compile`] (search, encode and summarise).

pub mod belief;
pub mod chance;
pub mod compile;
pub mod encode;
pub mod failure;
pub mod game;
pub mod info;
pub mod limits;
pub mod objective;
pub mod options;
pub mod prune;
pub mod search;
pub mod stochastic;
pub mod strategy;

pub use chance::{Chance, Weighted};
pub use game::{Confusing, Describe, Domain, Encode, Expansion, Game, SubsetPruning};
