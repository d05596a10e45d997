//! The squeeze domain: mechanics against the paper, the exact planner
//! against a naive search, and sensing against no sensing.

mod common;

use common::compile;
use gwn_domains::part::geometry::{random_polygon, Vec2};
use gwn_domains::part::Part;
use gwn_domains::simulate::Nature;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::arcs::{self, Arcs, SLACK};
use gwn_domains::squeeze::mechanics::{self, wrap};
use gwn_domains::squeeze::settle;
use gwn_domains::squeeze::{SensorSpec, SqueezeDomain, SqueezeTask};
use gwn_domains::task::Task;
use gwn_planner::search::{solve, Options};
use gwn_runtime::Plan;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn task(points: Vec<Vec2>, friction: f64, sensor: Option<SensorSpec>) -> SqueezeTask {
    let part = Part::new(points, None, None, |m| TaskError {
        file: "test".into(),
        line: 0,
        column: 0,
        message: m,
    })
    .unwrap();
    SqueezeTask {
        name: "test".into(),
        period: mechanics::period(part.symmetry),
        part,
        friction,
        sensor,
        prior: Default::default(),
        release: false,
        contact: gwn_domains::squeeze::mechanics::Contact::default(),
    }
}

fn rectangle() -> Vec<Vec2> {
    vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(40.0, 0.0),
        Vec2::new(40.0, 20.0),
        Vec2::new(0.0, 20.0),
    ]
}

fn random_part(n: usize, seed: u64) -> Vec<Vec2> {
    random_polygon(n, 40.0, &mut ChaCha8Rng::seed_from_u64(seed))
}

fn depth(t: &SqueezeTask) -> Option<u32> {
    let d = SqueezeDomain::new(t);
    solve(&d, &Options::default()).unwrap().worst_case()
}

/// The paper's check: one squeeze of a rectangle of unknown orientation,
/// with friction, leaves four aligned orientations and four cocked
/// intervals on the full circle: two and two modulo π.
#[test]
fn rectangle_with_friction_ends_aligned_or_cocked() {
    let t = task(rectangle(), 0.2, None);
    assert_eq!(t.part.symmetry, 2);
    assert!((t.period - std::f64::consts::PI).abs() < 1e-12);
    let d = SqueezeDomain::new(&t);
    let after = d.squeeze.apply(&Arcs::full(), 0);
    let points: Vec<_> = after.arcs().iter().filter(|a| a.len <= SLACK).collect();
    let cocked: Vec<_> = after.arcs().iter().filter(|a| a.len > SLACK).collect();
    assert_eq!((points.len(), cocked.len()), (2, 2), "{after:?}");
    // Aligned: the part's edges flush with the jaws (θ = 0 and 90°).
    let deg = |t: u32| d.degrees(t);
    let mut aligned: Vec<f64> = points.iter().map(|a| deg(a.start)).collect();
    aligned.sort_by(f64::total_cmp);
    assert!(aligned[0].abs() < 1e-4 || (aligned[0] - 180.0).abs() < 1e-4);
    assert!((aligned[1] - 90.0).abs() < 1e-4, "{aligned:?}");
    // Cocked: within atan(0.2) of a diagonal (26.57° from the long side).
    let cone = 0.2f64.atan().to_degrees();
    let diagonal = 0.5f64.atan().to_degrees();
    for a in cocked {
        let width = a.len as f64 / arcs::TICKS as f64 * 180.0;
        assert!((width - 2.0 * cone).abs() < 0.01, "cocked arc {width}°");
        let centre = deg(arcs::add(a.start, a.len / 2));
        let off = [diagonal, 180.0 - diagonal]
            .iter()
            .map(|c| (centre - c).abs())
            .fold(f64::MAX, f64::min);
        assert!(off < 0.01, "cocked arc centred at {centre}°");
    }
    // Without friction only the two aligned orientations remain.
    let t0 = task(rectangle(), 0.0, None);
    let d0 = SqueezeDomain::new(&t0);
    assert_eq!(d0.squeeze.apply(&Arcs::full(), 0).arcs().len(), 2);
}

