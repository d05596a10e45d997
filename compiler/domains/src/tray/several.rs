//! A tray that may hold one of several parts (the paper's section 8: "we
//! simply extend the task state space X to incorporate the additional
//! variables"): the state is (part, pose), each part tilted by its own
//! mechanics, the tilt classes those of every part's critical azimuths
//! together. Goals name the part ([`SetGoal`]): the plan ends knowing which
//! part is in the tray, and (for the combined kinds) its orientation or
//! pose.

use super::placement::{at_place, classes, placed, sensed, Placement, When};
use super::{check, Goals, Member, SetGoal, TrayModel, TrayTask, REGISTRATION};
use crate::explicit;
use crate::part::Part;
use crate::render::Labels;
use crate::report::{Reach, Settings, Validation, Verdict};
use crate::simulate::{Nature, SimError, World};
use crate::task::{PlotError, Registration, ValidateError};
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::{DomainKind, Plan};
use std::borrow::Cow;

/// One part the tray may hold, as planned: the identity it is of and its
/// outline.
#[derive(Clone, Debug)]
pub struct SetPart {
    pub identity: usize,
    pub part: Part,
}

/// A tray task with several parts (or one part that may come mirrored).
#[derive(Clone, Debug)]
pub struct TraySet {
    /// The tray, beams, start walls and rig; `base.part` is the first
    /// part's drawing, `base.goal` unused.
    pub base: TrayTask,
    /// The identities' names, in the order tables number them.
    pub names: Vec<String>,
    /// The parts planned with, each of one identity.
    pub parts: Vec<SetPart>,
    /// [`Goals::One`] for one part (`names` empty), else what of which
    /// part the plan must know.
    pub goal: Goals,
    /// A beam that can be moved, if the file gives one.
    pub placement: Option<Placement>,
    /// Why two identities cannot be told apart, in the parts' terms, when
    /// they are congruent.
    pub confusable: Option<String>,
}

impl TraySet {
    /// Each part's mechanics, named after its identity (`NAME~k` for the
    /// `k`-th of an identity's several outlines).
    pub fn members(&self) -> Vec<Member> {
        let identities = self.parts.iter().map(|p| p.identity + 1).max().unwrap_or(0);
        let mut seen = vec![0usize; identities];
        self.parts
            .iter()
            .map(|p| {
                seen[p.identity] += 1;
                let many = self
                    .parts
                    .iter()
                    .filter(|q| q.identity == p.identity)
                    .count();
                let name = self.names.get(p.identity).cloned().unwrap_or_default();
                let label = if self.names.is_empty() {
                    None
                } else if many > 1 {
                    Some(format!("{name}~{}", seen[p.identity]))
                } else {
                    Some(name.clone())
                };
                let task = TrayTask {
                    part: p.part.clone(),
                    ..self.base.clone()
                };
                Member {
                    label,
                    identity: p.identity,
                    tray: task.mechanics(),
                }
            })
            .collect()
    }

    pub fn model(&self, sensing: bool) -> TrayModel {
        let base = TrayModel::build(
            &self.base,
            self.members(),
            self.names.clone(),
            self.goal,
            sensing,
        );
        let Some(placement) = self.placement(&base) else {
            return base;
        };
        // Without sensing the beams are not in the model: one copy per
        // place still, so that moves and classes stay where tables put them.
        let range = self.placement.as_ref().map_or([0.0; 2], |p| p.places[0]);
        let models = (0..placement.copies())
            .map(|c| {
                let mut place = placement.places[placement.place_of_copy(c)];
                if placement.calibrates() {
                    place = sensed(place, range);
                }
                at_place(&base, &self.base.beams, placement.beam, place)
            })
            .collect();
        placed(models, &placement)
    }

    /// The placement the model uses: the file's, a calibrated beam's range
    /// cut into its classes.
    fn placement(&self, base: &TrayModel) -> Option<Placement> {
        let p = self.placement.as_ref()?;
        if !p.calibrates() {
            return Some(p.clone());
        }
        let beam = self.base.beams.get(p.beam)?;
        Some(Placement {
            places: classes(base, beam, p.places[0]),
            ..p.clone()
        })
    }

    /// Whether the goal asks which part it is.
    pub fn identifies(&self) -> bool {
        matches!(
            self.goal,
            Goals::Set(SetGoal::Identify | SetGoal::IdentifyOrientation | SetGoal::IdentifyPose)
        )
    }

