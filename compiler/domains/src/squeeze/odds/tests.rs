//! The squeeze domain's weights against independent computations: a fine
//! grid of orientations pushed through the squeeze function, readings
//! rounded to counts as the controller does, and brute-force plans.

use super::*;
use crate::part::geometry::{random_polygon, Vec2};
use crate::part::Part;
use crate::source::TaskError;
use crate::squeeze::mechanics::{self, width};
use crate::squeeze::prior::Prior;
use crate::squeeze::{SensorSpec, SqueezeTask};
use gwn_planner::objective::Objective;
use gwn_planner::search::Options;
use gwn_planner::stochastic::Search;
use gwn_planner::Describe;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn task(points: Vec<Vec2>, prior: Prior, sensor: Option<SensorSpec>) -> Option<SqueezeTask> {
    let part = Part::new(points, None, None, |m| TaskError {
        file: "test".into(),
        line: 0,
        column: 0,
        message: m,
    })
    .ok()?;
    Some(SqueezeTask {
        name: "test".into(),
        period: mechanics::period(part.symmetry),
        part,
        friction: 0.0,
        sensor,
        prior,
        release: false,
        contact: crate::squeeze::mechanics::Contact::EXACT_WRIST,
    })
}

fn vertices(v: &[(f64, f64)]) -> Vec<Vec2> {
    v.iter().map(|(x, y)| Vec2::new(*x, *y)).collect()
}

/// Relative densities over degrees, as the task file gives them.
type Pieces = Vec<(f64, f64, f64)>;

fn random_pieces(rng: &mut ChaCha8Rng) -> Pieces {
    let mut cuts: Vec<f64> = (0..rng.random_range(0..4))
        .map(|_| f64::from(rng.random_range(1..360u32)))
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut at = 0.0;
    let mut out = Vec::new();
    for c in cuts.into_iter().chain([360.0]) {
        out.push((at, c, [0.0, 0.5, 1.0, 4.0][rng.random_range(0..4)]));
        at = c;
    }
    if out.iter().all(|p| p.2 == 0.0) {
        out[0].2 = 1.0;
    }
    out
}

/// The prior's density at `theta` (radians) folded on `period`, straight
/// from the pieces in degrees.
fn density(pieces: &Pieces, period: f64, theta: f64) -> f64 {
    let total: f64 = pieces.iter().map(|(a, b, d)| (b - a) * d).sum();
    let copies = (std::f64::consts::TAU / period).round() as usize;
    (0..copies)
        .map(|j| {
            let deg = (theta + j as f64 * period).to_degrees().rem_euclid(360.0);
            pieces
                .iter()
                .find(|(a, b, _)| *a <= deg && deg < *b)
                .map_or(0.0, |p| p.2 / total)
        })
        .sum::<f64>()
        * 180.0
        / std::f64::consts::PI
}

/// `(orientation, probability)` on a grid of `n` cells over the period
/// (midpoints, the density at each).
fn grid(pieces: &Pieces, period: f64, n: usize) -> Vec<(f64, f64)> {
    let cell = period / n as f64;
    (0..n)
        .map(|i| {
            let theta = (i as f64 + 0.5) * cell;
            (theta, density(pieces, period, theta) * cell)
        })
        .collect()
}

/// Where one orientation (radians) goes under a squeeze at `alpha`
/// (ticks), by the squeeze function itself, in the result's frame.
fn push(d: &SqueezeDomain<'_>, theta: u32, a: &Squeeze) -> Vec<u32> {
    let x = Arcs::new(vec![CircleArc::point(theta)]);
    d.squeeze
        .apply(&x, a.angle)
        .rotate(a.turn)
        .arcs()
        .iter()
        .map(|m| m.start)
        .collect()
}

fn tick(d: &SqueezeDomain<'_>, theta: f64) -> u32 {
    d.diameter.tick(theta)
}

/// Random frictionless parts, each with a random prior.
fn parts(seed: u64, count: usize) -> Vec<(SqueezeTask, Pieces)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let n = rng.random_range(3..9);
        let pieces = random_pieces(&mut rng);
        let prior = Prior::from_degrees(&pieces).unwrap();
        if let Some(t) = task(random_polygon(n, 30.0, &mut rng), prior, None) {
            out.push((t, pieces));
        }
    }
    out
}

