//! The squeeze model's departures from the rigid, exact one (issue 22):
//! the shallow-wall rule and the wrist's error, each held to something
//! independent of the planner.

use gwn_domains::part::Part;
use gwn_domains::registry;
use gwn_domains::squeeze::mechanics::{period, Contact, Diameter, SqueezeFn};
use gwn_domains::squeeze::points::PointSqueeze;
use gwn_domains::squeeze::settle::Settler;
use gwn_domains::squeeze::{SqueezeDomain, SqueezeTask};
use gwn_domains::task::Task;
use gwn_planner::search::{solve, Options};
use gwn_runtime::Plan;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn task(part: Part, contact: Contact) -> SqueezeTask {
    SqueezeTask {
        name: "random".into(),
        period: period(part.symmetry),
        part,
        friction: 0.0,
        sensor: None,
        prior: Default::default(),
        release: false,
        contact,
    }
}

/// Random star-shaped parts as `gwn bench` draws them (radius 40 mm).
fn stars(n: usize, count: usize, seed: u64) -> Vec<Part> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        if let Some(p) = Part::random(n, 40.0, &mut rng) {
            out.push(p);
        }
    }
    out
}

fn degrees(e: f64) -> Contact {
    Contact {
        angle_error: e.to_radians(),
        ..Contact::default()
    }
}

/// The point table (from the diameter function's pieces and the shallow
/// rule on them) against the settler (descending the hull's contacts, its
/// walls found on its own), orientation by orientation: the same minima,
/// shallow walls included. Large random stars have many shallow minima.
#[test]
fn the_settler_holds_the_shallow_rule_as_the_model_does() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut checked, mut extra) = (0, 0);
    for (n, seed) in [(8, 1), (30, 2), (300, 3), (3000, 4)] {
        for part in stars(n, 4, seed) {
            let t = task(part, Contact::EXACT_WRIST);
            let d = Diameter::new(&t.part.hull, t.period);
            let f = SqueezeFn::new(&d, 0.0, &t.contact);
            let ps = PointSqueeze::new(&f).expect("frictionless pieces tile");
            let settler = Settler::for_task(&t);
            for _ in 0..400 {
                let phi = rng.random_range(0.0..t.period);
                let tick = d.tick(phi);
                // Skip orientations within a few ticks of a piece's end.
                let near = ps.targets(tick.wrapping_sub(4) & gwn_domains::squeeze::arcs::MASK)
                    != ps.targets(tick)
                    || ps.targets((tick + 4) & gwn_domains::squeeze::arcs::MASK)
                        != ps.targets(tick);
                if near {
                    continue;
                }
                let mut model: Vec<u32> = ps
                    .targets(tick)
                    .iter()
                    .map(|k| ps.minima_ticks()[usize::from(*k)])
                    .collect();
                model.sort_unstable();
                model.dedup();
                let mut points: Vec<u32> = settler.settle(phi).iter().map(|x| d.tick(*x)).collect();
                points.sort_unstable();
                points.dedup();
                let close = model.len() == points.len()
                    && model.iter().zip(&points).all(|(a, b)| {
                        a.abs_diff(*b)
                            .min(gwn_domains::squeeze::arcs::TICKS - a.abs_diff(*b))
                            <= 2
                    });
                assert!(
                    close,
                    "{n}-gon φ {phi}: model {model:?}, settler {points:?}"
                );
                extra += usize::from(model.len() > 1);
                checked += 1;
            }
        }
    }
    assert!(checked > 3000, "{checked}");
    assert!(extra > 100, "only {extra} orientations past a shallow wall");
}

/// With the wrist's error and the shallow rule the relation stays
/// monotone, so the interval method is exact: every frictionless,
/// sensorless plan is proven shortest (its lower bound is its length), at
/// every size, and passes the independent check.
#[test]
fn sensorless_plans_are_proven_shortest_at_every_size() {
    let mut planned = 0;
    for (n, count) in [(10, 6), (100, 4), (1000, 2), (3000, 1)] {
        for (k, part) in stars(n, count, n as u64).into_iter().enumerate() {
            for e in [0.0, 0.1, 0.25, 0.5] {
                let t = task(part.clone(), degrees(e));
                let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
                let s = &c.summary;
                let steps = s.worst_case_steps.expect("a plan");
                assert!(s.proven_shortest, "{n}-gon {k}, E {e}°: not proven");
                assert_eq!(s.lower_bound, Some(steps), "{n}-gon {k}, E {e}°");
                let table = c.table.unwrap();
                let (verdict, _) = t.verify(&Plan::parse(&table).unwrap());
                assert!(verdict.problems.is_empty(), "{:?}", verdict.problems);
                planned += 1;
            }
        }
    }
    assert_eq!(planned, 52);
}

