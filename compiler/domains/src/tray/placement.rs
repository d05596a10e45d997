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

use super::mechanics::Confusion;
use super::TrayModel;
use crate::explicit::{FiniteAction, Odds};

/// When a configurable beam may be moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// Once, before the first tilt.
    First,
    /// At any step.
    Any,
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
            When::Any => c,
        }
    }

    /// The copy a move to place `p` leads to.
    pub fn copy_of_place(&self, p: usize) -> usize {
        p + usize::from(self.when == When::First)
    }
}

/// One model per copy (`models[c]` built with the beam at copy `c`'s
/// place) as one model over (copy, state), with a move action per place
/// after the tilts.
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
    for (s, sensor) in out.finite.sensors.iter_mut().enumerate() {
        let mut consistent = sensor.consistent.clone();
        let mut rows = out.finite.odds.sensors.get(s).cloned().unwrap_or_default();
        for m in &rest {
            consistent.extend(m.finite.sensors[s].consistent.iter().cloned());
            rows.extend(m.finite.odds.sensors.get(s).cloned().unwrap_or_default());
        }
        sensor.consistent = consistent;
        if let Some(r) = out.finite.odds.sensors.get_mut(s) {
            *r = rows;
        }
    }
    for p in 0..placement.places.len() {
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

fn defaults(mut d: Vec<String>, placement: &Placement) -> Vec<String> {
    d.push(format!(
        "beam {} moves: certain (the beam is where it is moved, within its place's interval)",
        placement.beam
    ));
    d
}
