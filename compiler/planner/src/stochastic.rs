//! The search for plans judged by probabilities (the paper's section 7):
//! the least expected steps among certain plans, and the highest chance of
//! ending in the claimed goal within a number of steps.
//!
//! # Algorithm
//! Expectimax over weighted beliefs ([`Weighted`]), depth-bounded: the
//! value of a node with `r` steps left is the best, over stopping there
//! (where the objective allows) and over every action and sensing the
//! game proposes from its support, of the move's value, a sensing's being
//! its branches' values weighted by their masses. Values are linear in
//! the weights, so each node is solved once per normalised distribution
//! and budget ([`Weighted::key`], bit for bit) and shared by every history
//! that reaches it; a set of states alone would not do, as two histories
//! may weigh the same set differently.
//!
//! Nothing is pruned that could change a value: an action whose result has
//! the node's own distribution, or a sensing whose every branch does, leads
//! to the same problem with fewer steps left and is skipped. The expected
//! objective also skips moves into a support from which no certain plan
//! fits the steps left (computed once per support and budget), and moves
//! whose lower bound ([`Chance::steps_lower_bound`]) cannot beat the best
//! move of the same node. The search is exponential in the depth: it stops
//! at the limits of [`Options`] (exit 4).

use crate::chance::{Chance, Key, Weighted};
use crate::game::{Expansion, Game};
use crate::limits::Limiter;
use crate::objective::Objective;
use crate::search::{Choice, Options, PlanNode, SearchError, Strategy};
use rustc_hash::FxHashMap;
use std::rc::Rc;

/// Values within this of each other are ties.
const TIE: f64 = 1e-12;

/// A node's value: the probability of ending in the claimed goal and the
/// expected steps, both given the node is reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Value {
    pub success: f64,
    pub steps: f64,
}

impl Value {
    const STOP_FAILED: Value = Value {
        success: 0.0,
        steps: 0.0,
    };

    /// Higher success, then fewer steps.
    fn better(self, than: Value) -> bool {
        self.success > than.success + TIE
            || (self.success >= than.success - TIE && self.steps < than.steps - TIE)
    }
}

/// What a node does.
#[derive(Debug)]
enum Pick<D: Game> {
    Done(usize),
    Hope(usize, f64),
    GiveUp,
    Act(D::Action),
    Sense(D::Sensor),
}

// By hand: a derive would ask `D: Clone`.
impl<D: Game> Clone for Pick<D> {
    fn clone(&self) -> Self {
        match self {
            Pick::Done(g) => Pick::Done(*g),
            Pick::Hope(g, p) => Pick::Hope(*g, *p),
            Pick::GiveUp => Pick::GiveUp,
            Pick::Act(a) => Pick::Act(a.clone()),
            Pick::Sense(s) => Pick::Sense(s.clone()),
        }
    }
}

/// The moves the game proposes from a support.
struct Moves<D: Game> {
    actions: Vec<(D::Action, D::Belief)>,
    sensings: Vec<(D::Sensor, Vec<D::Belief>)>,
}

/// A plan found, with its figures at the root.
pub struct Found<D: Game> {
    pub strategy: Strategy<D>,
    pub value: Value,
    /// The steps the search allowed.
    pub depth_bound: u32,
}

/// Each node solved: its value (`None`: no plan allowed) and its move.
type Memo<D> = FxHashMap<(Key<<D as Game>::Belief>, u32), (Option<Value>, Pick<D>)>;

/// A move to try: a lower bound on its expected steps, the move, and the
/// weighted beliefs it leads to.
type Candidate<D> = (f64, Pick<D>, Vec<Weighted<<D as Game>::Belief>>);

pub struct Search<'d, D: Chance> {
    domain: &'d D,
    options: Options,
    limiter: Limiter,
    moves: FxHashMap<D::Belief, Rc<Moves<D>>>,
    certain: FxHashMap<(D::Belief, u32), bool>,
    memo: Memo<D>,
    exp: Expansion<D>,
    hope: bool,
}

impl<'d, D: Chance> Search<'d, D> {
    pub fn new(domain: &'d D, options: &Options) -> Self {
        Search {
            domain,
            options: *options,
            limiter: Limiter::new(options.time_limit, options.memory_limit),
            moves: FxHashMap::default(),
            certain: FxHashMap::default(),
            memo: FxHashMap::default(),
            exp: Expansion::default(),
            hope: false,
        }
    }

    /// Nodes solved so far.
    pub fn nodes(&self) -> usize {
        self.memo.len() + self.certain.len()
    }

