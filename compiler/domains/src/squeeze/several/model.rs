//! The finite model of a squeeze task with several parts (frictionless).
//!
//! After the first squeeze every orientation of every part lies at a
//! minimum of that part's squeeze function in the jaws' frame, so the
//! states are the pairs (part, minimum). A later squeeze at `β` (radians
//! in `[0, π)`, relative to the jaws' last angle) sends state `(p, k)` to
//! the minima part `p`'s squeeze function gives for the jaw angle
//! `β + m_k` in the part's frame. That changes only where `β + m_k` meets
//! a boundary of a piece of the function, so the critical `β` of every
//! part and minimum cut `[0, π)` into classes; each class is squeezed at
//! its midpoint (as the single-part planner does), and classes with equal
//! effects are one action.
//!
//! Angles are ticks of π ([`TICKS`] to π), common to every part: a part
//! whose circle has period `π / m` (symmetry) turns jaw ticks `β` into its
//! own ticks as `β · m`, exactly. A reading is, per state, the bins the
//! controller can report for the part's width at that minimum widened by
//! the tolerance (and half an encoder count), as the table's thresholds
//! decide them ([`Level`]).

use super::{GoalKind, SeveralTask, Shape};
use crate::squeeze::arcs::{self, MASK, TICKS};
use crate::squeeze::mechanics::{width, Contact, Diameter, SqueezeFn};
use crate::squeeze::points::PointSqueeze;
use crate::squeeze::SensorSpec;
use std::f64::consts::PI;

/// A reading's window is widened by this (mm) beyond the tolerance: the
/// checker's widths come from the hull's contact geometry, the model's
/// from the minima's ticks (0.19 µrad apart).
pub const WIDTH_SLACK_MM: f64 = 1e-6;
/// Grasps of two states closer than this (radians) are one grasp.
pub const SAME_GRASP: f64 = 1e-6;

/// One part as the model uses it.
#[derive(Clone, Debug)]
pub struct Piecewise {
    /// π over the part's period: jaw ticks times this are its own ticks.
    pub m: u64,
    pub diameter: Diameter,
    pub points: PointSqueeze,
}

/// One sensor resolution: bins over every part's widths.
#[derive(Clone, Debug)]
pub struct Level {
    pub bins: u8,
    /// The `bins - 1` inner edges (mm) and their counts.
    pub edges: Vec<f64>,
    pub counts: Vec<i32>,
    /// Per state, the first and last bin the controller may report.
    pub readings: Vec<(u8, u8)>,
}

/// One goal set: the states it holds, the part it names (if one), and the
/// grasp (jaw angle in the part's frame) of its states (0 where they are
/// not one orientation: an identification goal).
#[derive(Clone, Debug)]
pub struct GoalSet {
    pub part: Option<usize>,
    pub states: Vec<usize>,
    pub grasp: f64,
}

#[derive(Clone, Debug)]
pub struct Model {
    pub parts: Vec<Piecewise>,
    /// `(part, minimum)` of each state.
    pub states: Vec<(usize, usize)>,
    /// The first state of each part.
    pub first: Vec<usize>,
    /// Each action's jaw angle (ticks of π, relative to the last squeeze)
    /// and, per state, the states it may end in.
    pub actions: Vec<(u32, Vec<Vec<usize>>)>,
    pub levels: Vec<Level>,
    pub goals: Vec<GoalSet>,
}

/// Why a task has no model: a part the point model does not hold.
pub type ModelError = String;

impl Piecewise {
    pub fn new(s: &Shape) -> Result<Piecewise, ModelError> {
        let m = (PI / s.period).round() as u64;
        let diameter = Diameter::new(&s.part.hull, s.period);
        let f = SqueezeFn::new(&diameter, 0.0, &Contact::EXACT_WRIST);
        let points = PointSqueeze::new(&f).ok_or_else(|| {
            format!(
                "part \"{}\": its squeeze function has minima closer than the planner's angle grid",
                s.name
            )
        })?;
        Ok(Piecewise {
            m,
            diameter,
            points,
        })
    }

    /// Jaw ticks (of π) in the part's own ticks.
    pub fn own(&self, beta: u32) -> u32 {
        ((u64::from(beta) * self.m) & u64::from(MASK)) as u32
    }

    /// The jaw angle in the part's frame (radians in `[0, period)`) at its
    /// minimum `k`: how the part is held there.
    pub fn grasp(&self, k: usize) -> f64 {
        self.diameter.radians(self.points.minima_ticks()[k])
    }

