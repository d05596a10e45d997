//! The AND/OR search for the strategy with the fewest worst-case steps.
//!
//! # Algorithm
//! 1. **Forward exploration.** Breadth-first from the initial belief, each
//!    distinct belief interned once in a hash set (section 3 of the paper).
//!    Nodes inside a goal are leaves. From every other node the domain
//!    proposes actions (OR arcs) and sensings (AND hyperarcs, one branch per
//!    reading nature may give). Section 6 pruning happens here:
//!    - an action whose result equals the node, or is a superset of another
//!      action's result, is dropped (`a(u,X) ⊆ a(v,X)` means `v` is
//!      dominated; of equal results the first is kept);
//!    - a sensing with a branch equal to the node is dropped: nature can
//!      always give that reading, so it never helps in the worst case.
//!    - in a domain that allows it ([`Game::subset_pruning`]: no
//!      sensings, monotone actions), an action result is dropped when a
//!      subset of it is already interned; 64-bit signatures filter the
//!      candidates before [`Game::is_subset`] is asked.
//! 2. **Backward induction** (unit-cost retrograde analysis, LaValle's
//!    nondeterministic Dijkstra, ch. 10). Goal nodes cost 0. A queue pops
//!    nodes in non-decreasing cost; popping a node of cost `k` settles every
//!    unsettled parent action at `k + 1`, and decrements the count of
//!    unsettled children of every parent sensing, settling its node at `k + 1`
//!    when the count reaches zero. Each arc is touched once.
//! 3. **Extraction.** From the root, follow each node's settling move.
//!
//! With [`Options::bound`] the exploration keeps only moves whose results
//! may lie on a strategy within the bound: a result at depth `d` whose
//! [`Game::lower_bound`] exceeds `bound - d` is dropped. Every node of such
//! a strategy has `d + V(X) <= bound` and the lower bound never exceeds
//! `V(X)`, so the best strategy within the bound is still found.
//!
//! # Why it is optimal
//! Let `V(X)` be the least worst-case number of steps from `X` (∞ if
//! nature can prevent every goal). `V` is the least fixed point of
//! `V(X) = 0` if `X` is in a goal, else `1 + min(min_a V(a(X)),
//! min_s max_d V(s⁻¹(d) ∩ X))`. By induction on `k`, the queue settles
//! exactly the nodes with `V = k` before any with `V > k`: a node settles at
//! `k + 1` only when one of its moves has every child settled at `≤ k`, and
//! every node with `V = k + 1` has such a move. Cycles in the task graph
//! never settle anything by themselves, so the strategy is acyclic, and
//! unsettled nodes are exactly those without a winning strategy. Pruning
//! keeps `V`: beliefs are monotone (a strategy from `Y` also wins from any
//! `X ⊆ Y`), so a dominated action's result costs at least as much, and a
//! sensing with a branch equal to `X` costs `≥ 1 + V(X)`. Dropping a
//! result `R` of a node at depth `d` because some `Z ⊆ R` was interned keeps
//! the root's value, though not necessarily that of the node: without
//! sensings a strategy is a path, `Z` lies at depth `≤ d + 1` and, by
//! monotony, wins in `V(Z) ≤ V(R)` steps, so the path through `Z` is never
//! longer than the one through `R`.

use crate::game::{Confusing, Expansion, Game};
pub use crate::options::Options;
pub use crate::strategy::{Choice, PlanNode, Strategy};
use indexmap::IndexSet;
use rustc_hash::FxBuildHasher;
use std::ops::Range;

pub const UNSOLVED: u32 = u32::MAX;
const NO_MOVE: u32 = u32::MAX;

