//! Several parts in one tray (issue 21): the (part, pose) model plans,
//! verifies and simulates, and names each goal's part.

use gwn_domains::part::Part;
use gwn_domains::task::Task;
use gwn_domains::tray::several::SetPart;
use gwn_domains::tray::{Goals, SetGoal, TraySet, TrayTask};
use gwn_planner::search::Options;
use gwn_runtime::Plan;
use nalgebra::Vector2 as Vec2;
use std::path::Path;

fn shipped(name: &str) -> TrayTask {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(name);
    let task = gwn_domains::registry::load(&path).expect("the shipped task loads");
    task.as_any()
        .downcast_ref::<TrayTask>()
        .expect("a tray task")
        .clone()
}

fn part(points: &[[f64; 2]]) -> Part {
    let points = points.iter().map(|p| Vec2::new(p[0], p[1])).collect();
    Part::new(points, None, None, |m| panic!("{m}")).unwrap()
}

/// The shipped Allen wrench L and its mirror image, the J, the beams
/// moved to 22 to 26 mm from their walls (past the short arm's 20 mm).
fn wrench(goal: SetGoal) -> TraySet {
    let mut base = shipped("tray-allen-wrench.toml");
    for b in &mut base.beams {
        (b.near, b.far) = (22.0, 26.0);
    }
    let l: Vec<[f64; 2]> = base.part.vertices.iter().map(|v| [v.x, v.y]).collect();
    let j: Vec<[f64; 2]> = l.iter().map(|v| [-v[0], v[1]]).collect();
    TraySet {
        parts: vec![
            SetPart {
                identity: 0,
                part: part(&l),
            },
            SetPart {
                identity: 1,
                part: part(&j),
            },
        ],
        names: vec!["L".into(), "J".into()],
        base,
        goal: Goals::Set(goal),
        placement: None,
        confusable: None,
    }
}

fn plan(t: &TraySet) -> Vec<u8> {
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(c.summary.solvable, "{:?}", c.summary.reason);
    c.table.unwrap()
}

#[test]
fn the_wrench_and_its_mirror_are_told_apart_and_the_plan_verifies() {
    let t = wrench(SetGoal::IdentifyOrientation);
    let model = t.model(true);
    let one = shipped("tray-allen-wrench.toml");
    let single = gwn_domains::tray::TrayModel::new(&one, true);
    // Twice the poses, or about: the mirror's poses are its own.
    assert!(model.poses.len() >= single.poses.len());
    assert!(model.finite.states.iter().any(|s| s.starts_with("J:")));
    assert!(model.finite.states.iter().any(|s| s.starts_with("L:")));
    for (g, set) in model.finite.goals.iter().enumerate() {
        let part = model.goal_parts[g].expect("every goal names its part");
        assert!(set
            .iter()
            .all(|x| model.members[model.member_of[*x]].identity == part));
    }
    let table = plan(&t);
    let p = Plan::parse(&table).unwrap();
    let (v, _) = t.verify(&p);
    assert!(v.ok, "{:?}", v.problems);
}

/// Beams read how far the part reaches from their walls, the same for a
/// pose and its mirror image in the same corner: at 10 to 14 mm, inside
/// both arms, the tilts never make the two differ.
#[test]
fn the_shipped_beams_cannot_tell_the_wrench_from_its_mirror() {
    let mut t = wrench(SetGoal::Identify);
    t.base.beams = shipped("tray-allen-wrench.toml").beams;
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(!c.summary.solvable);
    let why = c.summary.reason.unwrap();
    assert!(
        why.starts_with("no tilts and beam readings tell parts \"L\" and \"J\" apart"),
        "{why}"
    );
    // Without identifying, the same beams bring either part to a pose.
    t.goal = Goals::Set(SetGoal::Pose);
    plan(&t);
}

#[test]
fn identifying_the_same_part_twice_is_refused_in_the_parts_terms() {
    let mut t = wrench(SetGoal::Identify);
    let l = t.parts[0].part.clone();
    t.parts[1].part = l;
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(!c.summary.solvable);
    let why = c.summary.reason.unwrap();
    assert!(why.contains("\"L\" and \"J\""), "{why}");
}

/// A table whose goal records name the other part fails verify, though
/// every run still ends in a goal state: the controller would report the
/// wrong wrench.
#[test]
fn goal_records_naming_the_wrong_part_fail_verify() {
    use gwn_planner::encode::{regoal_identified, Identities};
    use gwn_runtime::table::GoalInfo;
    let t = wrench(SetGoal::IdentifyOrientation);
    let table = plan(&t);
    let p = Plan::parse(&table).unwrap();
    let goals = usize::from(p.goal_count());
    let swapped = Identities {
        parts: t.names.clone(),
        goals: (0..goals)
            .map(|g| GoalInfo {
                part: p.goal_info(g as u16).and_then(|i| i.part).map(|k| 1 - k),
                calibration: None,
            })
            .collect(),
    };
    let rig = p.rig_config().to_vec();
    let bad = regoal_identified(&table, |_, g| g, goals, &rig, Some(&swapped)).unwrap();
    let (v, _) = t.verify(&Plan::parse(&bad).unwrap());
    assert!(!v.ok);
    assert!(
        v.problems
            .iter()
            .any(|m| m.contains("record names part \"J\"")),
        "{:?}",
        v.problems
    );
}

/// The shipped calibration plan verifies, and with its goal records'
/// ranges shifted it does not.
#[test]
fn goal_records_with_another_calibration_fail_verify() {
    use gwn_planner::encode::{regoal_identified, Identities};
    use gwn_runtime::table::{Calibration, GoalInfo};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans");
    let task = gwn_domains::registry::load(&dir.join("tray-beam-calibrate.toml")).unwrap();
    let table = std::fs::read(dir.join("tray-beam-calibrate.gwn")).unwrap();
    let p = Plan::parse(&table).unwrap();
    assert!(task.verify(&p).0.ok);
    let goals = usize::from(p.goal_count());
    let shifted = Identities {
        parts: vec!["part".into()],
        goals: (0..goals)
            .map(|g| GoalInfo {
                part: None,
                calibration: p
                    .goal_info(g as u16)
                    .and_then(|i| i.calibration)
                    .map(|c| match c {
                        Calibration::Beam { beam, lo_mm, hi_mm } => Calibration::Beam {
                            beam,
                            lo_mm: lo_mm + 1.0,
                            hi_mm: hi_mm + 1.0,
                        },
                        other => other,
                    }),
            })
            .collect(),
    };
    let rig = p.rig_config().to_vec();
    let bad = regoal_identified(&table, |_, g| g, goals, &rig, Some(&shifted)).unwrap();
    let (v, _) = task.verify(&Plan::parse(&bad).unwrap());
    assert!(!v.ok);
    assert!(
        v.problems.iter().any(|m| m.contains("calibrates")),
        "{:?}",
        v.problems
    );
}