/// A first squeeze's weights against a grid of 200,000 orientations
/// pushed through the squeeze function. A cell is misplaced only where a
/// basin's end or a jump of the density falls inside it, so each
/// outcome's error is at most (its basin ends + the density's jumps,
/// folded) cells of the largest density.
#[test]
fn first_squeeze_weights_match_a_fine_grid() {
    let n = 200_000;
    let mut checked = 0;
    for (t, pieces) in parts(11, 12) {
        let d = SqueezeDomain::for_chance(&t, false);
        if d.chance_refusal().is_some() {
            continue;
        }
        let root = d.prior();
        let cells = grid(&pieces, t.period, n);
        let top = cells.iter().map(|c| c.1).fold(0.0, f64::max);
        let copies = (std::f64::consts::TAU / t.period).round();
        let jumps = pieces.len() as f64 * copies;
        let mut exp = Expansion::default();
        d.expand(&root.support, &mut exp);
        for (a, result) in exp.actions.iter().take(6) {
            let w = d.act(&root, a);
            assert_eq!(&w.support, result, "act's support is the expansion's");
            assert!((w.mass() - 1.0).abs() < 1e-12, "mass {}", w.mass());
            let mut freq = vec![0.0; w.weights.len()];
            for (theta, p) in &cells {
                let to = push(&d, tick(&d, *theta), a);
                for x in &to {
                    let k = member_of(&w.support.arcs, *x).expect("a member holds it");
                    freq[k] += p / to.len() as f64;
                }
            }
            // Each gap's two ends and its unstable maximum.
            let ends = 3.0 * d.squeeze.gaps.len() as f64;
            let bound = (ends + jumps + 2.0) * top;
            for (k, (f, wk)) in freq.iter().zip(&w.weights).enumerate() {
                assert!(
                    (f - wk).abs() <= bound,
                    "member {k}: grid {f} vs weight {wk} (bound {bound})"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
}

/// Two squeezes (the second from the expansion of the first's result, in
/// its turned frame) against the grid pushed twice: the weights follow
/// the frames.
#[test]
fn weights_follow_the_frames_over_two_squeezes() {
    let n = 50_000;
    for (t, pieces) in parts(12, 8) {
        let d = SqueezeDomain::for_chance(&t, false);
        if d.chance_refusal().is_some() {
            continue;
        }
        let root = d.prior();
        let mut exp = Expansion::default();
        d.expand(&root.support, &mut exp);
        let first = exp.actions[exp.actions.len() / 2].0;
        let w1 = d.act(&root, &first);
        let mut exp = Expansion::default();
        d.expand(&w1.support, &mut exp);
        let cells = grid(&pieces, t.period, n);
        let top = cells.iter().map(|c| c.1).fold(0.0, f64::max);
        let bound = (3.0 * d.squeeze.gaps.len() as f64 + 2.0 * pieces.len() as f64 * 4.0) * top;
        for (a, result) in &exp.actions {
            let w2 = d.act(&w1, a);
            assert_eq!(&w2.support, result);
            assert!((w2.mass() - 1.0).abs() < 1e-12);
            assert_eq!(w2.weights.len(), d.member_names(&w2.support).len());
            let mut freq = vec![0.0; w2.weights.len()];
            for (theta, p) in &cells {
                let mid = push(&d, tick(&d, *theta), &first);
                for x in &mid {
                    let to = push(&d, *x, a);
                    for y in &to {
                        let k = member_of(&w2.support.arcs, *y).expect("a member holds it");
                        freq[k] += p / (mid.len() * to.len()) as f64;
                    }
                }
            }
            for (f, wk) in freq.iter().zip(&w2.weights) {
                assert!((f - wk).abs() <= bound, "grid {f} vs weight {wk}");
            }
        }
    }
}

/// The controller's bin for a reading (mm): counts reached, as the
/// runtime compares them with the thresholds' counts.
fn bin_of(edges: &[f64], cpm: f64, reading: f64) -> usize {
    let count = (reading * cpm).round();
    edges.iter().filter(|e| count >= (*e * cpm).round()).count()
}

/// A sensing's split against readings drawn on a grid of the noise window
/// and binned by counts; the branches' supports are the expansion's and
/// their masses add up to the parent's.
#[test]
fn readings_split_weights_as_the_noise_window_falls() {
    let quad = vertices(&[(24.1, 21.2), (-23.6, 26.0), (-25.7, -5.7), (0.9, -29.6)]);
    for (tol, bins) in [(1.0, 4), (0.3, 8), (0.0, 4), (2.5, 16)] {
        let sensor = SensorSpec {
            tolerance_mm: tol,
            bins,
            variable: true,
            counts_per_mm: 1000.0,
        };
        let t = task(quad.clone(), Prior::uniform(), Some(sensor)).unwrap();
        let d = SqueezeDomain::for_chance(&t, true);
        let root = d.prior();
        let mut exp = Expansion::default();
        d.expand(&root.support, &mut exp);
        let w1 = d.act(&root, &exp.actions[0].0);
        let mut exp = Expansion::default();
        d.expand(&w1.support, &mut exp);
        let mut sensed = 0;
        for (a, _) in exp.actions.iter().take(8) {
            let w2 = d.act(&w1, a);
            let mut e2 = Expansion::default();
            d.expand(&w2.support, &mut e2);
            for (s, range) in &e2.sensings {
                let mut out = Vec::new();
                d.sense(&w2, s, &mut out);
                let branches = &e2.branches[range.clone()];
                let got: Vec<(u8, &Belief)> = out.iter().map(|(b, w)| (*b, &w.support)).collect();
                let want: Vec<(u8, &Belief)> = branches.iter().map(|(b, x)| (*b, x)).collect();
                assert_eq!(got, want, "sense's branches are the expansion's");
                let total: f64 = out.iter().map(|(_, w)| w.mass()).sum();
                assert!((total - w2.mass()).abs() < 1e-12);
                let level = &d.levels[usize::from(*s)];
                let jaw = w2.support.jaw.unwrap();
                let samples = 2_000;
                for (m, wm) in w2.support.arcs.arcs().iter().zip(&w2.weights) {
                    let phi = d.diameter.radians(arcs::sub(jaw, m.start));
                    let wd = width(&t.part.hull, phi);
                    let mut freq = vec![0.0; level.bins as usize];
                    for i in 0..samples {
                        let u = if tol > 0.0 {
                            -tol + 2.0 * tol * (i as f64 + 0.5) / samples as f64
                        } else {
                            0.0
                        };
                        freq[bin_of(&level.edges, 1000.0, wd + u)] += wm / samples as f64;
                    }
                    for (bin, w) in &out {
                        let k = member_of(&w.support.arcs, m.start);
                        let got = k.map_or(0.0, |k| w.weights[k]);
                        // A sample is misbinned only next to a bin edge.
                        let bound = 2.0 * wm / samples as f64 + 1e-12;
                        assert!(
                            (got - freq[usize::from(*bin)]).abs() <= bound,
                            "tol {tol} bin {bin}: {got} vs {}",
                            freq[usize::from(*bin)]
                        );
                    }
                }
                sensed += 1;
            }
        }
        assert!(sensed > 0);
    }
}

/// The best success of `k` squeezes from `w`, by trying every sequence of
/// the expansion's squeezes (no memo, no pruning).
fn brute_within(d: &SqueezeDomain<'_>, w: &Weighted<Belief>, k: u32) -> f64 {
    if d.goal(&w.support).is_some() {
        return 1.0;
    }
    let here = d.goal_mass(w, 0) / w.mass();
    if k == 0 {
        return here;
    }
    let mut exp = Expansion::default();
    d.expand(&w.support, &mut exp);
    exp.actions
        .iter()
        .map(|(a, _)| brute_within(d, &d.act(w, a), k - 1))
        .fold(here, f64::max)
}

/// `within:K` by the expectimax against every sequence of squeezes, and
/// no grid of second squeeze angles beats it; under a prior that is not
/// uniform, no grid of first angles either (the first squeeze's angle
/// then matters, see `root_angles`).
#[test]
fn within_k_matches_brute_force_and_no_angle_beats_it() {
    let l = vertices(&[
        (0.0, 0.0),
        (60.0, 0.0),
        (60.0, 20.0),
        (20.0, 20.0),
        (20.0, 50.0),
        (0.0, 50.0),
    ]);
    let tri = vertices(&[(0.0, 0.0), (50.0, 0.0), (12.0, 30.0)]);
    let skew = Prior::from_degrees(&[(0.0, 40.0, 5.0), (40.0, 360.0, 1.0)]).unwrap();
    for (points, prior) in [
        (tri.clone(), Prior::uniform()),
        (l, Prior::uniform()),
        (tri, skew),
    ] {
        let t = task(points, prior, None).unwrap();
        let d = SqueezeDomain::for_chance(&t, false);
        for k in 1..=2 {
            let found = Search::new(&d, &Options::default())
                .solve(Objective::Within(k), k)
                .unwrap()
                .unwrap();
            let brute = brute_within(&d, &d.prior(), k);
            assert!(
                (found.value.success - brute).abs() < 1e-12,
                "within:{k}: {} vs brute force {brute}",
                found.value.success
            );
            let figures = gwn_planner::stochastic::evaluate(&d, &found.strategy, false).unwrap();
            assert!((figures.success - brute).abs() < 1e-12);
        }
        // Grids of angles: the first (only where the prior is given) and
        // the second squeeze's.
        let firsts: Vec<u32> = if t.prior.given {
            (0..360).map(|i| i * (TICKS / 360)).collect()
        } else {
            vec![0]
        };
        let mut best = 0.0f64;
        for alpha in firsts {
            let a = Squeeze {
                angle: alpha,
                turn: arcs::sub(0, alpha),
            };
            let w1 = d.act(&d.prior(), &a);
            for j in 0..2_000u32 {
                let beta = j * (TICKS / 2_000);
                let b = Squeeze {
                    angle: beta,
                    turn: arcs::sub(0, beta),
                };
                let w2 = d.act(&w1, &b);
                best = best.max(d.goal_mass(&w2, 0));
            }
        }
        // The plan's first angle is rounded to a tick: a grid angle may
        // beat it by a tick's worth of the densest prior (2e-7 here) at
        // each basin end.
        let two = brute_within(&d, &d.prior(), 2);
        assert!(best <= two + 1e-5, "a grid angle gives {best} > {two}");
    }
}

/// The best expected steps among plans certain within `r` steps, by
/// trying every strategy (no memo, no pruning); `None` when none is.
fn brute_expected(d: &SqueezeDomain<'_>, w: &Weighted<Belief>, r: u32) -> Option<f64> {
    if d.goal(&w.support).is_some() {
        return Some(0.0);
    }
    if r == 0 {
        return None;
    }
    let mut exp = Expansion::default();
    d.expand(&w.support, &mut exp);
    let mut best: Option<f64> = None;
    let mut keep = |v: f64| best = Some(best.map_or(v, |b: f64| b.min(v)));
    for (a, _) in &exp.actions {
        if let Some(v) = brute_expected(d, &d.act(w, a), r - 1) {
            keep(1.0 + v);
        }
    }
    'sensing: for (s, _) in &exp.sensings {
        let mut out = Vec::new();
        d.sense(w, s, &mut out);
        let mut v = 1.0;
        for (_, b) in &out {
            // A branch of no mass must still be certain.
            let Some(x) = brute_expected(d, b, r - 1) else {
                continue 'sensing;
            };
            if w.mass() > 0.0 {
                v += b.mass() / w.mass() * x;
            }
        }
        keep(v);
    }
    best
}

/// `expected` with sensing, by the expectimax against every strategy of
/// at most four steps on the shipped quadrilateral.
#[test]
fn expected_steps_match_brute_force_with_sensing() {
    let quad = vertices(&[(24.1, 21.2), (-23.6, 26.0), (-25.7, -5.7), (0.9, -29.6)]);
    let sensor = SensorSpec {
        tolerance_mm: 1.0,
        bins: 4,
        variable: false,
        counts_per_mm: 1000.0,
    };
    let t = task(quad, Prior::uniform(), Some(sensor)).unwrap();
    let d = SqueezeDomain::for_chance(&t, true);
    let found = Search::new(&d, &Options::default())
        .solve(Objective::Expected, 4)
        .unwrap()
        .unwrap();
    let brute = brute_expected(&d, &d.prior(), 4).unwrap();
    assert!(
        (found.value.steps - brute).abs() < 1e-12,
        "expected {} vs brute force {brute}",
        found.value.steps
    );
    assert!((found.value.success - 1.0).abs() < 1e-12);
}

/// Friction is refused for the weights, and the notes say which defaults
/// were taken.
#[test]
fn friction_is_refused_and_defaults_are_noted() {
    let tri = vertices(&[(0.0, 0.0), (50.0, 0.0), (12.0, 30.0)]);
    let mut t = task(tri, Prior::uniform(), None).unwrap();
    let d = SqueezeDomain::for_chance(&t, false);
    assert_eq!(d.chance_refusal(), None);
    assert_eq!(d.defaults(), vec![UNIFORM_NOTE.to_string()]);
    t.friction = 0.2;
    let d = SqueezeDomain::for_chance(&t, false);
    assert!(d.chance_refusal().unwrap().contains("friction"));
}

fn shipped(name: &str) -> SqueezeTask {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../plans")
        .join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let src = crate::source::Source {
        file: &path,
        text: &text,
        limit: crate::source::DEFAULT_INPUT_LIMIT,
        deadline: None,
    };
    // The odds model assumes an exact wrist.
    crate::squeeze::SqueezeTask {
        contact: crate::squeeze::mechanics::Contact::EXACT_WRIST,
        ..crate::squeeze::parse(&src).unwrap()
    }
}

/// The orientation (world radians) a sensorless chain of squeezes claims
/// at its end, and the world angles (radians) of its squeezes: the frames
/// followed as the table encoder follows them.
fn world_chain(
    d: &SqueezeDomain<'_>,
    s: &gwn_planner::search::Strategy<SqueezeDomain<'_>>,
) -> (Vec<f64>, f64) {
    use gwn_planner::search::Choice;
    let (mut w, mut frame, mut i) = (d.prior(), 0u32, 0);
    let mut angles = Vec::new();
    loop {
        match &s.nodes[i].choice {
            Choice::Act { action, next } => {
                angles.push(d.diameter.radians(arcs::add(action.angle, frame)));
                w = d.act(&w, action);
                frame = arcs::sub(frame, action.turn);
                i = *next;
            }
            Choice::Hope { .. } | Choice::Done { .. } => {
                let (k, _) = w
                    .weights
                    .iter()
                    .enumerate()
                    .fold(
                        (0, f64::MIN),
                        |b, (k, x)| if *x > b.1 { (k, *x) } else { b },
                    );
                let member = w.support.arcs.arcs()[k].start;
                return (angles, d.diameter.radians(arcs::add(member, frame)));
            }
            _ => panic!("not a sensorless chain"),
        }
    }
}

/// The shipped T-bar, whose certain sensorless plan takes four squeezes:
/// one squeeze leaves it in the orientation claimed with probability
/// 0.4197, two with 0.6349, three with 0.7848, under the uniform prior.
/// The figures hold against brute force and against 20,000 runs of the
/// plans with orientations drawn uniformly and squeezed by
/// [`crate::squeeze::settle`] (which shares no code with the squeeze
/// function): four standard deviations of a binomial frequency, at most
/// 0.014, bound the difference.
#[test]
fn the_t_bar_within_one_and_two_squeezes() {
    let t = shipped("squeeze-t-bar");
    let d = SqueezeDomain::for_chance(&t, false);
    let settler = crate::squeeze::settle::Settler::new(&t.part.hull, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (k, p) in [(1, 0.419730), (2, 0.634889), (3, 0.784841), (4, 1.0)] {
        let found = Search::new(&d, &Options::default())
            .solve(Objective::Within(k), k)
            .unwrap()
            .unwrap();
        let v = found.value.success;
        assert!((v - p).abs() < 5e-7, "within:{k}: {v}");
        assert!((v - brute_within(&d, &d.prior(), k)).abs() < 1e-12);
        let (angles, claim) = world_chain(&d, &found.strategy);
        assert!(angles.len() <= k as usize);
        let runs = 20_000;
        let mut hits = 0;
        for _ in 0..runs {
            let mut theta = rng.random_range(0.0..t.period);
            for a in &angles {
                let outs = settler.settle(a - theta);
                let out = outs[rng.random_range(0..outs.len())];
                theta = mechanics::wrap(a - out, t.period);
            }
            let off = mechanics::wrap(theta - claim, t.period);
            hits += usize::from(off.min(t.period - off) < 1e-6);
        }
        let freq = hits as f64 / runs as f64;
        let sigma = (v * (1.0 - v) / runs as f64).sqrt();
        assert!(
            (freq - v).abs() <= 4.0 * sigma + 1e-9,
            "within:{k}: {freq} in {runs} runs vs {v}"
        );
    }
    // The certain plan: four squeezes, its figures stated.
    let c = crate::squeeze::methods::compile(&t, &Options::default(), &mut |_| {}).unwrap();
    assert_eq!(c.summary.worst_case_steps, Some(4));
    assert_eq!(c.summary.method, "intervals");
    assert!((c.summary.success_probability.unwrap() - 1.0).abs() < 1e-12);
    assert!((c.summary.expected_steps.unwrap() - 4.0).abs() < 1e-12);
    assert_eq!(
        c.summary.probability_defaults,
        vec![UNIFORM_NOTE.to_string()]
    );
}
