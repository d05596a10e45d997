//! The squeeze domain's game: beliefs are unions of arcs of orientations
//! (with the jaws' angle when sensing), actions are classes of squeeze
//! angles, and sensings read the finger separation in bins (see the
//! module doc of [`super`]).

use super::arcs::{self, Arcs, CircleArc, TICKS};
use super::cocked::{self, Cocked};
use super::interval::{self, Intervals, Relax};
use super::mechanics::{Diameter, SqueezeFn};
use super::points::{self, PointSqueeze};
use super::{SensorSpec, SqueezeTask, DEFAULT_COUNTS_PER_MM};
use gwn_planner::belief::{StateSet, Wide};
use gwn_planner::{Describe, Encode, Expansion, Game, SubsetPruning};
use gwn_runtime::table::encode_threshold;
use std::cell::Cell;

/// How far inside a class's ends friction plans may squeeze (radians).
pub const END_MARGIN: f64 = 1e-3;
/// With friction, the squeezes kept from a node: those whose results have
/// the fewest cocked orientations (a heuristic: friction plans are the
/// shortest among these; frictionless plans are exactly shortest).
pub const FRICTION_BEAM: usize = 6;
/// With friction, squeeze functions with more boundaries than this are
/// planned with sensing by the bounded construction without trying the
/// search first ([`SqueezeDomain::classes_are_few`]).
pub const FEW_BOUNDARIES: usize = 64;
/// With friction and sensing, the work the search may spend before the
/// bounded construction is used instead ([`SqueezeDomain::limit_work`]):
/// squeeze results computed, each counted by the arcs of the set it
/// squeezes. About 0.15 µs a unit on the development machine, so about
/// 0.15 s; a count, not a clock, so plans do not depend on the machine.
pub const SEARCH_WORK: u64 = 1_000_000;
/// Cocked arcs of a squeeze's result are widened outwards to multiples of
/// this (radians, 0.5°) in the result's canonical frame. The widening is
/// sound (a node only grows) and makes the friction search finite:
/// otherwise every class of actions yields arcs with new endpoints.
pub const COCKED_GRID: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// A reading's window is widened by this (mm) beyond the tolerance, for
/// the float rounding between the planner's width and the checker's.
pub const READING_SLACK_MM: f64 = 1e-9;

/// A search node: orientations, and the jaws' angle when sensing matters.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Belief {
    pub arcs: Arcs,
    pub jaw: Option<u32>,
}

/// A squeeze at `angle` (node frame); its result was turned by `turn` to
/// its canonical position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Squeeze {
    pub angle: u32,
    pub turn: u32,
}

/// One sensor resolution: bin edges and, per bin, the consistent jaw angles.
#[derive(Clone, Debug)]
pub struct Level {
    pub bins: u8,
    /// The `bins - 1` inner bin edges (mm).
    pub edges: Vec<f64>,
    /// Jaw angles φ whose width is consistent with each bin.
    pub consistent: Vec<Arcs>,
}

pub struct SqueezeDomain<'t> {
    pub task: &'t SqueezeTask,
    pub diameter: Diameter,
    pub squeeze: SqueezeFn,
    /// The squeeze function's piece table, without friction.
    pub(super) points: Option<PointSqueeze>,
    boundaries: Vec<u32>,
    pub levels: Vec<Level>,
    pub(super) margin: u32,
    grid: u32,
    /// Without friction or sensing: `L_j` of the true relation when it is
    /// monotone ([`Relax::Exact`]), for [`Game::lower_bound`].
    pub(super) exact: Option<Vec<i64>>,
    /// Without friction: the sound monotone relation, its `L_j`, for
    /// sensorless plans from any set of minima.
    pub(super) outer: Option<(Intervals, Vec<i64>)>,
    /// With friction: the sound monotone relation on arcs and its `L_j`.
    pub(super) cocked: Option<(Cocked, Vec<i64>)>,
    /// Offer every distinct squeeze result, not only the minimal ones: a
    /// larger set may hold its probability more concentrated, so the
    /// stochastic objectives need them all ([`SqueezeDomain::for_chance`]).
    every_result: bool,
    /// Work left to the search with friction, `None`: unlimited
    /// ([`SqueezeDomain::limit_work`]).
    work_left: Cell<Option<u64>>,
    /// Whether the work ran out: from then on no node has moves.
    out_of_work: Cell<bool>,
}

