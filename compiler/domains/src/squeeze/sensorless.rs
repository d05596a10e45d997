//! Sensorless plans by the interval method for the squeeze game, on sets
//! of minima without friction ([`super::interval`]) and on arcs with it
//! ([`super::cocked`]): the whole plan, proven shortest against a lower
//! bound (or, without friction, by a bounded search), and sensorless
//! finishes and moves for the plans with sensing ([`super::sensing`]).

use super::arcs::{self, Arcs, CircleArc};
use super::cocked::{self, Cocked};
use super::domain::{Belief, Squeeze, SqueezeDomain};
use super::interval::{self, IntervalPlan, Intervals, Relax};
use super::points::PointSqueeze;
use gwn_planner::compile::Found;
use gwn_planner::search::{Choice, PlanNode, Stats, Strategy};
use gwn_planner::{Expansion, Game};

/// Nodes the search may take to close the gap between an interval plan
/// and its lower bound ([`SqueezeDomain::by_intervals`]).
pub const GAP_NODES: usize = 250;

/// With friction, the arcs tried for each squeeze of a plan (longest
/// first): each try is one squeeze of the current set.
pub const COCKED_TRIES: usize = 32;

impl<'t> SqueezeDomain<'t> {
    /// The minima (indexes) of a set of minima in the jaws' frame; `None`
    /// for any other set.
    fn minima_of(&self, b: &Belief) -> Option<Vec<usize>> {
        let ps = self.points.as_ref()?;
        b.arcs
            .arcs()
            .iter()
            .map(|a| {
                let at = arcs::sub(0, a.start);
                (a.len == 0)
                    .then(|| ps.minima_ticks().binary_search(&at).ok())
                    .flatten()
            })
            .collect()
    }

    /// Squeezes a sensorless plan from `b` (a set of minima) takes, by the
    /// interval method; `None` if it does not apply.
    pub fn sensorless_steps(&self, b: &Belief) -> Option<u32> {
        if let Some((_, levels)) = &self.cocked {
            return cocked::steps(levels, cocked::covering(&b.arcs).1).map(|j| j as u32);
        }
        let (_, levels) = self.outer.as_ref()?;
        self.minima_of(b)?;
        let span = interval::span_of(b.arcs.arcs().iter().map(|a| a.start));
        levels.iter().position(|l| span <= *l).map(|j| j as u32)
    }

    /// That sensorless plan: each squeeze and the set it leaves (the jaws'
    /// angle kept as the domain keeps it).
    pub fn sensorless_chain(&self, b: &Belief) -> Option<Vec<(Squeeze, Belief)>> {
        if let Some((c, levels)) = &self.cocked {
            // With friction, in the set's own frame (no turn).
            let plan = c
                .plan_from(&self.squeeze, levels, b.arcs.clone(), COCKED_TRIES)
                .ok()?;
            let sensing = self.sensing();
            let step = |(angle, arcs): (u32, Arcs)| {
                let jaw = sensing.then_some(angle);
                (Squeeze { angle, turn: 0 }, Belief { arcs, jaw })
            };
            return Some(plan.into_iter().map(step).collect());
        }
        let ps = self.points.as_ref()?;
        let (outer, _) = self.outer.as_ref()?;
        let plan = outer.plan_from(ps, self.minima_of(b)?).ok()?;
        let minima = ps.minima_ticks();
        let jaw = self.sensing().then_some(0);
        let step = |(alpha, set): &(u32, Vec<usize>)| {
            let arcs = Arcs::new(
                set.iter()
                    .map(|k| CircleArc::point(arcs::sub(0, minima[*k])))
                    .collect(),
            );
            let squeeze = Squeeze {
                angle: *alpha,
                turn: arcs::sub(0, *alpha),
            };
            (squeeze, Belief { arcs, jaw })
        };
        Some(plan.squeezes.iter().map(step).collect())
    }

    /// The first squeeze, from the whole circle, and its result: the
    /// game's own without friction; with friction the raw result (the
    /// search's is widened to a grid, which the levels do not cover).
    pub fn first_squeeze(&self) -> Option<(Squeeze, Belief)> {
        if self.cocked.is_some() {
            let arcs = self.squeeze.apply(&Arcs::full(), 0);
            let jaw = self.sensing().then_some(0);
            return Some((Squeeze { angle: 0, turn: 0 }, Belief { arcs, jaw }));
        }
        let mut exp = Expansion::default();
        self.expand(&self.initial(), &mut exp);
        exp.actions.first().cloned()
    }

