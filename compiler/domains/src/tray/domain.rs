//! The tray domain's game: the finite model's bitsets, with confusing
//! results pruned (section 6) and tray records in the table.

use super::mechanics::{Confusion, WALLS};
use super::placement::When;
use super::TrayModel;
use crate::explicit::FiniteDomain;
use gwn_planner::belief::StateSet;
use gwn_planner::encode::Identities;
use gwn_planner::{Chance, Describe, Encode, Expansion, Game, SubsetPruning, Weighted};
use gwn_runtime::table::GoalInfo;
use gwn_runtime::{Action, Sensor};

/// The tray domain: the finite model's bitsets, with confusing results
/// pruned and tray records in the table.
pub struct TrayDomain<'m, B> {
    pub model: &'m TrayModel,
    inner: FiniteDomain<'m, B>,
    /// States against each wall.
    touching: Vec<B>,
    /// Per action: states with a no-contact, an undecided outcome.
    no_contact: Vec<B>,
    undecided: Vec<B>,
    /// Actions from this index on move a beam ([`super::placement`]).
    tilts: usize,
    /// For a beam placed before the first tilt: the states before it is
    /// placed, from which only the moves lead on.
    unplaced: Option<B>,
}

impl<'m, B: StateSet> TrayDomain<'m, B> {
    pub fn new(model: &'m TrayModel) -> Self {
        let n = model.poses.len();
        let touching = WALLS
            .iter()
            .map(|w| B::from_members(n, (0..n).filter(|i| model.poses[*i].place.touches(*w))))
            .collect();
        let of = |kind: Confusion| -> Vec<B> {
            model
                .confusions
                .iter()
                .map(|c| B::from_members(n, c.iter().filter(|x| x.1 == kind).map(|x| x.0)))
                .collect()
        };
        let unplaced = model
            .placement
            .as_ref()
            .filter(|p| p.when == When::First)
            .map(|p| B::from_members(n, 0..n / p.copies()));
        TrayDomain {
            model,
            tilts: model.azimuths.len(),
            unplaced,
            inner: FiniteDomain::new(&model.finite),
            touching,
            no_contact: of(Confusion::NoContact),
            undecided: of(Confusion::Undecided),
        }
    }
}

/// The kinds of confusing results the tray prunes, as reports name them.
pub const MULTI_WALL: &str = "multi_wall";
pub const NO_CONTACT: &str = "no_contact";
pub const EMPTY: &str = "empty";
pub const UNDECIDED: &str = "undecided";

impl<B: StateSet> Game for TrayDomain<'_, B> {
    type Belief = B;
    type Action = u16;
    type Sensor = u16;

    fn initial(&self) -> B {
        self.inner.initial()
    }

    fn goal(&self, b: &B) -> Option<usize> {
        self.inner.goal(b)
    }

    fn is_subset(&self, a: &B, b: &B) -> bool {
        a.is_subset(b)
    }

    /// Each pruned result is counted under the first kind that applies, in
    /// the order no-contact, undecided, empty, multi-wall.
    fn expand(&self, b: &B, out: &mut Expansion<Self>) {
        let mut inner = Expansion::<FiniteDomain<'_, B>>::default();
        self.inner.expand(b, &mut inner);
        // Before a beam placed first is placed, only its moves; after, none.
        let placing = self.unplaced.as_ref().map(|u| b.is_subset(u));
        for (a, r) in inner.actions.drain(..) {
            let k = usize::from(a);
            if k >= self.tilts {
                if placing != Some(false) {
                    out.push_action(a, r);
                }
                continue;
            }
            if placing == Some(true) {
                continue;
            }
            let kind = if !b.intersection(&self.no_contact[k]).is_empty() {
                NO_CONTACT
            } else if !b.intersection(&self.undecided[k]).is_empty() {
                UNDECIDED
            } else if r.is_empty() {
                EMPTY
            } else if !self.touching.iter().any(|t| r.is_subset(t)) {
                MULTI_WALL
            } else {
                out.push_action(a, r);
                continue;
            };
            out.confusing.add(kind, 1);
        }
        for (s, range) in inner.sensings.drain(..) {
            if placing == Some(true) {
                continue;
            }
            let branches: Vec<(u8, B)> = inner.branches[range].to_vec();
            out.push_sensing(s, branches);
        }
    }

    /// Without beams the actions are monotone, and so is the pruning:
    /// a subset of a usable result's start is never more confusing.
    fn subset_pruning(&self) -> Option<&dyn SubsetPruning<Self>> {
        self.inner.subset_pruning().map(|_| self as _)
    }
}