    /// The parts' names as a list in words: `"J", "K" and "L"`.
    fn listed(&self) -> String {
        let quoted: Vec<String> = self.names.iter().map(|n| format!("\"{n}\"")).collect();
        match quoted.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
            _ => quoted.join(""),
        }
    }

    /// Where a table's first move puts a beam placed first, in words.
    fn placed_note(&self, p: &Placement, table: &[u8]) -> Option<String> {
        let wall = self.base.beams.get(p.beam).map_or("?", |b| b.wall.word());
        if p.calibrates() {
            let cuts: Vec<String> = p
                .places
                .iter()
                .skip(1)
                .map(|[a, _]| format!("{a:.2}"))
                .collect();
            return Some(format!(
                "beam {} ({wall}) is calibrated: the plan ends knowing which of {} classes it lies in (cut at {} mm)",
                p.beam,
                p.places.len(),
                cuts.join(", ")
            ));
        }
        let plan = Plan::parse(table).ok()?;
        let Some(gwn_runtime::Node::Act { action, .. }) = plan.node(plan.root()) else {
            return None;
        };
        let Some(gwn_runtime::Action::MoveBeam { distance_mm, .. }) = plan.action(action) else {
            return None;
        };
        let k = (0..p.places.len()).find(|k| p.distance(*k) as f32 == distance_mm)?;
        Some(match p.when {
            When::First => format!(
                "beam {} ({wall}) is placed at {} before the first tilt",
                p.beam,
                p.words(k)
            ),
            When::Any | When::Unknown => {
                format!("beam {} ({wall}) is first moved to {}", p.beam, p.words(k))
            }
        })
    }

    /// Whether the table's identity section says what the model's goals
    /// hold: the parts' names, and for each goal the part every one of
    /// its states is of.
    fn goal_problems(&self, model: &TrayModel, plan: &Plan<'_>) -> Vec<String> {
        let mut out = calibration_problems(model, plan);
        if model.part_names.is_empty() {
            return out;
        }
        let named: Vec<Option<&str>> = (0..plan.part_count()).map(|i| plan.part_name(i)).collect();
        let want: Vec<Option<&str>> = model.part_names.iter().map(|n| Some(n.as_str())).collect();
        if named != want {
            out.push(format!(
                "the table names the parts {named:?}, the task {:?}",
                model.part_names
            ));
        }
        for (g, set) in model.finite.goals.iter().enumerate() {
            let Ok(goal) = u16::try_from(g) else { break };
            let Some(info) = plan.goal_info(goal) else {
                out.push(format!("the table says nothing of goal {g}'s part"));
                continue;
            };
            let name = |i: usize| self.names.get(i).map_or("?", String::as_str);
            for x in set {
                let identity = model.members[model.member_of[*x]].identity;
                if info.part.map(usize::from) != Some(identity) && model.goal_parts[g].is_some() {
                    out.push(format!(
                        "goal {g}'s record names part {} but the goal holds state {} of part \"{}\"",
                        info.part
                            .map_or("none".to_string(), |p| format!("\"{}\"", name(usize::from(p)))),
                        model.finite.states[*x],
                        name(identity)
                    ));
                    break;
                }
            }
            if model.goal_parts[g].is_none() && info.part.is_some() {
                out.push(format!(
                    "goal {g}'s record names a part, but the goal holds every part"
                ));
            }
        }
        out
    }
}

/// Whether each goal record carries the range the model's goal knows its
/// calibrated beam to lie in.
fn calibration_problems(model: &TrayModel, plan: &Plan<'_>) -> Vec<String> {
    let mut out = Vec::new();
    for (g, want) in model.goal_calibrations.iter().enumerate() {
        let Ok(goal) = u16::try_from(g) else { break };
        let got = plan.goal_info(goal).and_then(|i| i.calibration);
        if got != *want {
            out.push(format!(
                "goal {g}'s record calibrates {got:?}, the task's goal {want:?}"
            ));
        }
    }
    out
}

impl TraySet {
    /// The set with every tilt of size `deg` ([`super::tilt`]).
    fn at_tilt(&self, deg: f64) -> TraySet {
        TraySet {
            base: self.base.at_tilt(deg),
            ..self.clone()
        }
    }