    /// The plan for `objective` from the prior within `bound` steps, or
    /// `None` when there is none (no certain plan within the bound, for
    /// `Expected`; a success below the target, for `Chance`).
    pub fn solve(
        &mut self,
        objective: Objective,
        bound: u32,
    ) -> Result<Option<Found<D>>, SearchError> {
        let root = self.domain.prior();
        let (hope, depth) = match objective {
            Objective::Worst | Objective::Expected => (false, bound),
            Objective::Within(k) => (true, k.min(bound)),
            Objective::Chance(p) => {
                self.hope = true;
                let mut k = 0;
                loop {
                    let v = self.value(&root, k)?;
                    if v.is_some_and(|v| v.success >= p - TIE) {
                        break (true, k);
                    }
                    if k >= bound {
                        return Ok(None);
                    }
                    k += 1;
                }
            }
        };
        self.hope = hope;
        let Some(value) = self.value(&root, depth)? else {
            return Ok(None);
        };
        Ok(Some(Found {
            strategy: self.extract(&root, depth)?,
            value,
            depth_bound: depth,
        }))
    }

    fn check(&mut self) -> Result<(), SearchError> {
        let nodes = self.nodes();
        if nodes > self.options.max_nodes {
            return Err(SearchError::TooLarge {
                nodes,
                limit: self.options.max_nodes,
            });
        }
        Ok(self.limiter.check(nodes)?)
    }

    fn moves(&mut self, support: &D::Belief) -> Rc<Moves<D>> {
        if let Some(m) = self.moves.get(support) {
            return m.clone();
        }
        self.exp.clear();
        self.domain.expand(support, &mut self.exp);
        let m = Rc::new(Moves {
            actions: self.exp.actions.clone(),
            sensings: self
                .exp
                .sensings
                .iter()
                .map(|(s, range)| {
                    let results = self.exp.branches[range.clone()].iter();
                    (s.clone(), results.map(|(_, b)| b.clone()).collect())
                })
                .collect(),
        });
        self.moves.insert(support.clone(), m.clone());
        m
    }