    /// The jaw ticks (of π) at which `own(β) + m_k` meets a piece start.
    fn critical(&self, k: usize, out: &mut Vec<u32>) {
        let mk = self.points.minima_ticks()[k];
        for (s, _) in self.points.pieces() {
            let c = u64::from(arcs::sub(s, mk));
            for j in 0..self.m {
                out.push(((c + j * u64::from(TICKS)) / self.m) as u32);
            }
        }
    }
}

impl Model {
    pub fn new(t: &SeveralTask) -> Result<Model, ModelError> {
        Model::with_sensing(t, true)
    }

    /// As [`Model::new`], without the sensor's readings when `sensing` is
    /// false (`gwn plan --no-sensing`).
    pub fn with_sensing(t: &SeveralTask, sensing: bool) -> Result<Model, ModelError> {
        let parts: Vec<Piecewise> = t
            .shapes
            .iter()
            .map(Piecewise::new)
            .collect::<Result<_, _>>()?;
        let mut states = Vec::new();
        let mut first = Vec::new();
        for (p, pw) in parts.iter().enumerate() {
            first.push(states.len());
            states.extend((0..pw.points.minima()).map(|k| (p, k)));
        }
        let mut critical = Vec::new();
        for &(p, k) in &states {
            parts[p].critical(k, &mut critical);
        }
        critical.sort_unstable();
        critical.dedup();
        let mut actions: Vec<(u32, Vec<Vec<usize>>)> = Vec::new();
        let mut seen = rustc_hash::FxHashSet::default();
        let n = critical.len();
        for i in 0..n {
            let lo = critical[i];
            let span = if n == 1 {
                TICKS
            } else {
                arcs::sub(critical[(i + 1) % n], lo)
            };
            if span < 2 {
                continue;
            }
            let beta = arcs::add(lo, span / 2);
            let effect: Vec<Vec<usize>> = states
                .iter()
                .map(|&(p, k)| {
                    let pw = &parts[p];
                    let phi = arcs::add(pw.own(beta), pw.points.minima_ticks()[k]);
                    pw.points
                        .targets(phi)
                        .iter()
                        .map(|t| first[p] + usize::from(*t))
                        .collect()
                })
                .collect();
            if seen.insert(effect.clone()) {
                actions.push((beta, effect));
            }
        }
        let widths: Vec<f64> = states
            .iter()
            .map(|&(p, k)| width(&t.shapes[p].part.hull, parts[p].grasp(k)))
            .collect();
        let levels = match &t.sensor {
            Some(s) if sensing => levels(t, s, &widths),
            _ => Vec::new(),
        };
        let goals = goal_sets(t, &parts, &states);
        Ok(Model {
            parts,
            states,
            first,
            actions,
            levels,
            goals,
        })
    }
}

/// The widths every part may show: the least and greatest over them.
pub fn width_range(t: &SeveralTask) -> (f64, f64) {
    t.shapes.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
        let (a, b) = Diameter::new(&s.part.hull, s.period).range();
        (lo.min(a), hi.max(b))
    })
}

/// The bin counts of the sensor's levels: 2, 4, ... below `bins` with
/// variable resolution, then `bins`.
pub fn bin_counts(s: &SensorSpec) -> Vec<u8> {
    let mut out: Vec<u8> = if s.variable {
        (1..8)
            .map(|k| 1u16 << k)
            .filter(|b| *b < u16::from(s.bins))
            .map(|b| b as u8)
            .collect()
    } else {
        Vec::new()
    };
    out.push(s.bins);
    out
}

/// The inner bin edges (mm) of `bins` bins over `range`.
pub fn edges(range: (f64, f64), bins: u8) -> Vec<f64> {
    let (lo, hi) = range;
    let h = (hi - lo) / f64::from(bins);
    (1..bins).map(|k| lo + h * f64::from(k)).collect()
}

/// The bin the controller reports for `raw` counts (as the runtime's
/// `Plan::branch`: the thresholds `raw` reaches).
pub fn bin_of(counts: &[i32], raw: i32) -> u8 {
    counts.iter().take_while(|t| raw >= **t).count() as u8
}

fn levels(t: &SeveralTask, s: &SensorSpec, widths: &[f64]) -> Vec<Level> {
    let range = width_range(t);
    let cpm = s.counts_per_mm;
    let tol = s.tolerance_mm + WIDTH_SLACK_MM;
    let raw = |w: f64| (w * cpm).round() as i32;
    bin_counts(s)
        .into_iter()
        .map(|bins| {
            let edges = edges(range, bins);
            let counts: Vec<i32> = edges.iter().map(|e| (e * cpm).round() as i32).collect();
            let readings = widths
                .iter()
                .map(|w| (bin_of(&counts, raw(w - tol)), bin_of(&counts, raw(w + tol))))
                .collect();
            Level {
                bins,
                edges,
                counts,
                readings,
            }
        })
        .collect()
}