/// The search's counts; `gwn plan --json` writes them in its summary, so
/// their names are a contract.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// Distinct beliefs reached.
    pub belief_nodes: usize,
    /// Beliefs whose moves were generated (non-goal nodes).
    pub expansions: usize,
    pub goal_nodes: usize,
    pub action_arcs: usize,
    pub sensing_arcs: usize,
    pub pruned_actions: usize,
    pub skipped_sensings: usize,
    /// Action results dropped because a subset of them was already reached
    /// (see [`Game::subset_pruning`]).
    #[serde(rename = "subsumed_actions")]
    pub subsumed: usize,
    /// Action results the domain pruned as confusing, by kind.
    pub confusing: Confusing,
    /// Moves dropped because no strategy within [`Options::bound`] can use
    /// them.
    #[serde(skip)]
    pub beyond_bound: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    #[error("search stopped after {nodes} belief nodes (limit {limit}); raise --max-nodes or simplify the task")]
    TooLarge { nodes: usize, limit: usize },
    /// A time or memory limit of [`Options`] was reached.
    #[error("{what}")]
    Limit { what: String },
}

impl From<crate::limits::Reached> for SearchError {
    fn from(r: crate::limits::Reached) -> Self {
        SearchError::Limit { what: r.0 }
    }
}

enum Move<D: Game> {
    Act {
        action: D::Action,
        child: u32,
    },
    Sense {
        sensor: D::Sensor,
        branches: Range<u32>,
    },
}

/// The explored AND/OR graph with every node's optimal value.
pub struct Solution<D: Game> {
    nodes: IndexSet<D::Belief, FxBuildHasher>,
    goal: Vec<Option<usize>>,
    /// When the domain prunes supersets: each node's signature and index,
    /// by the signature's lowest bit.
    signatures: Vec<Vec<(u64, u32)>>,
    move_ranges: Vec<Range<u32>>,
    moves: Vec<Move<D>>,
    branches: Vec<(u8, u32)>,
    cost: Vec<u32>,
    best: Vec<u32>,
    pub stats: Stats,
}

/// Solves the game from the domain's initial belief.
pub fn solve<D: Game>(domain: &D, options: &Options) -> Result<Solution<D>, SearchError> {
    solve_with_progress(domain, options, |_| {})
}

/// As [`solve`], calling `progress` every 1,024 expansions (the caller
/// decides how often to show it), and checking the time and memory limits
/// as often.
pub fn solve_with_progress<D: Game>(
    domain: &D,
    options: &Options,
    mut progress: impl FnMut(&Stats),
) -> Result<Solution<D>, SearchError> {
    let mut s = Solution {
        nodes: IndexSet::with_hasher(FxBuildHasher),
        goal: Vec::new(),
        signatures: vec![Vec::new(); 64],
        move_ranges: Vec::new(),
        moves: Vec::new(),
        branches: Vec::new(),
        cost: Vec::new(),
        best: Vec::new(),
        stats: Stats::default(),
    };
    s.explore(domain, options, &mut progress)?;
    s.induct();
    s.prefer_ranked(domain);
    Ok(s)
}

impl<D: Game> Solution<D> {
    /// Layer by layer: after expanding every node within depth `L`, the
    /// values are exact for strategies of at most `L + 1` steps, so the
    /// search stops as soon as the root's value is that small.
    fn explore(
        &mut self,
        domain: &D,
        options: &Options,
        progress: &mut impl FnMut(&Stats),
    ) -> Result<(), SearchError> {
        let mut exp = Expansion::<D>::default();
        let mut keep = Vec::new();
        let root = domain.initial();
        self.goal.push(domain.goal(&root));
        if let Some(s) = domain.subset_pruning().map(|p| p.signature(&root)) {
            self.signatures[s.trailing_zeros() as usize % 64].push((s, 0));
        }
        self.nodes.insert(root);
        let (mut head, mut layer_end, mut depth) = (0, 1, 0u32);
        let mut limiter = crate::limits::Limiter::new(options.time_limit, options.memory_limit);
        loop {
            while head < layer_end {
                if self.nodes.len() > options.max_nodes {
                    return Err(SearchError::TooLarge {
                        nodes: self.nodes.len(),
                        limit: options.max_nodes,
                    });
                }
                let start = self.moves.len() as u32;
                if self.goal[head].is_none() {
                    self.stats.expansions += 1;
                    if self.stats.expansions.is_multiple_of(1024) {
                        self.stats.belief_nodes = self.nodes.len();
                        progress(&self.stats);
                    }
                    limiter.check(self.nodes.len())?;
                    let belief = self.nodes[head].clone();
                    exp.clear();
                    domain.expand(&belief, &mut exp);
                    self.stats.confusing += &exp.confusing;
                    let room = options.bound.map(|b| b.saturating_sub(depth + 1));
                    self.add_moves(domain, &belief, &mut exp, &mut keep, room, &mut limiter)?;
                }
                self.move_ranges.push(start..self.moves.len() as u32);
                head += 1;
            }
            self.induct();
            if self.cost[0] <= depth + 1 || head == self.nodes.len() {
                break;
            }
            layer_end = self.nodes.len();
            depth += 1;
        }
        self.stats.belief_nodes = self.nodes.len();
        self.stats.goal_nodes = self.goal.iter().filter(|g| g.is_some()).count();
        Ok(())
    }