impl<'t> SqueezeDomain<'t> {
    pub fn new(task: &'t SqueezeTask) -> Self {
        Self::with_sensing(task, task.sensor.is_some())
    }

    /// As [`SqueezeDomain::with_sensing`], offering every distinct
    /// squeeze result: pruning results that contain another is sound for
    /// the worst case only.
    pub fn for_chance(task: &'t SqueezeTask, sensing: bool) -> Self {
        SqueezeDomain {
            every_result: true,
            ..Self::with_sensing(task, sensing)
        }
    }

    /// As `new`, optionally ignoring the task's sensor.
    pub fn with_sensing(task: &'t SqueezeTask, sensing: bool) -> Self {
        let diameter = Diameter::new(&task.part.hull, task.period);
        let squeeze = SqueezeFn::new(&diameter, task.friction, &task.contact);
        let boundaries = squeeze.boundaries();
        let points = PointSqueeze::new(&squeeze);
        let levels = match (&task.sensor, sensing) {
            (Some(s), true) => levels(&diameter, s),
            _ => Vec::new(),
        };
        let exact = points
            .as_ref()
            .filter(|_| levels.is_empty())
            .and_then(|ps| Intervals::new(ps, Relax::Exact))
            .and_then(|i| i.good_lengths().ok());
        let outer = points
            .as_ref()
            .and_then(|ps| Intervals::new(ps, Relax::Outer))
            .and_then(|i| i.good_lengths().ok().map(|l| (i, l)));
        let cocked = (points.is_none() && task.friction > 0.0)
            .then(|| Cocked::new(&squeeze, Relax::Outer, cocked::margin(&squeeze)))
            .flatten()
            .and_then(|c| {
                let first = squeeze.apply(&Arcs::full(), 0);
                c.levels(cocked::covering(&first).1).ok().map(|l| (c, l))
            });
        let margin = ((END_MARGIN / task.period) * TICKS as f64).ceil() as u32;
        let grid = ((COCKED_GRID / task.period) * TICKS as f64).ceil() as u32;
        SqueezeDomain {
            task,
            diameter,
            squeeze,
            points,
            boundaries,
            levels,
            margin,
            grid,
            exact,
            outer,
            cocked,
            every_result: false,
            work_left: Cell::new(None),
            out_of_work: Cell::new(false),
        }
    }

    /// Bounds the work of the squeezes with friction to `work` units
    /// ([`SEARCH_WORK`]; `None`: unbounded), and says whether the bound set
    /// before ran out (the search's result is then no proof of anything).
    pub fn limit_work(&self, work: Option<u64>) -> bool {
        self.work_left.set(work);
        self.out_of_work.replace(false)
    }

    /// Takes `units` from the work left; `false` once it has run out.
    fn charge(&self, units: usize) -> bool {
        let Some(left) = self.work_left.get() else {
            return true;
        };
        match left.checked_sub(units as u64) {
            Some(rest) if !self.out_of_work.get() => {
                self.work_left.set(Some(rest));
                true
            }
            _ => {
                self.out_of_work.set(true);
                false
            }
        }
    }

    /// Whether a node's squeezes are cheap to enumerate: always without
    /// friction (bitsets of minima), with friction when the squeeze
    /// function has at most [`FEW_BOUNDARIES`] boundaries.
    pub fn classes_are_few(&self) -> bool {
        self.points.is_some() || self.boundaries.len() <= FEW_BOUNDARIES
    }

    pub fn sensing(&self) -> bool {
        !self.levels.is_empty()
    }

    /// The sensings of `b` alone (no squeezes).
    pub fn sensings_of(&self, b: &Belief, out: &mut Expansion<Self>) {
        self.sensings(b, out);
    }