    /// The moves the bounded construction ([`super::sensing`]) weighs from
    /// `b`: the game's own without friction; with friction (where the
    /// game's classes are too many on large parts) every sensing, and the
    /// squeezes that put `b` in the middle of the `tries` longest arcs
    /// taking it one level down, or keeping it on its level.
    pub fn bounded_moves(&self, b: &Belief, tries: usize, out: &mut Expansion<Self>) {
        let Some((c, levels)) = &self.cocked else {
            return self.expand(b, out);
        };
        let (start, span) = cocked::covering(&b.arcs);
        if let Some(r) = cocked::steps(levels, span).filter(|r| *r > 0) {
            for l in [levels[r - 1], levels[r]] {
                for angle in c.angles(start, span, l, tries) {
                    let arcs = self.squeeze.apply(&b.arcs, angle);
                    let jaw = self.sensing().then_some(angle);
                    out.push_action(Squeeze { angle, turn: 0 }, Belief { arcs, jaw });
                }
            }
        }
        self.sensings_of(b, out);
    }

    /// Without sensing, a plan by Goldberg's interval method ([`interval`],
    /// [`cocked`] with friction) instead of the search: planned on the least monotone
    /// relation holding every outcome (sound), and proven shortest when the
    /// relation without overshoot past shallow minima, a lower bound, needs
    /// as many squeezes. `None` where the method does not apply (the search
    /// then plans).
    pub fn by_intervals(&self) -> Option<Found<Self>> {
        if self.sensing() {
            None
        } else if self.points.is_some() {
            self.by_minima()
        } else {
            self.by_cocked()
        }
    }

    fn by_minima(&self) -> Option<Found<Self>> {
        let ps = self.points.as_ref()?;
        let outer = Intervals::new(ps, Relax::Outer)?;
        // The true relation is monotone (module doc of `mechanics`): then
        // its plan length is exact, and bounds every plan from below.
        let exact = Intervals::new(ps, Relax::Exact).map(|i| i.steps());
        let (strategy, stats, reason, lower) = match (outer.plan(ps), exact) {
            (Ok(plan), exact) => {
                let (s, stats) = minima_strategy(ps, &plan);
                let lower = exact.and_then(Result::ok).map(|l| l as u32);
                (Some(s), stats, None, lower)
            }
            // The exact relation proves no plan exists.
            (Err(_), Some(Err(why))) => (None, Stats::default(), Some(why.to_string()), None),
            (Err(_), _) => return None,
        };
        let found = by_intervals(strategy, stats, reason, lower);
        let steps = found.strategy.as_ref().map(|s| s.worst_case());
        match (steps, lower) {
            (Some(u), Some(l)) if l < u => Some(self.close_gap(found, u)),
            _ => Some(found),
        }
    }

    /// With friction, sensorless: the interval method on arcs
    /// ([`cocked`]), planned on the least monotone relation holding every
    /// outcome and proven shortest when the relation without overshoot
    /// needs as many squeezes (the search cannot close a gap here: with
    /// friction it is not exact).
    fn by_cocked(&self) -> Option<Found<Self>> {
        let f = &self.squeeze;
        if f.gaps.is_empty() {
            return Some(Found {
                strategy: None,
                stats: Stats::default(),
                reason: Some(format!(
                    "with friction {} the friction cones about the chords of the part's {}-vertex \
                     hull cover every orientation: no squeeze turns the part",
                    self.task.friction,
                    self.task.part.hull.len()
                )),
                method: "intervals",
                proven_shortest: false,
                lower_bound: None,
            });
        }
        let outer = Cocked::new(f, Relax::Outer, cocked::MARGIN)?;
        let first = f.apply(&Arcs::full(), 0);
        let sigma = cocked::covering(&first).1;
        let inner = Cocked::new(f, Relax::Exact, 0)
            .or_else(|| Cocked::new(f, Relax::Inner, 0))
            .map(|i| i.levels(sigma));
        let (strategy, stats, reason, lower) = match (outer.plan(f, COCKED_TRIES), inner) {
            (Ok(plan), inner) => {
                let mut chain = vec![(Squeeze { angle: 0, turn: 0 }, world(plan.first))];
                for (alpha, set) in plan.squeezes {
                    chain.push((
                        Squeeze {
                            angle: alpha,
                            turn: 0,
                        },
                        world(set),
                    ));
                }
                let (s, stats) = chain_strategy(chain, plan.good.len());
                let lower = inner.and_then(Result::ok).map(|l| l.len() as u32);
                (Some(s), stats, None, lower)
            }
            (Err(_), Some(Err(why))) => (None, Stats::default(), Some(why.to_string()), None),
            (Err(_), _) => return None,
        };
        Some(by_intervals(strategy, stats, reason, lower))
    }

