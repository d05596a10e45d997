//! Squeeze plans with sensing where the exact search is out of reach: a
//! bounded AND/OR construction on the game's moves.
//!
//! From a set of orientations, with the jaws closed at a known angle, it
//! weighs
//! - the sensorless finish by the interval method ([`super::sensorless`],
//!   on arcs with friction);
//! - each sensing, every branch of which it then solves the same way;
//! - the [`BEAM`] squeezes whose results promise most, scored by their own
//!   sensorless finish and by a sensing right after them with sensorless
//!   finishes of its branches.
//!
//! A move is followed further only when its estimate beats the best value
//! found so far, a memo shares equal sets, and at most [`EXPANSIONS`] sets
//! are expanded (then only sensorless finishes are weighed). Without
//! friction the moves are [`Game::expand`]'s; with friction, whose classes
//! are too many on large parts, they are the squeezes the interval method
//! would make and those that keep a set on its level
//! ([`SqueezeDomain::bounded_moves`]), each result the squeeze function's
//! own. The plan is held to the model by `gwn verify`; it is not proven
//! shortest: squeezes outside the beam are never tried.

use super::domain::{Belief, Squeeze, SqueezeDomain};
use gwn_planner::search::{Choice, PlanNode, Stats, Strategy};
use gwn_planner::{Expansion, Game};
use rustc_hash::FxHashMap;

/// Squeezes solved in turn from each set.
pub const BEAM: usize = 3;
/// Sets expanded at most.
pub const EXPANSIONS: usize = 4_000;

#[derive(Clone)]
enum Move {
    Done,
    /// The sensorless finish.
    Finish,
    Act(Squeeze, Belief),
    Sense(u8, Vec<(u8, Belief)>),
}

struct Solver<'d, 't> {
    d: &'d SqueezeDomain<'t>,
    solved: FxHashMap<Belief, (u32, Move)>,
    /// Sets being solved (a squeeze may lead back to one).
    open: rustc_hash::FxHashSet<Belief>,
    expansions: usize,
}

impl Solver<'_, '_> {
    /// Steps of a sensorless finish, or of a sensing followed by sensorless
    /// finishes: what a squeeze's result promises.
    fn score(&self, r: &Belief) -> u32 {
        let alone = self.d.sensorless_steps(r).unwrap_or(u32::MAX / 2);
        let mut exp = Expansion::default();
        self.d.sensings_of(r, &mut exp);
        let sensed = exp
            .sensings
            .iter()
            .map(|(_, range)| self.sensed(&exp.branches[range.clone()]))
            .min()
            .unwrap_or(u32::MAX / 2);
        alone.min(sensed)
    }

    /// The fewest steps found from `b` (a set of minima, so a sensorless
    /// finish always exists), its move kept in `solved`. A sensing or a
    /// squeeze is followed further only when its estimate beats the best
    /// found so far, which keeps sets where sensing cannot help cheap.
    fn solve(&mut self, b: &Belief) -> Option<u32> {
        if let Some((v, _)) = self.solved.get(b) {
            return Some(*v);
        }
        if self.d.goal(b).is_some() {
            self.solved.insert(b.clone(), (0, Move::Done));
            return Some(0);
        }
        let mut best = (self.d.sensorless_steps(b)?, Move::Finish);
        if self.expansions < EXPANSIONS && self.open.insert(b.clone()) {
            self.expansions += 1;
            let mut exp = Expansion::default();
            self.d.bounded_moves(b, BEAM, &mut exp);
            for (sensor, range) in &exp.sensings {
                let branches = &exp.branches[range.clone()];
                if branches.is_empty() || branches.iter().any(|(_, x)| x == b) {
                    continue;
                }
                if self.sensed(branches) >= best.0 {
                    continue;
                }
                let mut worst = 0;
                for (_, x) in branches {
                    worst = worst.max(self.solve(x)?);
                }
                if worst + 1 < best.0 {
                    best = (worst + 1, Move::Sense(*sensor, branches.to_vec()));
                }
            }
            let mut squeezes: Vec<(u32, Squeeze, Belief)> = exp
                .actions
                .iter()
                .filter(|(_, r)| r != b)
                .map(|(a, r)| (self.score(r), *a, r.clone()))
                .collect();
            squeezes.sort_by_key(|(s, ..)| *s);
            for (score, a, r) in squeezes.into_iter().take(BEAM) {
                if score + 1 >= best.0 {
                    break;
                }
                let v = self.solve(&r)?;
                if v + 1 < best.0 {
                    best = (v + 1, Move::Act(a, r));
                }
            }
            self.open.remove(b);
        }
        self.solved.insert(b.clone(), best.clone());
        Some(best.0)
    }