    /// Jaw angles worth trying from `x`: one or three per class.
    pub fn candidate_angles(&self, x: &Arcs) -> Vec<u32> {
        if x.arcs().first().is_some_and(|a| a.is_full()) {
            return vec![0];
        }
        let mut critical: Vec<u32> = Vec::with_capacity(self.boundaries.len() * x.arcs().len() * 2);
        for a in x.arcs() {
            for b in &self.boundaries {
                critical.push(arcs::add(*b, a.start));
                critical.push(arcs::add(*b, a.end()));
            }
        }
        critical.sort_unstable();
        critical.dedup();
        let n = critical.len();
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let lo = critical[i];
            let width = if n == 1 {
                TICKS
            } else {
                arcs::sub(critical[(i + 1) % n], lo)
            };
            if width < 2 {
                continue;
            }
            out.push(arcs::add(lo, width / 2));
            if self.task.friction > 0.0 && width > 4 * self.margin {
                out.push(arcs::add(lo, self.margin));
                out.push(arcs::add(lo, width - self.margin));
            }
        }
        out
    }

    /// A squeeze's result, turned to canonical position: into the jaws'
    /// frame without friction (results are then subsets of the minima, so
    /// equal ones meet in the same frame), else to the least rotation.
    pub fn squeeze_result(&self, x: &Arcs, alpha: u32) -> (Belief, u32) {
        let raw = self.squeeze.apply(x, alpha);
        let jaw = self.sensing().then_some(alpha);
        let turn = if self.points.is_some() {
            arcs::sub(0, alpha)
        } else {
            raw.canonical_rotation(|r| jaw.map_or(0, |j| arcs::add(j, r)))
        };
        (
            Belief {
                arcs: raw.rotate(turn).coarsen(self.grid),
                jaw: jaw.map(|j| arcs::add(j, turn)),
            },
            turn,
        )
    }

    pub fn degrees(&self, t: u32) -> f64 {
        self.diameter.radians(t).to_degrees()
    }

    fn squeezes(&self, b: &Belief, out: &mut Expansion<Self>) {
        if self.every_result && self.task.prior.given && b.arcs.arcs()[..] == [CircleArc::FULL] {
            // Every first squeeze leaves the same set, weighted by where
            // the prior lies (see `root_angles`).
            for alpha in self.root_angles() {
                let (r, turn) = self.squeeze_result(&b.arcs, alpha);
                out.push_action(Squeeze { angle: alpha, turn }, r);
            }
            return;
        }
        let candidates = self.candidate_angles(&b.arcs);
        if !self.charge(candidates.len() * b.arcs.arcs().len()) {
            return;
        }
        let mut seen = std::collections::HashSet::new();
        let mut results = Vec::new();
        for alpha in candidates {
            let (r, turn) = self.squeeze_result(&b.arcs, alpha);
            if seen.insert(r.clone()) {
                results.push((Squeeze { angle: alpha, turn }, r));
            }
        }
        if self.task.friction > 0.0 && results.len() > FRICTION_BEAM {
            // Fewest cocked orientations first, then fewest pieces.
            results.sort_by_key(|(_, r)| (r.arcs.measure(), r.arcs.arcs().len()));
            results.truncate(FRICTION_BEAM);
        }
        for (a, r) in results {
            out.push_action(a, r);
        }
    }

    /// Squeezes of a point set without friction, on bitsets ([`points`]).
    fn point_squeezes<S: StateSet>(
        &self,
        ps: &PointSqueeze,
        b: &Belief,
        out: &mut Expansion<Self>,
    ) {
        let points: Vec<u32> = b.arcs.arcs().iter().map(|a| a.start).collect();
        let mut seen = rustc_hash::FxHashSet::default();
        let mut results = Vec::new();
        for alpha in self.candidate_angles(&b.arcs) {
            let s: S = ps.result(&points, alpha);
            if seen.insert(s.clone()) {
                results.push((s, alpha));
            }
        }
        let jaw = self.sensing().then_some(0);
        // Minimal on bitsets is minimal under `is_subset` (it compares
        // these bitsets), sensing or not.
        out.minimal = !self.every_result && ps.minima() <= 64;
        let kept = if self.every_result {
            results
        } else {
            points::minimal(results)
        };
        for (s, alpha) in kept {
            let turn = arcs::sub(0, alpha);
            let arcs = ps.arcs(&s);
            out.push_action(Squeeze { angle: alpha, turn }, Belief { arcs, jaw });
        }
    }

    pub(super) fn sensings(&self, b: &Belief, out: &mut Expansion<Self>) {
        let Some(jaw) = b.jaw else { return };
        for (k, level) in self.levels.iter().enumerate() {
            let branches = level
                .consistent
                .iter()
                .enumerate()
                .filter_map(|(bin, phis)| {
                    let x = b.arcs.intersect(&phis.reflect(jaw));
                    (!x.is_empty()).then_some({
                        (
                            bin as u8,
                            Belief {
                                arcs: x,
                                jaw: Some(jaw),
                            },
                        )
                    })
                });
            out.push_sensing(k as u8, branches);
        }
    }

    fn arc_name(&self, a: &CircleArc) -> String {
        if a.is_full() {
            return format!("[0°, {:.1}°)", self.task.period.to_degrees());
        }
        if a.len <= arcs::SLACK {
            return format!("{:.2}°", self.degrees(a.start));
        }
        format!(
            "[{:.2}°, {:.2}°]",
            self.degrees(a.start),
            self.degrees(a.end())
        )
    }
}

