//! A beam that can sit at several places (the paper's section 8: a
//! configurable sensor, and sensor design). The beam's place joins the
//! state: one copy of the model's states per place, the robot always
//! knowing which copy it is in, and one MOVE-BEAM action per place.
//!
//! `configurable = "first"` (sensor design): the place is chosen once,
//! before the first tilt. The states then have one more copy, the beam not
//! yet placed, where the part starts; from it only the moves lead on, and
//! no move is offered anywhere else. So the search takes, at the root,
//! the place whose plan has the fewest worst-case steps (an OR over the
//! places), and the table's first record is that move.
//!
//! `configurable = "any"`: the beam starts at its first listed place and
//! the plan may move it at any step, each move a step.

use super::mechanics::{Confusion, Tray};
use super::odds::beam_rows;
use super::{beam_readings, Beam, TrayModel};
use crate::explicit::{FiniteAction, Odds};
use gwn_runtime::table::Calibration;

/// When a configurable beam may be moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// Once, before the first tilt.
    First,
    /// At any step.
    Any,
    /// Never: the beam is fixed, but where is not known (`calibrate =
    /// true`); its places are the classes of [`classes`], the part may
    /// start with the beam in any of them, and a goal holds one class.
    Unknown,
}

/// A beam that can sit at several places.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The beam, by its index among the task's beams.
    pub beam: usize,
    /// Each place: the beam's distance from its wall, `[min, max]` mm.
    pub places: Vec<[f64; 2]>,
    pub when: When,
}

impl Placement {
    /// The distance a move to place `p` asks for: the place's midpoint.
    pub fn distance(&self, p: usize) -> f64 {
        let [a, b] = self.places[p];
        (a + b) / 2.0
    }

    /// Place `p` in words: `18 to 22 mm`.
    pub fn words(&self, p: usize) -> String {
        let [a, b] = self.places[p];
        format!(
            "{} to {} mm",
            crate::ranges::number(a),
            crate::ranges::number(b)
        )
    }

    /// How many copies of the states: one per place, and for
    /// [`When::First`] one more (copy 0) for the beam not yet placed.
    pub fn copies(&self) -> usize {
        self.places.len() + usize::from(self.when == When::First)
    }

    /// The place of copy `c`; the unplaced copy reads as the first place.
    pub fn place_of_copy(&self, c: usize) -> usize {
        match self.when {
            When::First => c.saturating_sub(1),
            When::Any | When::Unknown => c,
        }
    }

    /// Whether the beam's place is to be found out, not chosen.
    pub fn calibrates(&self) -> bool {
        self.when == When::Unknown
    }

    /// The copy a move to place `p` leads to.
    pub fn copy_of_place(&self, p: usize) -> usize {
        p + usize::from(self.when == When::First)
    }
}

