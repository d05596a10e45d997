//! The squeeze domain's probabilities (the paper's section 7), without
//! friction: the weight of each member of a belief is the prior measure of
//! the initial orientations that reach it.
//!
//! - The prior is `[part] prior` folded onto the planner's circle
//!   ([`super::prior`]), uniform by default.
//! - A squeeze from the whole circle sends each gap between two stops of
//!   the squeeze function to the stop it flows to, so a minimum's weight is
//!   the prior measure of the gaps (or halves of a gap, either side of an
//!   unstable maximum) flowing to it: the same critical ticks the planner
//!   uses, measured exactly, no sampling. Later squeezes move points: each
//!   minimum's weight goes to the minimum its piece sends it to.
//! - Where the model gives a piece two outcomes (past a shallow minimum,
//!   see [`super::mechanics::SHALLOW`], or at an unstable maximum itself)
//!   nothing says which is likelier: each gets half, and `gwn plan` says so.
//! - A reading is the true width plus noise uniform within ±tolerance_mm,
//!   compared by whole encoder counts (bins meet half a count below each
//!   threshold, as [`super::domain`]'s levels have it): a member's weight
//!   is split among the bins by the share of its noise window in each.
//!
//! Weights are attached after a result is turned to its canonical frame,
//! member by member of the support the game's expansion gives, so they
//! rotate with the arcs and follow [`gwn_planner::Describe::member_names`].
//!
//! With friction a member is a cocked arc whose inner distribution is not
//! kept (and the search widens cocked arcs to a grid), so one weight per
//! member cannot carry it: [`SqueezeDomain::chance_refusal`] says so and
//! the compile path refuses such tasks for the stochastic objectives.

use super::arcs::{self, Arcs, CircleArc, SLACK, TICKS};
use super::domain::{Belief, Level, Squeeze, SqueezeDomain};
use super::mechanics::Flow;
use super::prior::UNIFORM_NOTE;
use super::DEFAULT_COUNTS_PER_MM;
use gwn_planner::{Chance, Expansion, Game, Weighted};