fn levels(d: &Diameter, s: &SensorSpec) -> Vec<Level> {
    let mut counts: Vec<u8> = if s.variable {
        (1..8)
            .map(|k| 1u16 << k)
            .filter(|b| *b < u16::from(s.bins))
            .map(|b| b as u8)
            .collect()
    } else {
        Vec::new()
    };
    counts.push(s.bins);
    let (lo, hi) = d.range();
    let cpm = s.counts_per_mm;
    // The controller compares whole counts with the threshold's count
    // `T = round(edge · cpm)` (what the table holds), and a reading `r`
    // is `round(r · cpm)`: it reaches `T` exactly when `r ≥ (T − ½) / cpm`.
    // So the bins meet at `(T − ½) / cpm`, up to half a count from the
    // nominal edge on coarse encoders; widened by the tolerance, and by a
    // hair for rounding in the width itself.
    let meet = |e: f64| ((e * cpm).round() - 0.5) / cpm;
    let tol = s.tolerance_mm + READING_SLACK_MM;
    counts
        .into_iter()
        .map(|m| {
            let h = (hi - lo) / f64::from(m);
            let edges: Vec<f64> = (1..m).map(|k| lo + h * f64::from(k)).collect();
            let consistent = (0..m as usize)
                .map(|b| {
                    let a = if b == 0 {
                        f64::MIN
                    } else {
                        meet(edges[b - 1]) - tol
                    };
                    let z = if b + 1 == m as usize {
                        f64::MAX
                    } else {
                        meet(edges[b]) + tol
                    };
                    d.preimage(a, z)
                })
                .collect();
            Level {
                bins: m,
                edges,
                consistent,
            }
        })
        .collect()
}

impl Game for SqueezeDomain<'_> {
    type Belief = Belief;
    type Action = Squeeze;
    type Sensor = u8;

    fn initial(&self) -> Belief {
        Belief {
            arcs: Arcs::full(),
            jaw: None,
        }
    }

    fn goal(&self, b: &Belief) -> Option<usize> {
        b.arcs.as_point().map(|_| 0)
    }

    fn is_subset(&self, a: &Belief, b: &Belief) -> bool {
        // Sets of at most 64 minima in the jaws' frame: compare bitsets, in
        // that frame only (stricter than up to rotation, so still sound).
        if let Some(ps) = self.points.as_ref().filter(|p| p.minima() <= 64) {
            let (sa, sb) = (ps.signature(&a.arcs), ps.signature(&b.arcs));
            if a.jaw == b.jaw && sa != u64::MAX && sb != u64::MAX {
                return sa & !sb == 0;
            }
        }
        match (a.jaw, b.jaw) {
            (None, None) => a.arcs.is_subset_up_to_rotation(&b.arcs),
            (Some(ja), Some(jb)) => a.arcs.rotate(arcs::sub(jb, ja)).is_subset(&b.arcs),
            _ => false,
        }
    }

    fn expand(&self, b: &Belief, out: &mut Expansion<Self>) {
        match &self.points {
            Some(ps) if b.arcs.arcs().iter().all(|a| a.len == 0) => {
                if ps.minima() <= 64 {
                    self.point_squeezes::<u64>(ps, b, out);
                } else {
                    self.point_squeezes::<Wide>(ps, b, out);
                }
            }
            _ => self.squeezes(b, out),
        }
        if !self.out_of_work.get() {
            self.sensings(b, out);
        }
    }

    fn sensor_rank(&self, s: &u8) -> u32 {
        u32::from(self.levels[*s as usize].bins)
    }

    /// Frictionless and sensorless: every class of squeezes at `X`
    /// contains a class at `Z ⊆ X` (its critical angles are a subset),
    /// whose result is the smaller. Nodes are then sets of minima in the
    /// jaws' frame: the signature is their bitset (folded beyond 64).
    fn subset_pruning(&self) -> Option<&dyn SubsetPruning<Self>> {
        (self.points.is_some() && !self.sensing()).then_some(self as _)
    }

    /// Sets of minima: the squeezes the interval method on the true
    /// relation needs (exact); the whole circle needs one more.
    fn lower_bound(&self, b: &Belief) -> u32 {
        let Some(exact) = &self.exact else { return 0 };
        let at = |span: i64| exact.iter().position(|l| span <= *l).unwrap_or(0) as u32;
        match b.arcs.arcs() {
            [a] if a.is_full() => exact.len() as u32,
            arcs if arcs.iter().all(|a| a.len == 0) => {
                at(interval::span_of(arcs.iter().map(|a| a.start)))
            }
            _ => 0,
        }
    }

    /// With friction only the [`FRICTION_BEAM`] best squeezes are kept.
    fn exact(&self) -> bool {
        self.task.friction == 0.0
    }
}