/// The squeeze function on arcs agrees with following single orientations
/// through the contact geometry.
#[test]
fn squeeze_function_matches_pointwise_settling() {
    let mut checked = 0;
    for seed in 0..40 {
        for friction in [0.0, 0.3] {
            let t = task(random_part(3 + seed as usize % 8, seed), friction, None);
            let d = SqueezeDomain::new(&t);
            for k in 0..50 {
                let theta = (k as f64 + 0.37) / 50.0 * t.period;
                let phi = -theta;
                let here = settle::settle(&t.part.hull, friction, phi);
                let near = [-1e-5, 1e-5].map(|e| settle::settle(&t.part.hull, friction, phi + e));
                let stable = near.iter().all(|n| {
                    n.len() == here.len() && n.iter().zip(&here).all(|(a, b)| (a - b).abs() < 1e-3)
                });
                if !stable {
                    continue;
                }
                let x = Arcs::new(vec![arcs::CircleArc::point(d.diameter.tick(theta))]);
                let result = d.squeeze.apply(&x, 0);
                for phi_end in &here {
                    let expect = d.diameter.tick(wrap(-phi_end, t.period));
                    let hit = result.arcs().iter().any(|a| a.contains(expect, 8));
                    assert!(hit, "seed {seed} μ {friction} θ {theta}: settle gives {expect}, arcs {result:?}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 3000, "{checked}");
}

/// Naive exhaustive search for the shortest sensorless plan, frictionless:
/// orientations as plain numbers, squeezes on a fine grid of angles, each
/// outcome from pointwise settling, angles near a discontinuity skipped.
fn naive_sensorless(t: &SqueezeTask, grid: usize, limit: u32) -> Option<u32> {
    let p = t.period;
    let hull = &t.part.hull;
    let cluster = |mut v: Vec<f64>| {
        v.iter_mut().for_each(|x| *x = wrap(*x, p));
        v.sort_by(f64::total_cmp);
        let mut out: Vec<f64> = Vec::new();
        for x in v {
            if out.last().is_none_or(|l| x - l > 1e-6) {
                out.push(x);
            }
        }
        if out.len() > 1 && out[0] + p - out[out.len() - 1] <= 1e-6 {
            out.pop();
        }
        out
    };
    // Up to rotation: the lexicographically least list of offsets.
    let canon = |s: &[f64]| {
        (0..s.len())
            .map(|i| {
                s.iter()
                    .map(|x| (wrap(x - s[i], p) * 1e6).round() as i64)
                    .collect::<std::collections::BTreeSet<_>>()
            })
            .min()
            .unwrap_or_default()
    };
    let first: Vec<f64> = (0..4000)
        .flat_map(|i| {
            let theta = i as f64 / 4000.0 * p;
            settle::settle(hull, 0.0, -theta)
                .into_iter()
                .map(|phi| -phi)
        })
        .collect();
    let first = cluster(first);
    if first.len() == 1 {
        return Some(1);
    }
    let mut frontier = vec![first];
    let mut seen = std::collections::HashSet::new();
    for depth in 1..limit {
        let mut next = Vec::new();
        for s in &frontier {
            for g in 0..grid {
                let alpha = (g as f64 + 0.5) / grid as f64 * p;
                let mut out = Vec::new();
                let mut clean = true;
                for x in s {
                    let here = settle::settle(hull, 0.0, alpha - x);
                    for e in [-1e-4, 1e-4] {
                        let there = settle::settle(hull, 0.0, alpha - x + e);
                        if there.len() != here.len()
                            || there.iter().zip(&here).any(|(a, b)| (a - b).abs() > 1e-3)
                        {
                            clean = false;
                        }
                    }
                    out.extend(here.into_iter().map(|phi| alpha - phi));
                }
                if !clean {
                    continue;
                }
                let r = cluster(out);
                if r.len() == 1 {
                    return Some(depth + 1);
                }
                if seen.insert(canon(&r)) {
                    next.push(r);
                }
            }
        }
        frontier = next;
    }
    None
}

#[test]
fn sensorless_plans_are_never_longer_than_a_naive_search() {
    let (mut equal, mut total) = (0, 0);
    for seed in 0..24u64 {
        let t = task(random_part(3 + seed as usize % 4, 100 + seed), 0.0, None);
        let exact = depth(&t).expect("every polygon can be oriented without sensors");
        let naive = naive_sensorless(&t, 360, 8).expect("naive search found a plan");
        assert!(exact <= naive, "seed {seed}: exact {exact} > naive {naive}");
        equal += usize::from(exact == naive);
        total += 1;
    }
    eprintln!("exact planner as short as the naive search in {equal} of {total} parts");
    assert!(equal * 10 >= total * 8);
}

#[test]
fn sensing_never_lengthens_plans() {
    for seed in 0..20u64 {
        let points = random_part(3 + seed as usize % 6, 200 + seed);
        let blind = depth(&task(points.clone(), 0.0, None)).unwrap();
        for bins in [2, 4, 16] {
            let spec = SensorSpec {
                tolerance_mm: 1.0,
                bins,
                variable: false,
                counts_per_mm: 1000.0,
            };
            let seeing = depth(&task(points.clone(), 0.0, Some(spec))).unwrap();
            assert!(
                seeing <= blind,
                "seed {seed}, {bins} bins: {seeing} > {blind}"
            );
        }
    }
}

/// The shipped sensing part: a coarse 4-bin sensor shortens its plan.
#[test]
fn coarse_sensing_shortens_the_shipped_part() {
    let t: SqueezeTask = common::load_as("squeeze-sensing.toml");
    assert_eq!(t.sensor.as_ref().map(|s| s.bins), Some(4));
    let seeing = depth(&t).unwrap();
    let blind = solve(&SqueezeDomain::with_sensing(&t, false), &Options::default())
        .unwrap()
        .worst_case()
        .unwrap();
    assert!(seeing < blind, "sensing {seeing}, blind {blind}");
}

/// Plans for random parts pass the pointwise verifier and the simulator,
/// with and without friction and sensing.
#[test]
fn random_plans_verify_and_simulate() {
    for seed in 0..12u64 {
        // Friction searches are costly: keep those parts small.
        let friction = [0.0, 0.25][seed as usize % 2];
        let sensor = (seed % 3 == 0).then_some(SensorSpec {
            tolerance_mm: 0.5,
            bins: 8,
            variable: seed % 2 == 0,
            counts_per_mm: 1000.0,
        });
        let n = if friction > 0.0 {
            3 + seed as usize % 2
        } else {
            3 + seed as usize % 5
        };
        let t = task(random_part(n, 300 + seed), friction, sensor);
        let c = compile(&t, &Options::default());
        let bytes = c.table.expect("solvable");
        let plan = Plan::parse(&bytes).unwrap();
        let (v, _) = t.verify(&plan);
        assert!(v.ok, "seed {seed}: {:?}", v.problems);
        assert_eq!(
            Some(v.worst_case_steps),
            c.summary.worst_case_steps,
            "seed {seed}"
        );
        for nature in [Nature::Random, Nature::Adversarial] {
            let r = t.simulate(&plan, &nature, 100, seed).unwrap();
            assert_eq!(r.successes, 100, "seed {seed}: {:?}", r.first_failure);
        }
    }
}

/// A small, fast run of `gwn validate --physics`: rapier2d agrees with the
/// model and executes the compiled plan as promised.
#[test]
fn physics_agrees_on_a_small_sample() {
    use gwn_domains::report::Settings;
    use gwn_domains::squeeze::validate::validate_squeeze;
    let t = task(rectangle(), 0.0, None);
    let s = Settings {
        cases: 40,
        random_parts: false,
        plan_trials: 8,
        seed: 3,
        ..Settings::default()
    };
    let v = validate_squeeze(&t, &s, &mut |_, _, _| {});
    assert!(v.agreement >= 0.95, "{:?}", v.disagreements);
    assert_eq!(v.plan_success, Some(1.0), "{:?}", v.plan_failures);
    let s = Settings {
        random_parts: true,
        ..s
    };
    let v = validate_squeeze(&task(rectangle(), 0.3, None), &s, &mut |_, _, _| {});
    // The README's figures: 98.7% at μ = 0.2, 99.8% at 0.5.
    assert!(v.agreement >= 0.95, "{:?}", v.disagreements);
    assert_eq!(v.abstained, 0);
}

#[test]
fn plots_are_written() {
    let t = common::load("squeeze-sensing.toml");
    let dir = tempfile::tempdir().unwrap();
    let files = t.plot(dir.path()).unwrap();
    assert_eq!(files.len(), 4);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{}",
            f.display()
        );
    }
}

/// `[goal] release = true`: the plan ends by opening the jaws, one step
/// more, and still verifies and simulates.
#[test]
fn a_released_part_ends_with_open() {
    use gwn_runtime::{Action, Node};
    let text = std::fs::read_to_string(common::plans_dir().join("squeeze-triangle.toml")).unwrap();
    let text = text.replace("[goal]", "[goal]\nrelease = true");
    assert!(
        text.contains("release = true"),
        "the shipped task has a [goal] section"
    );
    let released =
        gwn_domains::registry::parse(std::path::Path::new("released.toml"), &text).unwrap();
    let grasped = common::load("squeeze-triangle.toml");
    let a = compile(&*grasped, &Options::default());
    let b = compile(&*released, &Options::default());
    let (da, db) = (
        a.summary.worst_case_steps.unwrap(),
        b.summary.worst_case_steps.unwrap(),
    );
    assert_eq!(db, da + 1);
    let bytes = b.table.unwrap();
    let plan = Plan::parse(&bytes).unwrap();
    assert_eq!(plan.max_depth(), db);
    // Every Done is reached through OPEN.
    let opens = (0..plan.node_count())
        .filter_map(|i| match plan.node(i) {
            Some(Node::Act { action, next }) => Some((plan.action(action), plan.node(next))),
            _ => None,
        })
        .filter(|(a, n)| *a == Some(Action::Open) && matches!(n, Some(Node::Done { .. })))
        .count();
    let dones = (0..plan.node_count())
        .filter(|i| matches!(plan.node(*i), Some(Node::Done { .. })))
        .count();
    assert!(opens >= 1 && opens == dones);
    let (verdict, _) = released.verify(&plan);
    assert!(verdict.ok, "{:?}", verdict.problems);
    assert_eq!(verdict.worst_case_steps, db);
    let report = released
        .simulate(&plan, &Nature::Adversarial, 10, 3)
        .unwrap();
    assert_eq!(report.successes, 10, "{:?}", report.first_failure);
}

/// The settling model's support lookup (a binary search over the hull's
/// edge normals) against a scan of every vertex.
#[test]
fn the_support_lookup_agrees_with_a_scan() {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for n in [3, 5, 10, 40, 200] {
        let t = task(random_part(n, n as u64 + 7), 0.0, None);
        let hull = &t.part.hull;
        let s = settle::Settler::new(hull, 0.0);
        for _ in 0..2000 {
            let phi: f64 = rng.random_range(-10.0..10.0);
            let u = Vec2::new(phi.cos(), phi.sin());
            let best = hull.iter().map(|v| v.dot(&u)).fold(f64::MIN, f64::max);
            let got = hull[s.farthest(phi)].dot(&u);
            assert!(best - got < 1e-9, "n {n} phi {phi}: {got} < {best}");
        }
    }
}