    /// The node's index, adding it (and its goal test) if new.
    fn intern(&mut self, domain: &D, b: D::Belief) -> u32 {
        let (i, new) = self.nodes.insert_full(b);
        if new {
            self.goal.push(domain.goal(&self.nodes[i]));
            if let Some(s) = domain.subset_pruning().map(|p| p.signature(&self.nodes[i])) {
                self.signatures[s.trailing_zeros() as usize % 64].push((s, i as u32));
            }
        }
        i as u32
    }

    fn add_moves(
        &mut self,
        domain: &D,
        belief: &D::Belief,
        exp: &mut Expansion<D>,
        keep: &mut Vec<bool>,
        room: Option<u32>,
        limiter: &mut crate::limits::Limiter,
    ) -> Result<(), SearchError> {
        // Steps left after this move, under the bound.
        let beyond = |r: &D::Belief| room.is_some_and(|left| domain.lower_bound(r) > left);
        debug_assert!(
            domain.subset_pruning().is_none() || exp.sensings.is_empty(),
            "subset pruning is only sound without sensings"
        );
        let results = &exp.actions;
        keep.clear();
        keep.extend(results.iter().map(|(_, r)| r != belief));
        for i in 0..results.len() {
            if !keep[i] || exp.minimal {
                continue;
            }
            // Subset tests on large beliefs can make one expansion slow.
            limiter.check(self.nodes.len())?;
            for j in 0..results.len() {
                if i != j && keep[j] {
                    let (ri, rj) = (&results[i].1, &results[j].1);
                    let j_first = rj == ri && j < i;
                    if j_first || (rj != ri && domain.is_subset(rj, ri)) {
                        debug_assert!(
                            crate::prune::filters(domain, rj, ri),
                            "subset pruning: a ⊆ b but sig(a) has bits sig(b) lacks"
                        );
                        keep[i] = false;
                        break;
                    }
                }
            }
        }
        for ((action, result), k) in exp.actions.drain(..).zip(keep.iter()) {
            if *k && beyond(&result) {
                self.stats.beyond_bound += 1;
            } else if *k && self.subsumed(domain, &result) {
                self.stats.subsumed += 1;
            } else if *k {
                let child = self.intern(domain, result);
                self.moves.push(Move::Act { action, child });
                self.stats.action_arcs += 1;
            } else {
                self.stats.pruned_actions += 1;
            }
        }
        for (sensor, range) in exp.sensings.drain(..) {
            let branches = &exp.branches[range.clone()];
            if branches.is_empty() || branches.iter().any(|(_, r)| r == belief) {
                self.stats.skipped_sensings += 1;
                continue;
            }
            if branches.iter().any(|(_, r)| beyond(r)) {
                self.stats.beyond_bound += 1;
                continue;
            }
            let start = self.branches.len() as u32;
            for (b, r) in &exp.branches[range] {
                let child = self.intern(domain, r.clone());
                self.branches.push((*b, child));
            }
            let end = self.branches.len() as u32;
            self.moves.push(Move::Sense {
                sensor,
                branches: start..end,
            });
            self.stats.sensing_arcs += 1;
        }
        Ok(())
    }