    /// A sensing's estimate: one step, then the branches' sensorless
    /// finishes.
    fn sensed(&self, branches: &[(u8, Belief)]) -> u32 {
        branches
            .iter()
            .map(|(_, x)| self.d.sensorless_steps(x).unwrap_or(u32::MAX / 2))
            .max()
            .map_or(u32::MAX / 2, |w| w.saturating_add(1))
    }
}

/// A plan for `d` (with sensing), never longer than the sensorless one;
/// `None` where the interval method does not apply.
pub fn plan<'t>(d: &SqueezeDomain<'t>) -> Option<(Strategy<SqueezeDomain<'t>>, Stats)> {
    let mut s = Solver {
        d,
        solved: FxHashMap::default(),
        open: Default::default(),
        expansions: 0,
    };
    // The whole circle: one squeeze to the minima, then the sets.
    let root = d.initial();
    let (first, minima) = d.first_squeeze()?;
    let v = s.solve(&minima)?;
    // The strategy's nodes, then sorted by steps to go.
    let mut nodes: Vec<PlanNode<SqueezeDomain<'t>>> = vec![PlanNode {
        belief: root,
        steps_to_go: v + 1,
        choice: Choice::Act {
            action: first,
            next: 1,
        },
    }];
    let mut index: FxHashMap<Belief, usize> = FxHashMap::default();
    let mut stack = vec![minima];
    index.insert(stack[0].clone(), 1);
    nodes.push(placeholder(&stack[0], v));
    while let Some(b) = stack.pop() {
        let at = index[&b];
        let (value, m) = s.solved.get(&b)?.clone();
        let mut child = |x: &Belief, stack: &mut Vec<Belief>, nodes: &mut Vec<PlanNode<_>>| {
            *index.entry(x.clone()).or_insert_with(|| {
                stack.push(x.clone());
                nodes.push(placeholder(x, 0));
                nodes.len() - 1
            })
        };
        nodes[at].steps_to_go = value;
        nodes[at].choice = match m {
            Move::Done => Choice::Done { goal: 0 },
            Move::Act(a, r) => Choice::Act {
                action: a,
                next: child(&r, &mut stack, &mut nodes),
            },
            Move::Sense(sensor, branches) => Choice::Sense {
                sensor,
                branches: branches
                    .iter()
                    .map(|(k, x)| (*k, child(x, &mut stack, &mut nodes)))
                    .collect(),
            },
            Move::Finish => {
                // A chain of fresh nodes: the sensorless finish from here.
                let chain = d.sensorless_chain(&b)?;
                let mut here = at;
                for (k, (a, x)) in chain.into_iter().enumerate() {
                    nodes.push(placeholder(&x, value - 1 - k as u32));
                    let next = nodes.len() - 1;
                    nodes[here].choice = Choice::Act { action: a, next };
                    here = next;
                }
                nodes[here].choice = Choice::Done { goal: 0 };
                continue;
            }
        };
    }
    let stats = Stats {
        belief_nodes: s.solved.len(),
        expansions: s.expansions,
        goal_nodes: nodes
            .iter()
            .filter(|n| matches!(n.choice, Choice::Done { .. }))
            .count(),
        ..Stats::default()
    };
    Some((Strategy::from_unordered(nodes), stats))
}

fn placeholder<'t>(b: &Belief, steps: u32) -> PlanNode<SqueezeDomain<'t>> {
    PlanNode {
        belief: b.clone(),
        steps_to_go: steps,
        choice: Choice::Done { goal: 0 },
    }
}