impl SubsetPruning<Self> for SqueezeDomain<'_> {
    fn signature(&self, b: &Belief) -> u64 {
        self.points
            .as_ref()
            .map_or(u64::MAX, |ps| ps.signature(&b.arcs))
    }
}

impl Encode for SqueezeDomain<'_> {
    type Frame = u32;

    fn release(&self) -> Option<gwn_runtime::Action> {
        self.task.release.then_some(gwn_runtime::Action::Open)
    }

    fn frame_after(&self, frame: &u32, a: &Squeeze) -> u32 {
        arcs::sub(*frame, a.turn)
    }

    fn action_record(&self, a: &Squeeze, frame: &u32) -> gwn_runtime::Action {
        let angle = self.diameter.radians(arcs::add(a.angle, *frame)) as f32;
        // f32 rounding must not reach π.
        gwn_runtime::Action::Squeeze {
            angle: angle.min(std::f32::consts::PI.next_down()),
        }
    }

    fn sensor_record(&self, s: &u8, data: &mut Vec<u8>) -> gwn_runtime::Sensor {
        let level = &self.levels[*s as usize];
        let first = (data.len() / gwn_runtime::table::THRESHOLD_BYTES) as u16;
        let cpm = self
            .task
            .sensor
            .as_ref()
            .map_or(DEFAULT_COUNTS_PER_MM, |s| s.counts_per_mm);
        for e in &level.edges {
            data.extend(encode_threshold((e * cpm).round() as i32, *e as f32));
        }
        gwn_runtime::Sensor::Separation {
            bins: level.bins,
            first,
        }
    }
}

impl Describe for SqueezeDomain<'_> {
    fn describe(&self, b: &Belief) -> String {
        let names = self.member_names(b);
        let jaw = b
            .jaw
            .map(|j| format!(" jaws {:.2}°", self.degrees(j)))
            .unwrap_or_default();
        format!("{{{}}}{jaw}", names.join(", "))
    }

    fn member_names(&self, b: &Belief) -> Vec<String> {
        b.arcs.arcs().iter().map(|a| self.arc_name(a)).collect()
    }

    fn action_label(&self, a: &Squeeze) -> String {
        format!("SQUEEZE {:.2}°", self.degrees(a.angle))
    }

    fn sensor_label(&self, s: &u8) -> String {
        format!("SEPARATION/{}", self.levels[*s as usize].bins)
    }

    fn reading_label(&self, s: &u8, branch: u8) -> String {
        let e = &self.levels[*s as usize].edges;
        let b = branch as usize;
        match (b.checked_sub(1).and_then(|i| e.get(i)), e.get(b)) {
            (None, Some(hi)) => format!("<{hi:.2}mm"),
            (Some(lo), None) => format!(">={lo:.2}mm"),
            (Some(lo), Some(hi)) => format!("{lo:.2}-{hi:.2}mm"),
            (None, None) => "any".into(),
        }
    }
}