    /// Whether some plan from `support` reaches a goal on every run within
    /// `r` steps (the worst-case game, bounded).
    fn certain(&mut self, support: &D::Belief, r: u32) -> Result<bool, SearchError> {
        if self.domain.goal(support).is_some() {
            return Ok(true);
        }
        if r == 0 {
            return Ok(false);
        }
        if let Some(c) = self.certain.get(&(support.clone(), r)) {
            return Ok(*c);
        }
        self.check()?;
        let moves = self.moves(support);
        let mut found = false;
        for (_, child) in &moves.actions {
            if child != support && self.certain(child, r - 1)? {
                found = true;
                break;
            }
        }
        if !found {
            'sensing: for (_, children) in &moves.sensings {
                if children.iter().any(|c| c == support) {
                    continue;
                }
                for c in children {
                    if !self.certain(c, r - 1)? {
                        continue 'sensing;
                    }
                }
                found = true;
                break;
            }
        }
        self.certain.insert((support.clone(), r), found);
        Ok(found)
    }

    /// Where the plan may stop at `w`: its value and its leaf.
    fn stop(&self, w: &Weighted<D::Belief>) -> Option<(Value, Pick<D>)> {
        if let Some(g) = self.domain.goal(&w.support) {
            let v = Value {
                success: 1.0,
                steps: 0.0,
            };
            return Some((v, Pick::Done(g)));
        }
        if !self.hope {
            return None;
        }
        let m = w.mass();
        let claim = (0..self.domain.goal_count())
            .map(|g| (g, self.domain.goal_mass(w, g)))
            .filter(|(_, gm)| *gm > 0.0)
            .fold(None, |best: Option<(usize, f64)>, (g, gm)| match best {
                Some((_, b)) if b >= gm => best,
                _ => Some((g, gm)),
            });
        Some(match claim {
            Some((g, gm)) if m > 0.0 => {
                let p = (gm / m).min(1.0);
                let v = Value {
                    success: p,
                    steps: 0.0,
                };
                (v, Pick::Hope(g, p))
            }
            _ => (Value::STOP_FAILED, Pick::GiveUp),
        })
    }

    /// The best value from `w` with `r` steps left; `None` when no plan
    /// is allowed (a certain plan is needed and none fits).
    fn value(&mut self, w: &Weighted<D::Belief>, r: u32) -> Result<Option<Value>, SearchError> {
        let stop = self.stop(w);
        if let Some((v, Pick::Done(_))) = &stop {
            return Ok(Some(*v));
        }
        let key = (w.key(), r);
        if let Some((v, _)) = self.memo.get(&key) {
            return Ok(*v);
        }
        let stop_success = stop.as_ref().map(|(v, _)| v.success);
        let mut best: Option<(Value, Pick<D>)> = stop;
        // Stopping at a sure goal, or with no steps left, is final; so is
        // a certain plan that cannot fit.
        let done = stop_success.is_some_and(|p| p >= 1.0)
            || r == 0
            || (self.hope && w.mass() <= 0.0)
            || (!self.hope && !self.certain(&w.support, r)?);
        if !done {
            self.check()?;
            self.moves_value(w, r, &mut best)?;
        }
        let entry = match best {
            Some((v, pick)) => (Some(v), pick),
            None => (None, Pick::GiveUp),
        };
        let v = entry.0;
        self.memo.insert(key, entry);
        Ok(v)
    }

    /// Improves `best` with every move from `w`. Moves are tried in the
    /// order of a lower bound on their expected steps (one step, and for
    /// each branch not yet in a goal, weighted, the larger of one step and
    /// [`Chance::steps_lower_bound`], where ends must be certain), and a
    /// move whose bound cannot beat the best so far is skipped: the node's value stays exact, as no bound from outside the
    /// node is used.
    fn moves_value(
        &mut self,
        w: &Weighted<D::Belief>,
        r: u32,
        best: &mut Option<(Value, Pick<D>)>,
    ) -> Result<(), SearchError> {
        let moves = self.moves(&w.support);
        let own = w.key();
        let m = w.mass();
        let share = |b: &Weighted<D::Belief>| if m > 0.0 { b.mass() / m } else { 0.0 };
        let mut candidates: Vec<Candidate<D>> = Vec::new();
        for (a, child) in &moves.actions {
            if !self.hope && !self.certain(child, r - 1)? {
                continue;
            }
            let next = self.domain.act(w, a);
            if next.key() == own {
                continue;
            }
            let lb = 1.0 + self.unfinished(&next, 1.0);
            candidates.push((lb, Pick::Act(a.clone()), vec![next]));
        }
        let mut branches = Vec::new();
        'sensing: for (s, children) in &moves.sensings {
            if !self.hope {
                for c in children {
                    if !self.certain(c, r - 1)? {
                        continue 'sensing;
                    }
                }
            }
            branches.clear();
            self.domain.sense(w, s, &mut branches);
            if branches.iter().all(|(_, b)| b.key() == own) {
                continue;
            }
            let lb = 1.0
                + branches
                    .iter()
                    .map(|(_, b)| self.unfinished(b, share(b)))
                    .sum::<f64>();
            let parts = branches.drain(..).map(|(_, b)| b).collect();
            candidates.push((lb, Pick::Sense(s.clone()), parts));
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (lb, pick, parts) in candidates {
            if let Some((b, _)) = best {
                if b.success >= 1.0 - TIE && lb >= b.steps - TIE {
                    break;
                }
            }
            let mut v = Value {
                success: 0.0,
                steps: 1.0,
            };
            let mut allowed = true;
            for b in &parts {
                let Some(bv) = self.value(b, r - 1)? else {
                    allowed = false;
                    break;
                };
                let k = if matches!(pick, Pick::Act(_)) {
                    1.0
                } else {
                    share(b)
                };
                v.success += k * bv.success;
                v.steps += k * bv.steps;
            }
            if allowed && best.as_ref().is_none_or(|(b, _)| v.better(*b)) {
                *best = Some((v, pick));
            }
        }
        Ok(())
    }

    /// A lower bound on `b`'s expected steps times `weight`, where its
    /// ends must be certain: at least a step if it is not in a goal, and
    /// the domain's own bound; 0 where it may stop.
    fn unfinished(&self, b: &Weighted<D::Belief>, weight: f64) -> f64 {
        if self.hope || self.domain.goal(&b.support).is_some() {
            0.0
        } else {
            weight * self.domain.steps_lower_bound(b).max(1.0)
        }
    }

    /// The plan the memo holds from `root`, as a strategy DAG.
    fn extract(
        &mut self,
        root: &Weighted<D::Belief>,
        depth: u32,
    ) -> Result<Strategy<D>, SearchError> {
        let mut nodes: Vec<PlanNode<D>> = Vec::new();
        let mut placed: FxHashMap<(Key<D::Belief>, u32), usize> = FxHashMap::default();
        self.place(root, depth, &mut nodes, &mut placed)?;
        // Children take fewer steps than their parents: order by steps to
        // go so that every child comes after its parent.
        let mut order: Vec<usize> = (0..nodes.len()).collect();
        order.sort_by_key(|&i| (i != 0, std::cmp::Reverse(nodes[i].steps_to_go)));
        let mut new_index = vec![0; nodes.len()];
        for (k, &i) in order.iter().enumerate() {
            new_index[i] = k;
        }
        let mut slots: Vec<Option<PlanNode<D>>> = nodes.into_iter().map(Some).collect();
        let mut out = Vec::with_capacity(slots.len());
        for &i in &order {
            let Some(mut n) = slots[i].take() else {
                continue;
            };
            match &mut n.choice {
                Choice::Act { next, .. } => *next = new_index[*next],
                Choice::Sense { branches, .. } => {
                    for (_, c) in branches.iter_mut() {
                        *c = new_index[*c];
                    }
                }
                Choice::Done { .. } | Choice::Hope { .. } | Choice::GiveUp => {}
            }
            out.push(n);
        }
        Ok(Strategy { nodes: out })
    }

    /// Places the node of `w` with `r` steps left, and its subtree. A
    /// node is solved again where its key was not met in the search:
    /// histories of the same distribution may round it differently.
    fn place(
        &mut self,
        w: &Weighted<D::Belief>,
        r: u32,
        nodes: &mut Vec<PlanNode<D>>,
        placed: &mut FxHashMap<(Key<D::Belief>, u32), usize>,
    ) -> Result<usize, SearchError> {
        let key = (w.key(), r);
        if let Some(&i) = placed.get(&key) {
            return Ok(i);
        }
        self.value(w, r)?;
        let pick = match self.domain.goal(&w.support) {
            Some(g) => Pick::Done(g),
            None => self.memo.get(&key).map_or(Pick::GiveUp, |(_, p)| p.clone()),
        };
        let here = nodes.len();
        nodes.push(PlanNode {
            belief: w.support.clone(),
            steps_to_go: 0,
            choice: Choice::GiveUp,
        });
        placed.insert(key, here);
        let (choice, steps) = match pick {
            Pick::Done(goal) => (Choice::Done { goal }, 0),
            Pick::Hope(goal, probability) => (Choice::Hope { goal, probability }, 0),
            Pick::GiveUp => (Choice::GiveUp, 0),
            Pick::Act(action) => {
                let next_w = self.domain.act(w, &action);
                let next = self.place(&next_w, r - 1, nodes, placed)?;
                let steps = nodes[next].steps_to_go + 1;
                (Choice::Act { action, next }, steps)
            }
            Pick::Sense(sensor) => {
                let mut out = Vec::new();
                self.domain.sense(w, &sensor, &mut out);
                let mut branches = Vec::with_capacity(out.len());
                let mut steps = 0;
                for (b, bw) in &out {
                    let c = self.place(bw, r - 1, nodes, placed)?;
                    steps = steps.max(nodes[c].steps_to_go + 1);
                    branches.push((*b, c));
                }
                (Choice::Sense { sensor, branches }, steps)
            }
        };
        nodes[here].choice = choice;
        nodes[here].steps_to_go = steps;
        Ok(here)
    }
}

