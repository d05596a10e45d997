//! A greedy plan where the exact search is too large (many parts): in the
//! spirit of Rao & Goldberg's suboptimal planner. From each set it reads
//! the sensor when a reading splits the set, choosing the resolution
//! whose largest branch is smallest; otherwise it squeezes where the
//! squeeze's result then splits best under a reading (or, where no
//! reading can split, where the result is smallest). Every two steps the
//! set shrinks, so it ends; it fails where no move shrinks a set that is
//! not a goal. Not proven shortest; the table is held to the task by
//! `gwn verify` like any other.

use super::game::{Belief, Move, SeveralDomain};
use gwn_planner::belief::StateSet;
use gwn_planner::search::{Choice, PlanNode, Stats, Strategy};
use gwn_planner::{Expansion, Game};
use rustc_hash::FxHashMap;

struct Greedy<'d, 't> {
    d: &'d SeveralDomain<'t>,
    nodes: Vec<PlanNode<SeveralDomain<'t>>>,
    index: FxHashMap<Belief, usize>,
    /// Sets being solved: met again below, the greedy has gone round.
    open: rustc_hash::FxHashSet<Belief>,
    expanded: usize,
}

/// Of `exp`'s sensings, the one whose largest branch is smallest, if it
/// splits `b` (every branch smaller than `b`).
fn best_sensing(size: usize, exp: &Expansion<SeveralDomain<'_>>) -> Option<(usize, usize)> {
    exp.sensings
        .iter()
        .enumerate()
        .filter_map(|(k, (_, range))| {
            let branches = &exp.branches[range.clone()];
            let most = branches.iter().map(|(_, x)| x.set.len()).max()?;
            (branches.len() > 1 && most < size).then_some((most, k))
        })
        .min()
        .map(|(most, k)| (k, most))
}

impl<'t> Greedy<'_, 't> {
    /// The node solving `b`, or `None`.
    fn solve(&mut self, b: &Belief) -> Option<usize> {
        if self.open.contains(b) {
            return None;
        }
        if let Some(i) = self.index.get(b) {
            return Some(*i);
        }
        let at = self.nodes.len();
        let choice = match self.d.goal(b) {
            Some(goal) => Choice::Done { goal },
            None => return self.step(b, at),
        };
        self.index.insert(b.clone(), at);
        self.nodes.push(PlanNode {
            belief: b.clone(),
            steps_to_go: 0,
            choice,
        });
        Some(at)
    }

    fn step(&mut self, b: &Belief, at: usize) -> Option<usize> {
        self.expanded += 1;
        let mut exp = Expansion::default();
        self.d.expand(b, &mut exp);
        let size = if b.squeezed { b.set.len() } else { usize::MAX };
        // A placeholder until the children are solved.
        self.open.insert(b.clone());
        self.index.insert(b.clone(), at);
        self.nodes.push(PlanNode {
            belief: b.clone(),
            steps_to_go: 0,
            choice: Choice::Done { goal: 0 },
        });
        let choice = if let Some((k, _)) = best_sensing(size, &exp) {
            let (sensor, range) = exp.sensings[k].clone();
            let mut branches = Vec::new();
            for (bin, x) in &exp.branches[range] {
                branches.push((*bin, self.solve(x)?));
            }
            Choice::Sense { sensor, branches }
        } else {
            let (action, r) = self.best_squeeze(size, &exp)?;
            Choice::Act {
                action,
                next: self.solve(&r)?,
            }
        };
        let to_go = match &choice {
            Choice::Act { next, .. } => self.nodes[*next].steps_to_go,
            Choice::Sense { branches, .. } => branches
                .iter()
                .map(|(_, c)| self.nodes[*c].steps_to_go)
                .max()
                .unwrap_or(0),
            _ => 0,
        };
        self.open.remove(b);
        self.nodes[at].steps_to_go = to_go + 1;
        self.nodes[at].choice = choice;
        Some(at)
    }

    /// The squeeze whose result splits best under a reading, else the one
    /// with the smallest result, if that shrinks the set.
    fn best_squeeze(
        &self,
        size: usize,
        exp: &Expansion<SeveralDomain<'t>>,
    ) -> Option<(Move, Belief)> {
        let mut best: Option<((usize, usize), Move, Belief)> = None;
        for (a, r) in &exp.actions {
            let mut after = Expansion::default();
            self.d.expand(r, &mut after);
            let score = match best_sensing(r.set.len(), &after) {
                Some((_, most)) if most < size => (most, r.set.len()),
                _ if r.set.len() < size => (r.set.len(), r.set.len()),
                _ => continue,
            };
            if best.as_ref().is_none_or(|(s, ..)| score < *s) {
                best = Some((score, *a, r.clone()));
            }
        }
        best.map(|(_, a, r)| (a, r))
    }
}

/// A greedy plan for `d`, or `None` where it gets stuck.
pub fn plan<'t>(d: &SeveralDomain<'t>) -> Option<(Strategy<SeveralDomain<'t>>, Stats)> {
    let mut g = Greedy {
        d,
        nodes: Vec::new(),
        index: FxHashMap::default(),
        open: Default::default(),
        expanded: 0,
    };
    g.solve(&d.initial())?;
    let stats = Stats {
        expansions: g.expanded,
        belief_nodes: g.index.len(),
        ..Stats::default()
    };
    Some((Strategy::from_unordered(g.nodes), stats))
}
