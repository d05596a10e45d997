//! A beam placed by the plan (issue 21): before the first tilt (sensor
//! design) or at any step.

use gwn_domains::part::Part;
use gwn_domains::tray::placement::{Placement, When};
use gwn_domains::tray::several::SetPart;
use gwn_domains::tray::{Goals, SetGoal, TrayDomain, TraySet, TrayTask};
use gwn_planner::belief::Wide;
use gwn_planner::search::{self, Options};
use gwn_planner::strategy::Choice;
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

/// The shipped wrench and its mirror, every beam at `places`.
fn wrench(places: Vec<[f64; 2]>, when: When) -> TraySet {
    let base = shipped("tray-allen-wrench.toml");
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
        goal: Goals::Set(SetGoal::Identify),
        placement: Some(Placement {
            beam: 0,
            places,
            when,
        }),
        confusable: None,
    }
}

fn solve(t: &TraySet) -> (Option<u32>, Option<String>) {
    let m = t.model(true);
    let d = TrayDomain::<Wide>::new(&m);
    let s = search::solve(&d, &Options::default()).unwrap();
    let root = s.strategy().and_then(|st| match &st.nodes[0].choice {
        Choice::Act { action, .. } => Some(m.finite.actions[usize::from(*action)].name.clone()),
        _ => None,
    });
    (s.worst_case(), root)
}

/// The worst case with beam 0 fixed at `place`.
fn fixed(place: [f64; 2]) -> Option<u32> {
    let mut t = wrench(vec![place], When::Any);
    t.placement = None;
    t.base.beams[0].near = place[0];
    t.base.beams[0].far = place[1];
    solve(&t).0
}

#[test]
fn a_beam_placed_first_takes_the_place_with_the_shortest_plan() {
    let (near, far) = ([10.0, 14.0], [22.0, 26.0]);
    let best = [fixed(near), fixed(far)]
        .into_iter()
        .flatten()
        .min()
        .unwrap();
    for places in [vec![near, far], vec![far, near]] {
        let (worst, root) = solve(&wrench(places, When::First));
        // The move is a step: one more than the better place's plan.
        assert_eq!(worst, Some(best + 1));
        assert_eq!(root.as_deref(), Some("MOVE-BEAM0 22 to 26 mm"));
    }
}

#[test]
fn a_beam_moved_at_any_step_does_no_worse_than_staying_or_moving_first() {
    let (near, far) = ([10.0, 14.0], [22.0, 26.0]);
    let (worst, _) = solve(&wrench(vec![near, far], When::Any));
    let stay = fixed(near).unwrap_or(u32::MAX);
    let first = fixed(far).map_or(u32::MAX, |w| w + 1);
    assert!(worst.unwrap() <= stay.min(first));
}

#[test]
fn places_from_which_no_plan_identifies_the_part_leave_none() {
    let (worst, _) = solve(&wrench(vec![[10.0, 14.0], [3.0, 5.0]], When::First));
    assert_eq!(worst, None);
}