    /// The set at the tilt size `plan` was made for ([`TrayTask::for_plan`]).
    pub(crate) fn for_plan(&self, plan: &Plan<'_>) -> Cow<'_, TraySet> {
        match self.base.for_plan(plan) {
            Cow::Owned(b) => Cow::Owned(self.at_tilt(b.tilt_deg)),
            Cow::Borrowed(_) => Cow::Borrowed(self),
        }
    }

    /// Plans the product model at the set's tilt size.
    fn compile_at(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError> {
        let model = self.model(options.sensing);
        let mut c = super::compile_model(&model, options, progress)?;
        if self.names.is_empty() {
            // One part: nothing told apart (a calibration's table names it
            // "part" only because the identity section needs a name).
            c.summary.parts.clear();
        }
        if let (Some(p), Some(table)) = (&model.placement, &c.table) {
            c.summary.notes.extend(self.placed_note(p, table));
        }
        if !c.summary.solvable && self.identifies() {
            let why = c.summary.reason.take().unwrap_or_default();
            c.summary.reason = Some(match &self.confusable {
                Some(reason) => reason.clone(),
                None => format!(
                    "no {} tell parts {} apart from every start pose ({why})",
                    if options.sensing && !self.base.beams.is_empty() {
                        "tilts and beam readings"
                    } else {
                        "tilts"
                    },
                    self.listed()
                ),
            });
        }
        Ok(c)
    }
}

impl crate::task::Task for TraySet {
    fn name(&self) -> &str {
        &self.base.name
    }

    fn registration(&self) -> &'static Registration {
        &REGISTRATION
    }

    /// Plans the product model; identification that cannot be had is
    /// refused with the reason in the parts' terms.
    fn compile(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError> {
        super::tilt::choose(&self.base, |deg| {
            self.at_tilt(deg).compile_at(options, progress)
        })
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        let s = self.for_plan(plan);
        let model = s.model(true);
        let (mut v, reach) = super::verify_model(&model, &s.model(false), &s.base.rig, plan);
        v.add(s.goal_problems(&model, plan));
        (v, reach)
    }

    fn info(&self) -> Option<gwn_planner::info::Info> {
        Some(super::info_model(&self.model(true)))
    }

    fn node_info(&self, plan: &Plan<'_>) -> Option<Vec<explicit::figures::NodeInfo>> {
        let s = self.for_plan(plan);
        let (t, r) = check::resolve_with(&s.model(true), &s.model(false), plan);
        explicit::figures::node_info(&t, &r, plan)
    }
    fn world<'a>(
        &'a self,
        plan: &'a Plan<'a>,
        nature: &'a Nature,
        _trials: usize,
        seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        let s = self.for_plan(plan);
        let model = s.model(true);
        let (t, r) = check::resolve_with(&model, &s.model(false), plan);
        // The CONFUSED state the check adds is of no part.
        let parts = (0..t.states.len())
            .map(|x| {
                let v = model.member_of.get(x)?;
                u8::try_from(model.members[*v].identity).ok()
            })
            .collect();
        // A calibrated beam lies in its copy's class.
        let per = model.poses.len() / model.placement.as_ref().map_or(1, |p| p.copies());
        let ranges = match &model.placement {
            Some(p) if p.calibrates() => (0..t.states.len())
                .map(|x| {
                    p.places
                        .get(x / per)
                        .copied()
                        .filter(|_| x < model.poses.len())
                })
                .collect(),
            _ => Vec::new(),
        };
        Ok(Box::new(
            explicit::sim::FiniteWorld::new(Cow::Owned(t), r, DomainKind::Tray, plan, nature, seed)
                .with_parts(parts)
                .with_ranges(ranges),
        ))
    }

    fn labels(&self, plan: &Plan<'_>) -> Labels {
        let s = self.for_plan(plan);
        let (t, r) = check::resolve_with(&s.model(true), &s.model(false), plan);
        super::labels_of(&t, &r, plan)
    }

    /// The tray, its beams and each part in every start pose, one
    /// drawing per part (`tray.svg`; the plan is not drawn).
    fn plot(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, PlotError> {
        let parts: Vec<(String, TrayTask, TrayModel)> = self
            .members()
            .iter()
            .zip(&self.parts)
            .map(|(m, p)| {
                let task = TrayTask {
                    part: p.part.clone(),
                    ..self.base.clone()
                };
                let model = TrayModel::new(&task, true);
                (
                    m.label.clone().unwrap_or_else(|| "part".into()),
                    task,
                    model,
                )
            })
            .collect();
        let svg = super::plot::trays_svg(&self.base.name, &parts);
        crate::svg::write_files(dir, vec![("tray.svg", svg)]).map_err(PlotError::Write)
    }

    fn validate(
        &self,
        settings: &Settings,
        progress: &mut dyn FnMut(&str, usize, usize),
    ) -> Result<(Validation, &'static str), ValidateError> {
        if settings.random_parts {
            return Err(ValidateError::Refused(
                "--random-parts draws one random part: give a tray task of one part",
            ));
        }
        Ok((
            super::validate::validate_set(self, settings, progress),
            "tilts",
        ))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