/// The goal sets of each kind: per part (identify), per part and minimum
/// (identify+orientation), or per grasp whatever the part (orientation).
fn goal_sets(t: &SeveralTask, parts: &[Piecewise], states: &[(usize, usize)]) -> Vec<GoalSet> {
    let id = |p: usize| t.shapes[p].identity;
    match t.kind {
        GoalKind::Identify => (0..t.identities.len())
            .map(|i| GoalSet {
                part: Some(i),
                states: (0..states.len())
                    .filter(|x| id(states[*x].0) == i)
                    .collect(),
                grasp: 0.0,
            })
            .collect(),
        GoalKind::IdentifyOrientation => states
            .iter()
            .enumerate()
            .map(|(x, &(p, k))| GoalSet {
                part: Some(id(p)),
                states: vec![x],
                grasp: parts[p].grasp(k),
            })
            .collect(),
        GoalKind::Orientation => {
            let mut out: Vec<GoalSet> = Vec::new();
            for (x, &(p, k)) in states.iter().enumerate() {
                let g = parts[p].grasp(k);
                match out.iter_mut().find(|s| (s.grasp - g).abs() < SAME_GRASP) {
                    Some(s) => {
                        s.states.push(x);
                        if s.part != Some(id(p)) {
                            s.part = None;
                        }
                    }
                    None => out.push(GoalSet {
                        part: Some(id(p)),
                        states: vec![x],
                        grasp: g,
                    }),
                }
            }
            out
        }
    }
}

impl Model {
    /// Why the sensor can never tell two of the parts apart, in the parts'
    /// terms: no sensor at all, or two parts every stable width of which
    /// reads, within the tolerance, in a bin the other part's every stable
    /// width may read in too (so nature can keep both after any reading).
    pub fn inseparable(&self, t: &SeveralTask) -> Option<String> {
        let names = |p: usize, q: usize| (&t.identities[p], &t.identities[q]);
        if self.levels.is_empty() {
            let (a, b) = names(0, 1);
            let why = if t.sensor.is_some() {
                "the plan is made without the sensor (--no-sensing)"
            } else {
                "the task has no [sensor]"
            };
            return Some(format!(
                "{why}, and squeezes alone cannot tell part \"{a}\" from part \"{b}\""
            ));
        }
        let of = |i: usize| {
            (0..self.states.len()).filter(move |x| t.shapes[self.states[*x].0].identity == i)
        };
        let n = t.identities.len();
        for p in 0..n {
            for q in p + 1..n {
                let overlap = self.levels.iter().all(|l| {
                    of(p).all(|x| {
                        of(q).all(|y| {
                            let (a, b) = (l.readings[x], l.readings[y]);
                            a.0 <= b.1 && b.0 <= a.1
                        })
                    })
                });
                if overlap {
                    let (a, b) = names(p, q);
                    return Some(format!(
                        "parts \"{a}\" and \"{b}\" cannot be told apart: each of their widths at a stable orientation may give the same separation reading as each of the other's, within the sensor's tolerance of {} mm",
                        crate::ranges::number(t.sensor.as_ref().map_or(0.0, |s| s.tolerance_mm))
                    ));
                }
            }
        }
        None
    }
}

/// The most sensings any run of `plan` makes (Rao & Goldberg count
/// these: at most `n` to identify one of `n` parts).
pub fn worst_sensings(plan: &gwn_runtime::Plan<'_>) -> u32 {
    use gwn_runtime::Node;
    let n = usize::from(plan.node_count());
    let mut most = vec![0u32; n];
    // Children come after parents in a table: fill from the back.
    for i in (0..n).rev() {
        most[i] = match plan.node(i as u16) {
            Some(Node::Act { next, .. }) => most.get(usize::from(next)).copied().unwrap_or(0),
            Some(Node::Sense { sensor, first_edge }) => {
                let count = plan.sensor(sensor).map_or(0, |s| s.branches());
                1 + (0..count)
                    .filter_map(|b| plan.child(first_edge, b))
                    .map(|c| most.get(usize::from(c)).copied().unwrap_or(0))
                    .max()
                    .unwrap_or(0)
            }
            _ => 0,
        };
    }
    most.get(usize::from(plan.root())).copied().unwrap_or(0)
}