impl SqueezeDomain<'_> {
    /// Why the task's probabilities cannot be computed exactly, if not.
    pub fn chance_refusal(&self) -> Option<String> {
        let e = self.task.contact.angle_error;
        if e > 0.0 {
            return Some(format!(
                "the wrist's error (gripper.angle_error_deg = {:.3}) has no distribution in \
                 the model, so outcome probabilities are not computed; plan with --objective \
                 worst, or set gripper.angle_error_deg = 0",
                e.to_degrees()
            ));
        }
        if self.task.friction > 0.0 {
            return Some(format!(
                "with friction (gripper.friction = {}) a squeeze leaves cocked arcs whose inner \
                 distribution the planner does not keep, so outcome probabilities are not \
                 computed; plan with --objective worst, or without friction",
                self.task.friction
            ));
        }
        let Some(ps) = &self.points else {
            return Some(
                "the squeeze function's stops lie within two ticks of each other, where the \
                 planner does not keep minima apart; plan with --objective worst"
                    .into(),
            );
        };
        let m = ps.minima_ticks();
        let close = (0..m.len())
            .any(|k| m.len() > 1 && arcs::sub(m[(k + 1) % m.len()], m[k]) <= arcs::MERGE + 1);
        close.then(|| {
            "two minima of the diameter function lie within two ticks of each other, where \
             the planner merges them; plan with --objective worst"
                .into()
        })
    }

    /// The first squeezes worth weighing under a given prior. From the
    /// whole circle every angle leaves the same minima, but the weights
    /// slide with the angle, linearly between the angles where a basin's
    /// end (a boundary of the squeeze function) meets a jump of the
    /// density. A plan's chance of success is convex in the weights (a
    /// maximum of linear functions) and its expected steps concave, so the
    /// best first squeeze lies at one of those angles (rounded to a tick).
    pub(super) fn root_angles(&self) -> Vec<u32> {
        let mut out = vec![0];
        for jump in self.task.prior.breaks() {
            let at = self.diameter.tick(jump);
            out.extend(self.squeeze.boundaries().iter().map(|b| arcs::add(at, *b)));
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The prior probability of the ticks `[start, start + len]` of the
    /// world frame, within `member` (the full circle, at the root).
    fn tick_mass(&self, member: CircleArc, start: u32, len: u64) -> f64 {
        let p = self.task.period;
        let rad = |t: f64| t / f64::from(TICKS) * p;
        let measure = |s: u32, l: u64| self.task.prior.folded(p, rad(f64::from(s)), rad(l as f64));
        if member.is_full() {
            return measure(start, len);
        }
        let piece = CircleArc {
            start,
            len: len.min(u64::from(arcs::MASK)) as u32,
        };
        member
            .intersect(piece)
            .into_iter()
            .flatten()
            .map(|a| measure(a.start, u64::from(a.len)))
            .sum()
    }

    /// Where a squeeze at `alpha` sends an arc of orientations of the world
    /// frame weighing `w` under the prior: `(orientation, weight)` pieces,
    /// before the turn. Only the root's whole circle is such an arc.
    fn spread(&self, member: CircleArc, alpha: u32, out: &mut Vec<(u32, f64)>) {
        for g in &self.squeeze.gaps {
            // The open gap between the stops `left` and `right`.
            let total = match arcs::sub(g.right, g.left) {
                0 => u64::from(TICKS),
                n => u64::from(n),
            };
            let left: Vec<u32> = g.left_targets().map(|(t, _)| t).collect();
            let right: Vec<u32> = g.right_targets().map(|(t, _)| t).collect();
            let parts: Vec<(u64, u64, &[u32])> = match g.flow {
                Flow::Left => vec![(0, total, &left)],
                Flow::Right => vec![(0, total, &right)],
                Flow::Split(m) => {
                    let l = u64::from(arcs::sub(m, g.left));
                    vec![(0, l, &left), (l, total, &right)]
                }
            };
            for (lo, hi, targets) in parts {
                // φ in [left + lo, left + hi] is θ = α − φ in
                // [α − left − hi, α − left − lo].
                let from = arcs::sub(arcs::sub(alpha, g.left), (hi % u64::from(TICKS)) as u32);
                let mass = self.tick_mass(member, from, hi - lo);
                let share = mass / targets.len() as f64;
                for t in targets {
                    out.push((arcs::sub(alpha, *t), share));
                }
            }
        }
    }

    /// The chance of reading bin `bin` of `level` at true width `width`.
    fn reading_chance(&self, level: &Level, bin: usize, width: f64) -> f64 {
        let (tol, cpm) = self
            .task
            .sensor
            .as_ref()
            .map_or((0.0, DEFAULT_COUNTS_PER_MM), |s| {
                (s.tolerance_mm, s.counts_per_mm)
            });
        // Bins meet half a count below each threshold's count.
        let meet = |e: f64| ((e * cpm).round() - 0.5) / cpm;
        let lo = bin
            .checked_sub(1)
            .and_then(|i| level.edges.get(i))
            .map_or(f64::NEG_INFINITY, |e| meet(*e));
        let hi = level.edges.get(bin).map_or(f64::INFINITY, |e| meet(*e));
        if tol > 0.0 {
            let overlap = hi.min(width + tol) - lo.max(width - tol);
            (overlap / (2.0 * tol)).clamp(0.0, 1.0)
        } else {
            f64::from(u8::from(lo <= width && width < hi))
        }
    }
}

/// The member of `x` that holds orientation `t`.
fn member_of(x: &Arcs, t: u32) -> Option<usize> {
    let a = x.arcs();
    let i = a.partition_point(|m| m.start <= t);
    // The last member starting at or before `t`, or the last (it wraps).
    [i.checked_sub(1), a.len().checked_sub(1)]
        .into_iter()
        .flatten()
        .find(|k| a[*k].contains(t, 0))
        .or_else(|| (0..a.len()).find(|k| a[*k].contains(t, SLACK)))
}

/// `pieces` summed onto the members of `support` that hold them.
fn weigh(support: Belief, pieces: &[(u32, f64)]) -> Weighted<Belief> {
    let mut weights = vec![0.0; support.arcs.arcs().len()];
    for (t, w) in pieces {
        if let Some(k) = member_of(&support.arcs, *t) {
            weights[k] += w;
        }
    }
    Weighted { support, weights }
}

impl Chance for SqueezeDomain<'_> {
    fn prior(&self) -> Weighted<Belief> {
        Weighted {
            support: self.initial(),
            weights: vec![1.0],
        }
    }

    fn act(&self, w: &Weighted<Belief>, a: &Squeeze) -> Weighted<Belief> {
        let alpha = a.angle;
        let mut pieces = Vec::new();
        for (m, weight) in w.support.arcs.arcs().iter().zip(&w.weights) {
            match &self.points {
                Some(ps) if m.len == 0 => {
                    let targets = ps.targets(arcs::sub(alpha, m.start));
                    let share = weight / targets.len() as f64;
                    let minima = ps.minima_ticks();
                    for t in targets {
                        pieces.push((arcs::sub(alpha, minima[usize::from(*t)]), share));
                    }
                }
                _ => self.spread(*m, alpha, &mut pieces),
            }
        }
        for p in &mut pieces {
            p.0 = arcs::add(p.0, a.turn);
        }
        // The support as the expansion has it: the squeeze's result turned
        // by the action's turn (without friction, points: no widening).
        let support = Belief {
            arcs: self.squeeze.apply(&w.support.arcs, alpha).rotate(a.turn),
            jaw: self.sensing().then_some(arcs::add(alpha, a.turn)),
        };
        weigh(support, &pieces)
    }

    fn sense(&self, w: &Weighted<Belief>, s: &u8, out: &mut Vec<(u8, Weighted<Belief>)>) {
        let (Some(jaw), Some(level)) = (w.support.jaw, self.levels.get(usize::from(*s))) else {
            return;
        };
        let mut exp = Expansion::default();
        self.sensings(&w.support, &mut exp);
        let Some((_, range)) = exp.sensings.iter().find(|(k, _)| k == s) else {
            return;
        };
        let branches = &exp.branches[range.clone()];
        let mut split: Vec<Vec<f64>> = branches
            .iter()
            .map(|(_, b)| vec![0.0; b.arcs.arcs().len()])
            .collect();
        for (m, weight) in w.support.arcs.arcs().iter().zip(&w.weights) {
            let width = self
                .diameter
                .at(self.diameter.radians(arcs::sub(jaw, m.start)));
            // The branches holding this member, and its chance in each;
            // renormalised over them, so a member the planner's (wider,
            // rounded outwards) bins hold keeps all its weight.
            let holding: Vec<(usize, usize, f64)> = branches
                .iter()
                .enumerate()
                .filter_map(|(i, (bin, b))| {
                    member_of(&b.arcs, m.start)
                        .map(|k| (i, k, self.reading_chance(level, usize::from(*bin), width)))
                })
                .collect();
            let total: f64 = holding.iter().map(|h| h.2).sum();
            for (i, k, p) in &holding {
                let share = if total > 0.0 {
                    p / total
                } else {
                    1.0 / holding.len() as f64
                };
                split[*i][*k] += weight * share;
            }
        }
        for ((bin, b), weights) in branches.iter().zip(split) {
            out.push((
                *bin,
                Weighted {
                    support: b.clone(),
                    weights,
                },
            ));
        }
    }

    /// The goal is a known orientation: an end that hopes claims its
    /// heaviest member, which holds this much.
    fn goal_mass(&self, w: &Weighted<Belief>, _g: usize) -> f64 {
        w.support
            .arcs
            .arcs()
            .iter()
            .zip(&w.weights)
            .filter(|(m, _)| m.len <= SLACK)
            .map(|(_, w)| *w)
            .fold(0.0, f64::max)
    }

    fn goal_count(&self) -> usize {
        1
    }

    fn defaults(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if !self.task.prior.given {
            notes.push(UNIFORM_NOTE.to_string());
        }
        if self.sensing() {
            notes.push("reading noise: uniform within ±tolerance_mm".to_string());
        }
        let shallow = self
            .squeeze
            .gaps
            .iter()
            .any(|g| g.left_targets().nth(1).is_some() || g.right_targets().nth(1).is_some());
        if shallow {
            notes.push(
                "past a shallow minimum: the part stops there or beyond with probability 1/2 each"
                    .to_string(),
            );
        }
        notes
    }
}

#[cfg(test)]
mod tests;