    /// Between the lower bound and the interval plan's `u` squeezes: the
    /// search for a plan of fewer, within [`GAP_NODES`] nodes. It finds the
    /// shortest if one is shorter, and otherwise proves `u` shortest.
    fn close_gap(&self, found: Found<Self>, u: u32) -> Found<Self> {
        let options = gwn_planner::search::Options {
            max_nodes: GAP_NODES,
            sensing: false,
            bound: Some(u - 1),
            ..gwn_planner::search::Options::default()
        };
        match gwn_planner::search::solve(self, &options) {
            Ok(s) => match s.strategy() {
                Some(better) => Found {
                    lower_bound: Some(better.worst_case()),
                    strategy: Some(better),
                    stats: s.stats.clone(),
                    method: "intervals+search",
                    proven_shortest: true,
                    ..found
                },
                None => Found {
                    lower_bound: Some(u),
                    proven_shortest: true,
                    ..found
                },
            },
            Err(_) => found,
        }
    }
}

/// What the interval method found: proven shortest when the lower bound
/// is met.
fn by_intervals<'t>(
    strategy: Option<Strategy<SqueezeDomain<'t>>>,
    stats: Stats,
    reason: Option<String>,
    lower: Option<u32>,
) -> Found<SqueezeDomain<'t>> {
    let steps = strategy.as_ref().map(|s| s.worst_case());
    Found {
        strategy,
        stats,
        reason,
        method: "intervals",
        proven_shortest: lower.is_some() && lower == steps,
        lower_bound: lower,
    }
}

/// A set in the world frame, without the jaws.
fn world(arcs: Arcs) -> Belief {
    Belief { arcs, jaw: None }
}

/// The frictionless plan as a chain of squeezes: the first at 0 from the
/// whole circle, then the plan's, each result in the jaws' frame as the
/// search would have it.
fn minima_strategy<'t>(
    ps: &PointSqueeze,
    plan: &IntervalPlan,
) -> (Strategy<SqueezeDomain<'t>>, Stats) {
    let minima = ps.minima_ticks();
    let belief = |set: &[usize]| {
        world(Arcs::new(
            set.iter()
                .map(|k| CircleArc::point(arcs::sub(0, minima[*k])))
                .collect(),
        ))
    };
    let all: Vec<usize> = (0..minima.len()).collect();
    let mut chain = vec![(Squeeze { angle: 0, turn: 0 }, belief(&all))];
    for (alpha, next) in &plan.squeezes {
        let squeeze = Squeeze {
            angle: *alpha,
            turn: arcs::sub(0, *alpha),
        };
        chain.push((squeeze, belief(next)));
    }
    chain_strategy(chain, plan.good.len())
}

/// A sensorless plan as a strategy: from the whole circle, each squeeze
/// of `chain` and the set it leaves, the last one a goal.
fn chain_strategy<'t>(
    chain: Vec<(Squeeze, Belief)>,
    expansions: usize,
) -> (Strategy<SqueezeDomain<'t>>, Stats) {
    let total = chain.len() as u32;
    let mut nodes = Vec::with_capacity(chain.len() + 1);
    let mut here = world(Arcs::full());
    for (k, (action, next)) in chain.into_iter().enumerate() {
        nodes.push(PlanNode {
            belief: here,
            steps_to_go: total - k as u32,
            choice: Choice::Act {
                action,
                next: k + 1,
            },
        });
        here = next;
    }
    nodes.push(PlanNode {
        belief: here,
        steps_to_go: 0,
        choice: Choice::Done { goal: 0 },
    });
    let stats = Stats {
        belief_nodes: nodes.len(),
        expansions,
        goal_nodes: 1,
        action_arcs: nodes.len() - 1,
        ..Stats::default()
    };
    (Strategy { nodes }, stats)
}