/// The search over sets of minima (exact: every class of squeeze angles
/// of every node) finds plans of the interval method's length, with and
/// without the wrist's error, on small parts.
#[test]
fn the_search_agrees_with_the_interval_method() {
    let mut compared = 0;
    for part in stars(7, 12, 5) {
        for e in [0.0, 0.1, 0.25, 0.5] {
            let t = task(part.clone(), degrees(e));
            let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
            let d = SqueezeDomain::with_sensing(&t, false);
            let options = Options {
                sensing: false,
                ..Options::default()
            };
            let s = solve(&d, &options).unwrap();
            let searched = s.strategy().map(|s| s.worst_case());
            assert_eq!(searched, c.summary.worst_case_steps, "E {e}°");
            compared += 1;
        }
    }
    assert_eq!(compared, 48);
}

/// A plan for an exact wrist fails the check of a wrist that errs (on
/// some part), and a plan for that wrist passes; errors never shorten a
/// plan.
#[test]
fn plans_hold_for_the_wrist_they_are_made_for() {
    let mut failed = 0;
    for part in stars(30, 8, 9) {
        let exact = task(part.clone(), degrees(0.0));
        let erring = task(part, degrees(0.25));
        let a = exact.compile(&Options::default(), &mut |_| {}).unwrap();
        let b = erring.compile(&Options::default(), &mut |_| {}).unwrap();
        let table = a.table.unwrap();
        let (verdict, _) = erring.verify(&Plan::parse(&table).unwrap());
        failed += usize::from(!verdict.problems.is_empty());
        let table = b.table.unwrap();
        let (verdict, _) = erring.verify(&Plan::parse(&table).unwrap());
        assert!(verdict.problems.is_empty(), "{:?}", verdict.problems);
        assert!(b.summary.worst_case_steps >= a.summary.worst_case_steps);
    }
    assert!(failed > 0, "every exact-wrist plan also held at ±0.25°");
}

fn parse(text: &str) -> Result<Box<dyn Task>, String> {
    registry::parse(std::path::Path::new("t.toml"), text).map_err(|e| e.to_string())
}

const TRIANGLE: &str =
    "domain = \"squeeze\"\nname = \"t\"\n\n[part]\nvertices = [[0, 0], [40, 0], [10, 25]]\n";

/// The keys' values are checked, located, and the wrist's error is
/// refused where the model does not hold it.
#[test]
fn bad_contact_keys_are_located() {
    let with = |keys: &str| format!("{TRIANGLE}\n[gripper]\n{keys}\n");
    let e = parse(&with("angle_error_deg = -1")).err().unwrap();
    assert!(
        e.starts_with("t.toml:8:") && e.contains("gripper.angle_error_deg"),
        "{e}"
    );
    let e = parse(&with("angle_error_deg = 7")).err().unwrap();
    assert!(
        e.contains("gripper.angle_error_deg") && e.contains("7") && e.contains('1'),
        "{e}"
    );
    let e = parse(&with("shallow_mm = -0.1")).err().unwrap();
    assert!(e.contains("gripper.shallow_mm"), "{e}");
    assert!(parse(&with("angle_error_deg = 0.2\nshallow_mm = 0.02")).is_ok());
    let mirrored = TRIANGLE.replace("[part]", "[part]\nmirror = true");
    let e = parse(&format!("{mirrored}\n[gripper]\nangle_error_deg = 0.2\n"))
        .err()
        .unwrap();
    assert!(e.contains("exact wrist"), "{e}");
    // The stochastic objectives assume an exact wrist: refused, with why.
    let t = parse(&with("angle_error_deg = 0.1")).unwrap();
    let options = Options {
        objective: gwn_planner::objective::Objective::Expected,
        ..Options::default()
    };
    let e = t.compile(&options, &mut |_| {}).err().unwrap().to_string();
    assert!(e.contains("angle_error_deg"), "{e}");
}

/// `[part] outline = "part.csv"` gives a squeeze task the part its
/// vertices give.
#[test]
fn a_squeeze_part_may_be_a_csv_outline() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.csv"), "# x,y in mm\n0,0\n40,0\n10,25\n").unwrap();
    let path = dir.path().join("t.toml");
    let text = TRIANGLE.replace(
        "vertices = [[0, 0], [40, 0], [10, 25]]",
        "outline = \"p.csv\"",
    );
    std::fs::write(&path, &text).unwrap();
    let from_csv = registry::load(&path).unwrap();
    let a = from_csv.as_any().downcast_ref::<SqueezeTask>().unwrap();
    let b = parse(TRIANGLE).unwrap();
    let b = b.as_any().downcast_ref::<SqueezeTask>().unwrap();
    assert_eq!(a.part.hull, b.part.hull);
}