/// The classes a calibrated beam's range `[lo, hi]` falls into: cut
/// wherever some state's extent from the beam's wall ends (the beam's
/// reading changes there), neighbours with the same readings in every
/// state merged.
pub fn classes(model: &TrayModel, beam: &Beam, [lo, hi]: [f64; 2]) -> Vec<[f64; 2]> {
    let mut cuts = vec![lo, hi];
    for (x, p) in model.poses.iter().enumerate() {
        let tray = &model.members[model.member_of[x]].tray;
        if let Some((near, far)) = tray.extent(*p, beam.wall) {
            cuts.extend([near, far].into_iter().filter(|d| *d > lo && *d < hi));
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let reads = |near: f64, far: f64| -> Vec<Vec<usize>> {
        let b = Beam {
            near,
            far,
            ..beam.clone()
        };
        (0..model.poses.len())
            .map(|x| beam_readings(&model.members[model.member_of[x]].tray, &b, &model.poses[x]))
            .collect()
    };
    let mut out: Vec<[f64; 2]> = Vec::new();
    let inner = |a: f64, b: f64| {
        let [a, b] = sensed([a, b], [lo, hi]);
        reads(a, b)
    };
    for w in cuts.windows(2) {
        let here = inner(w[0], w[1]);
        match out.last_mut() {
            Some(last) if inner(last[0], last[1]) == here => last[1] = w[1],
            _ => out.push([w[0], w[1]]),
        }
    }
    out
}

/// How far inside a class's cut the beam is taken to lie (mm): at a cut
/// itself some pose's extent ends, and the beam could read either.
pub const CUT_CLEARANCE_MM: f64 = 1e-6;

/// The distances a beam in class `[a, b]` of the range `[lo, hi]` is
/// read at: the class without its cuts (the range's own ends stay).
pub fn sensed([a, b]: [f64; 2], [lo, hi]: [f64; 2]) -> [f64; 2] {
    let a = if a > lo { a + CUT_CLEARANCE_MM } else { a };
    let b = if b < hi { b - CUT_CLEARANCE_MM } else { b };
    [a, b.max(a)]
}

/// `base` with beam `beam` (one of `beams`) at `place`: its readings and
/// their odds in every state.
pub fn at_place(base: &TrayModel, beams: &[Beam], beam: usize, place: [f64; 2]) -> TrayModel {
    let mut m = base.clone();
    let Some(b) = beams.get(beam) else {
        return m;
    };
    let b = Beam {
        near: place[0],
        far: place[1],
        ..b.clone()
    };
    if m.finite.sensors.len() <= beam {
        return m;
    }
    let trays: Vec<&Tray> = m.members.iter().map(|v| &v.tray).collect();
    let consistent: Vec<Vec<usize>> = m
        .poses
        .iter()
        .zip(&m.member_of)
        .map(|(p, v)| beam_readings(trays[*v], &b, p))
        .collect();
    let rows = beam_rows(&trays, &m.member_of, &b, &m.poses, &consistent);
    m.finite.sensors[beam].consistent = consistent;
    if let Some(r) = m.finite.odds.sensors.get_mut(beam) {
        *r = rows;
    }
    m
}

/// One model per copy (`models[c]` built with the beam at copy `c`'s
/// place) as one model over (copy, state), with a move action per place
/// after the tilts (none for a beam to calibrate).
pub fn placed(mut models: Vec<TrayModel>, placement: &Placement) -> TrayModel {
    let copies = models.len();
    let n = models[0].finite.states.len();
    let tilts = models[0].finite.actions.len();
    let shift = |c: usize, v: &[usize]| v.iter().map(|y| c * n + y).collect::<Vec<usize>>();
    let mut out = models.remove(0);
    let rest = models;
    // `B0=22-26/L:S@90.00`: beam 0 at 22 to 26 mm; `B0=?` not yet placed.
    let first_name = |c: usize| -> String {
        let b = placement.beam;
        if placement.when == When::First && c == 0 {
            format!("B{b}=?")
        } else {
            let [lo, hi] = placement.places[placement.place_of_copy(c)];
            format!(
                "B{b}={}-{}",
                crate::ranges::number(lo),
                crate::ranges::number(hi)
            )
        }
    };
    let base_states = out.finite.states.clone();
    out.finite.states = (0..copies)
        .flat_map(|c| {
            let prefix = first_name(c);
            base_states.iter().map(move |s| format!("{prefix}/{s}"))
        })
        .collect();
    if placement.calibrates() {
        calibrated_goals(&mut out, placement, n);
    } else {
        // Goals hold in every placed copy (the robot knows the place).
        let placed_copies: Vec<usize> = (0..copies)
            .filter(|c| !(placement.when == When::First && *c == 0))
            .collect();
        out.finite.goals = out
            .finite
            .goals
            .iter()
            .map(|g| placed_copies.iter().flat_map(|c| shift(*c, g)).collect())
            .collect();
    }
    copy_tilts(&mut out, copies, n, tilts);
    copy_sensors(&mut out, &rest);
    let moves = if placement.calibrates() {
        0
    } else {
        placement.places.len()
    };
    for p in 0..moves {
        let to = placement.copy_of_place(p);
        out.finite.actions.push(FiniteAction {
            name: format!("MOVE-BEAM{} {}", placement.beam, placement.words(p)),
            effect: (0..copies * n).map(|x| vec![to * n + x % n]).collect(),
        });
        out.confusions.push(Vec::new());
    }
    // Moves have one outcome: they have no rows (the uniform default).
    out.finite.odds = Odds {
        defaults: defaults(out.finite.odds.defaults, placement),
        ..out.finite.odds
    };
    out.poses = (0..copies).flat_map(|_| out.poses.clone()).collect();
    out.member_of = (0..copies).flat_map(|_| out.member_of.clone()).collect();
    out.placement = Some(placement.clone());
    out
}

/// Each tilt's effects, odds and confusions repeated in every copy.
fn copy_tilts(out: &mut TrayModel, copies: usize, n: usize, tilts: usize) {
    let shift = |c: usize, v: &[usize]| v.iter().map(|y| c * n + y).collect::<Vec<usize>>();
    for a in 0..tilts {
        let own = out.finite.actions[a].effect.clone();
        let rows = out.finite.odds.actions.get(a).cloned().unwrap_or_default();
        out.finite.actions[a].effect = (0..copies)
            .flat_map(|c| own.iter().map(move |e| shift(c, e)))
            .collect();
        if let Some(r) = out.finite.odds.actions.get_mut(a) {
            *r = (0..copies).flat_map(|_| rows.iter().cloned()).collect();
        }
        let conf: Vec<(usize, Confusion)> = out.confusions[a].clone();
        out.confusions[a] = (0..copies)
            .flat_map(|c| conf.iter().map(move |(x, k)| (c * n + x, *k)))
            .collect();
    }
}

/// Each sensor's readings and odds in every copy: copy 0's are `out`'s
/// own, the others' from `rest`.
fn copy_sensors(out: &mut TrayModel, rest: &[TrayModel]) {
    for (s, sensor) in out.finite.sensors.iter_mut().enumerate() {
        let mut consistent = sensor.consistent.clone();
        let mut rows = out.finite.odds.sensors.get(s).cloned().unwrap_or_default();
        for m in rest {
            consistent.extend(m.finite.sensors[s].consistent.iter().cloned());
            rows.extend(m.finite.odds.sensors.get(s).cloned().unwrap_or_default());
        }
        sensor.consistent = consistent;
        if let Some(r) = out.finite.odds.sensors.get_mut(s) {
            *r = rows;
        }
    }
}

fn defaults(mut d: Vec<String>, placement: &Placement) -> Vec<String> {
    d.push(if placement.calibrates() {
        format!(
            "beam {}'s place: uniform over its range (each class weighed by its width)",
            placement.beam
        )
    } else {
        format!(
            "beam {} moves: certain (the beam is where it is moved, within its place's interval)",
            placement.beam
        )
    });
    d
}

/// For a beam to calibrate: the part starts with the beam in any class
/// (weighed by its width), and each goal is split by class, naming it.
fn calibrated_goals(out: &mut TrayModel, placement: &Placement, n: usize) {
    let starts = out.finite.initial.clone();
    let total: f64 = placement.places.iter().map(|[a, b]| b - a).sum();
    let classes = placement.places.len();
    let mut prior = Vec::new();
    let mut initial = Vec::new();
    for (c, [a, b]) in placement.places.iter().enumerate() {
        let share = if total > 0.0 {
            (b - a) / total
        } else {
            1.0 / classes as f64
        };
        for (k, x) in starts.iter().enumerate() {
            initial.push(c * n + x);
            prior.push(share * out.finite.odds.prior(k, starts.len()));
        }
    }
    out.finite.initial = initial;
    out.finite.odds.prior = prior;
    let (mut goals, mut parts, mut cal) = (Vec::new(), Vec::new(), Vec::new());
    for (g, set) in out.finite.goals.iter().enumerate() {
        for (c, [a, b]) in placement.places.iter().enumerate() {
            goals.push(set.iter().map(|x| c * n + x).collect());
            parts.push(out.goal_parts.get(g).copied().flatten());
            cal.push(Some(Calibration::Beam {
                beam: placement.beam as u16,
                lo_mm: *a as f32,
                hi_mm: *b as f32,
            }));
        }
    }
    out.finite.goals = goals;
    out.goal_parts = parts;
    out.goal_calibrations = cal;
}