    /// Whether another node is a subset of `b` (only for domains that
    /// allow it, see [`Game::subset_pruning`]).
    fn subsumed(&self, domain: &D, b: &D::Belief) -> bool {
        let Some(pruning) = domain.subset_pruning() else {
            return false;
        };
        let sig = pruning.signature(b);
        if self.nodes.contains(b) {
            return false;
        }
        // A subset's lowest signature bit is one of `sig`'s.
        let mut bits = sig;
        while bits != 0 {
            let low = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let hit = self.signatures[low]
                .iter()
                .any(|(s, i)| s & !sig == 0 && domain.is_subset(&self.nodes[*i as usize], b));
            if hit {
                return true;
            }
        }
        false
    }

    fn induct(&mut self) {
        let n = self.nodes.len();
        let m = self.moves.len();
        let mut parent = vec![0u32; m];
        for (p, r) in self.move_ranges.iter().enumerate() {
            for k in r.clone() {
                parent[k as usize] = p as u32;
            }
        }
        // Reverse arcs, child -> move, in CSR form; a sensing counts each
        // distinct child once.
        let mut remaining = vec![0u32; m];
        let mut arcs: Vec<(u32, u32)> = Vec::with_capacity(m + self.branches.len());
        let mut seen = Vec::new();
        for (k, mv) in self.moves.iter().enumerate() {
            match mv {
                Move::Act { child, .. } => arcs.push((*child, k as u32)),
                Move::Sense { branches, .. } => {
                    seen.clear();
                    seen.extend(
                        self.branches[branches.start as usize..branches.end as usize]
                            .iter()
                            .map(|b| b.1),
                    );
                    seen.sort_unstable();
                    seen.dedup();
                    remaining[k] = seen.len() as u32;
                    arcs.extend(seen.iter().map(|c| (*c, k as u32)));
                }
            }
        }
        let mut offsets = vec![0u32; n + 1];
        for (c, _) in &arcs {
            offsets[*c as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut rev = vec![0u32; arcs.len()];
        for (c, k) in arcs {
            rev[fill[c as usize] as usize] = k;
            fill[c as usize] += 1;
        }

        self.cost = vec![UNSOLVED; n];
        self.best = vec![NO_MOVE; n];
        let mut queue: Vec<u32> = Vec::with_capacity(n);
        for (i, g) in self.goal.iter().enumerate() {
            if g.is_some() {
                self.cost[i] = 0;
                queue.push(i as u32);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let c = queue[head] as usize;
            head += 1;
            let k = self.cost[c];
            for &mv in &rev[offsets[c] as usize..offsets[c + 1] as usize] {
                let p = parent[mv as usize] as usize;
                if self.cost[p] != UNSOLVED {
                    continue;
                }
                let settles = match self.moves[mv as usize] {
                    Move::Act { .. } => true,
                    Move::Sense { .. } => {
                        remaining[mv as usize] -= 1;
                        remaining[mv as usize] == 0
                    }
                };
                if settles {
                    self.cost[p] = k + 1;
                    self.best[p] = mv;
                    queue.push(p as u32);
                }
            }
        }
    }

    pub fn solvable(&self) -> bool {
        self.cost[0] != UNSOLVED
    }

    /// Worst-case steps of the optimal strategy, if one exists.
    pub fn worst_case(&self) -> Option<u32> {
        Some(self.cost[0]).filter(|c| *c != UNSOLVED)
    }

    pub fn root(&self) -> &D::Belief {
        &self.nodes[0]
    }

    /// The value of a belief reached by the search (`None` if not reached;
    /// `Some(UNSOLVED)` if nature wins from it).
    pub fn value_of(&self, b: &D::Belief) -> Option<u32> {
        self.nodes.get_index_of(b).map(|i| self.cost[i])
    }

    /// Every explored belief with its value, for drawing the task graph.
    pub fn beliefs(&self) -> impl Iterator<Item = (&D::Belief, u32)> {
        self.nodes.iter().zip(self.cost.iter().copied())
    }

    /// The arcs kept after pruning, as `(parent, label, child)` where the
    /// label is an action or a sensing with its branch.
    pub fn arcs(&self) -> Vec<(usize, ArcLabel<'_, D>, usize)> {
        let mut out = Vec::new();
        for (p, r) in self.move_ranges.iter().enumerate() {
            for mv in &self.moves[r.start as usize..r.end as usize] {
                match mv {
                    Move::Act { action, child } => {
                        out.push((p, ArcLabel::Act(action), *child as usize))
                    }
                    Move::Sense { sensor, branches } => {
                        for (b, c) in &self.branches[branches.start as usize..branches.end as usize]
                        {
                            out.push((p, ArcLabel::Sense(sensor, *b), *c as usize));
                        }
                    }
                }
            }
        }
        out
    }

    /// The worst case of move `m` under the settled values.
    fn move_value(&self, m: usize) -> u32 {
        match &self.moves[m] {
            Move::Act { child, .. } => self.cost[*child as usize].saturating_add(1),
            Move::Sense { branches, .. } => self.branches
                [branches.start as usize..branches.end as usize]
                .iter()
                .map(|(_, c)| self.cost[*c as usize])
                .max()
                .unwrap_or(UNSOLVED)
                .saturating_add(1),
        }
    }

    /// Re-picks each node's move among the optimal ones by the domain's
    /// sensor rank (coarser sensings first), keeping the settling move on ties.
    fn prefer_ranked(&mut self, domain: &D) {
        let rank = |mv: &Move<D>| match mv {
            Move::Act { .. } => 0,
            Move::Sense { sensor, .. } => domain.sensor_rank(sensor),
        };
        for i in 0..self.move_ranges.len() {
            if self.best[i] == NO_MOVE {
                continue;
            }
            let mut best = self.best[i] as usize;
            for m in self.move_ranges[i].start as usize..self.move_ranges[i].end as usize {
                if self.move_value(m) == self.cost[i]
                    && rank(&self.moves[m]) < rank(&self.moves[best])
                {
                    best = m;
                }
            }
            self.best[i] = best as u32;
        }
    }

    /// The optimal strategy, or `None` if nature wins.
    pub fn strategy(&self) -> Option<Strategy<D>> {
        if !self.solvable() {
            return None;
        }
        // Collect the nodes the strategy uses, then order by decreasing value
        // (ties by discovery) so that every child follows its parent.
        let mut used = vec![false; self.nodes.len()];
        let mut stack = vec![0usize];
        let mut order = Vec::new();
        used[0] = true;
        while let Some(i) = stack.pop() {
            order.push(i);
            for c in self.children(i) {
                if !used[c] {
                    used[c] = true;
                    stack.push(c);
                }
            }
        }
        order.sort_by_key(|&i| (std::cmp::Reverse(self.cost[i]), i));
        let mut position = vec![usize::MAX; self.nodes.len()];
        for (k, &i) in order.iter().enumerate() {
            position[i] = k;
        }
        let nodes = order
            .iter()
            .map(|&i| {
                let choice = match self.goal[i] {
                    Some(goal) => Choice::Done { goal },
                    None => match &self.moves[self.best[i] as usize] {
                        Move::Act { action, child } => Choice::Act {
                            action: action.clone(),
                            next: position[*child as usize],
                        },
                        Move::Sense { sensor, branches } => Choice::Sense {
                            sensor: sensor.clone(),
                            branches: self.branches[branches.start as usize..branches.end as usize]
                                .iter()
                                .map(|(b, c)| (*b, position[*c as usize]))
                                .collect(),
                        },
                    },
                };
                PlanNode {
                    belief: self.nodes[i].clone(),
                    steps_to_go: self.cost[i],
                    choice,
                }
            })
            .collect();
        Some(Strategy { nodes })
    }

    fn children(&self, i: usize) -> Vec<usize> {
        if self.goal[i].is_some() || self.best[i] == NO_MOVE {
            return Vec::new();
        }
        match &self.moves[self.best[i] as usize] {
            Move::Act { child, .. } => vec![*child as usize],
            Move::Sense { branches, .. } => self.branches
                [branches.start as usize..branches.end as usize]
                .iter()
                .map(|b| b.1 as usize)
                .collect(),
        }
    }
}

/// An arc label in the explored graph.
pub enum ArcLabel<'a, D: Game> {
    Act(&'a D::Action),
    Sense(&'a D::Sensor, u8),
}