impl<B: StateSet> SubsetPruning<Self> for TrayDomain<'_, B> {
    fn signature(&self, b: &B) -> u64 {
        b.fold()
    }
}

impl<B: StateSet> Encode for TrayDomain<'_, B> {
    type Frame = ();

    fn frame_after(&self, _: &(), _: &u16) {}

    fn rig_config(&self) -> Vec<u8> {
        self.model.rig.encode().to_vec()
    }

    fn action_record(&self, a: &u16, _: &()) -> Action {
        let k = usize::from(*a);
        match (&self.model.placement, k.checked_sub(self.tilts)) {
            (Some(p), Some(place)) => Action::MoveBeam {
                beam: p.beam as u16,
                distance_mm: p.distance(place) as f32,
            },
            _ => Action::Tilt {
                azimuth: self.model.azimuths[k] as f32,
            },
        }
    }

    /// Each goal's part, for a model of several parts, and each calibrated goal's range.
    fn identities(&self) -> Option<Identities> {
        let m = self.model;
        if m.part_names.is_empty() && m.goal_calibrations.iter().all(Option::is_none) {
            return None;
        }
        // The section names at least one part: a single part's calibration
        // names it "part".
        let parts = if m.part_names.is_empty() {
            vec!["part".to_string()]
        } else {
            m.part_names.clone()
        };
        Some(Identities {
            parts,
            goals: (0..m.finite.goals.len())
                .map(|g| GoalInfo {
                    part: m
                        .goal_parts
                        .get(g)
                        .copied()
                        .flatten()
                        .and_then(|i| u8::try_from(i).ok()),
                    calibration: m.goal_calibrations.get(g).copied().flatten(),
                })
                .collect(),
        })
    }

    fn sensor_record(&self, s: &u16, _: &mut Vec<u8>) -> Sensor {
        Sensor::Beam { index: *s }
    }
}

impl<B: StateSet> Describe for TrayDomain<'_, B> {
    fn describe(&self, b: &B) -> String {
        self.inner.describe(b)
    }

    fn member_names(&self, b: &B) -> Vec<String> {
        self.inner.member_names(b)
    }

    fn action_label(&self, a: &u16) -> String {
        self.inner.action_label(a)
    }

    fn sensor_label(&self, s: &u16) -> String {
        self.inner.sensor_label(s)
    }

    fn reading_label(&self, s: &u16, branch: u8) -> String {
        self.inner.reading_label(s, branch)
    }
}

/// The finite model's odds. Pruning only drops moves, never changes a
/// result, so the inner domain's weighted results have the supports
/// `expand` gives for every move it offers.
impl<B: StateSet> Chance for TrayDomain<'_, B> {
    fn prior(&self) -> Weighted<B> {
        self.inner.prior()
    }

    fn act(&self, w: &Weighted<B>, a: &u16) -> Weighted<B> {
        self.inner.act(w, a)
    }

    fn sense(&self, w: &Weighted<B>, s: &u16, out: &mut Vec<(u8, Weighted<B>)>) {
        self.inner.sense(w, s, out)
    }

    fn goal_mass(&self, w: &Weighted<B>, g: usize) -> f64 {
        self.inner.goal_mass(w, g)
    }

    fn goal_count(&self) -> usize {
        self.inner.goal_count()
    }

    fn defaults(&self) -> Vec<String> {
        self.inner.defaults()
    }
}