/// A strategy's figures from the prior, walked forward: the probability
/// of ending in the goal each leaf claims, and the expected steps (with
/// `release`, one step more at each goal end, as the table has it). `Err`
/// names a reading the strategy has no branch for.
pub fn evaluate<D: Chance>(
    domain: &D,
    strategy: &Strategy<D>,
    release: bool,
) -> Result<Value, String> {
    let release = f64::from(u8::from(release));
    let mut v = Value {
        success: 0.0,
        steps: 0.0,
    };
    if strategy.nodes.is_empty() {
        return Ok(v);
    }
    let mut stack = vec![(0usize, domain.prior(), 0u32)];
    let mut out = Vec::new();
    while let Some((i, w, depth)) = stack.pop() {
        let m = w.mass();
        match &strategy.nodes[i].choice {
            Choice::Done { goal } | Choice::Hope { goal, .. } => {
                v.success += domain.goal_mass(&w, *goal);
                v.steps += m * (f64::from(depth) + release);
            }
            Choice::GiveUp => v.steps += m * f64::from(depth),
            Choice::Act { action, next } => stack.push((*next, domain.act(&w, action), depth + 1)),
            Choice::Sense { sensor, branches } => {
                out.clear();
                domain.sense(&w, sensor, &mut out);
                for (b, bw) in out.drain(..) {
                    match branches.iter().find(|(k, _)| *k == b) {
                        Some((_, c)) => stack.push((*c, bw, depth + 1)),
                        None if bw.mass() == 0.0 => {}
                        None => return Err(format!("node {i}: no branch for reading {b}")),
                    }
                }
            }
        }
    }
    Ok(v)
}
