use super::super::mechanics::{gravity, Place, Pose};
use super::super::{TrayModel, TrayTask, TILT_SLACK};
use crate::explicit::FiniteTask;
use std::f64::consts::TAU;
use std::path::Path;

/// The shipped tray tasks and the generator's default (four beams).
fn tasks() -> Vec<TrayTask> {
    let plans = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans");
    let mut out = vec![super::super::batch::default_tray().unwrap()];
    for name in ["triangle", "rectangle", "allen-wrench", "trapezoid"] {
        let path = plans.join(format!("tray-{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let src = crate::source::Source {
            file: &path,
            text: &text,
            limit: 1 << 20,
            deadline: None,
        };
        out.push(super::super::parse(&src).unwrap());
    }
    out
}

fn assert_distribution(p: &[f64], listed: usize, what: &str) {
    assert_eq!(p.len(), listed, "{what}: one probability per outcome");
    assert!(p.iter().all(|v| (0.0..=1.0).contains(v)), "{what}: {p:?}");
    if listed > 0 {
        let sum: f64 = p.iter().sum();
        assert!((sum - 1.0).abs() < 1e-9, "{what}: sums to {sum}");
    }
}

fn check_sums(f: &FiniteTask) {
    for (a, (odds, action)) in f.odds.actions.iter().zip(&f.actions).enumerate() {
        for (x, (p, e)) in odds.iter().zip(&action.effect).enumerate() {
            assert_distribution(p, e.len(), &format!("{}: action {a} in {x}", f.name));
        }
    }
    for (s, (odds, sensor)) in f.odds.sensors.iter().zip(&f.sensors).enumerate() {
        for (x, (p, c)) in odds.iter().zip(&sensor.consistent).enumerate() {
            assert_eq!(c.is_empty(), p.is_empty());
            assert_distribution(p, c.len(), &format!("{}: beam {s} in {x}", f.name));
        }
    }
}

#[test]
fn every_action_and_beam_has_a_distribution_over_its_listed_outcomes() {
    for t in tasks() {
        for sensing in [true, false] {
            let m = TrayModel::new(&t, sensing);
            let f = &m.finite;
            assert_eq!(f.odds.actions.len(), f.actions.len());
            assert_eq!(f.odds.sensors.len(), f.sensors.len());
            assert_eq!(f.sensors.is_empty(), !sensing || t.beams.is_empty());
            check_sums(f);
            assert!(f.odds.prior.is_empty(), "uniform, said so");
            assert!(f.odds.defaults[0].contains(&format!("{} stable poses", f.initial.len())));
        }
    }
}

/// The index of model pose `p`.
fn index(m: &TrayModel, p: &Pose) -> usize {
    let theta = m.tray.normalize(p.theta);
    m.poses
        .iter()
        .position(|q| q.place == p.place && m.tray.same(q.theta, theta))
        .expect("the model's closure holds every outcome")
}

/// Where a tilt at `az` takes state `x`, weighed as the odds assume: a
/// crossing from a wall by the share of places reaching each wall ahead,
/// several outcomes otherwise evenly; nothing where the model cannot tell.
fn weights(m: &TrayModel, x: usize, az: f64) -> Vec<(usize, f64)> {
    let (p, u) = (m.poses[x], gravity(az));
    if let Place::Mid(w) = p.place {
        if u.dot(&w.out()) < 0.0 {
            let Ok(ahead) = m.tray.crossing(w, p.theta, u) else {
                return Vec::new();
            };
            let mut out = Vec::new();
            for (share, to) in ahead {
                for q in &to {
                    out.push((index(m, q), share / to.len() as f64));
                }
            }
            return out;
        }
    }
    let Ok(to) = m.tray.tilt(p, u) else {
        return Vec::new();
    };
    to.iter()
        .map(|q| (index(m, q), 1.0 / to.len() as f64))
        .collect()
}

/// Cells of the grid over each tilt's window.
const CELLS: usize = 2000;

/// The odds against the mechanics itself, sampled: a midpoint grid of
/// [`CELLS`] azimuths over each tilt's window, each run through
/// `Tray::tilt` and tallied (a crossing's outcomes by their shares, as
/// the odds weigh them). Within a critical-free stretch the outcome is
/// constant, so only a cell holding a critical azimuth can be misassigned,
/// by at most its own width: an outcome's frequency is within `b / CELLS`
/// of its measure, `b` the critical azimuths in the window. A crossing's
/// shares vary smoothly over a cell, by less than the cell's width times
/// their slope, the tolerance's `1e-4` (the model's quadrature is far
/// closer).
#[test]
fn tilt_odds_match_the_frequencies_of_a_fine_grid_of_azimuths() {
    let mut compared = 0;
    for t in tasks() {
        let m = TrayModel::new(&t, true);
        let critical = m.tray.critical(&m.poses);
        for (a, psi) in m.azimuths.iter().enumerate() {
            let inside = critical
                .iter()
                .filter(|c| {
                    let d = (*c - psi).rem_euclid(TAU);
                    d.min(TAU - d) < TILT_SLACK
                })
                .count();
            let tol = inside as f64 / CELLS as f64 + 1e-4;
            for (x, effect) in m.finite.actions[a].effect.iter().enumerate() {
                if effect.is_empty() {
                    continue;
                }
                let mut freq = vec![0.0; effect.len()];
                for k in 0..CELLS {
                    let az = psi - TILT_SLACK + (k as f64 + 0.5) * 2.0 * TILT_SLACK / CELLS as f64;
                    for (y, w) in weights(&m, x, az) {
                        let j = effect.binary_search(&y).expect("within the widened effect");
                        freq[j] += w / CELLS as f64;
                    }
                }
                let odds = &m.finite.odds.actions[a][x];
                for (f, p) in freq.iter().zip(odds) {
                    assert!(
                        (f - p).abs() <= tol,
                        "{}: tilt {psi} from {x}: grid {freq:?}, odds {odds:?} (tolerance {tol})",
                        t.name
                    );
                }
                compared += 1;
            }
        }
    }
    assert!(compared > 100, "{compared} rows compared");
}

/// Beams against their own definition, sampled: distances on a midpoint
/// grid over the beam's interval, broken where the part's extent holds
/// the distance. Only the two cells holding the extent's ends can be
/// misassigned, so the frequency is within 2 / cells of the odds. A part
/// at an unknown place along a perpendicular wall: a grid over places too
/// ([`loose_grid`]).
#[test]
fn beam_odds_match_the_frequencies_of_a_grid_of_distances() {
    let cells = 4000;
    let (mut uncertain, mut loose) = (0, 0);
    for t in tasks() {
        let m = TrayModel::new(&t, true);
        for (s, b) in t.beams.iter().enumerate() {
            for (x, p) in m.poses.iter().enumerate() {
                let listed = &m.finite.sensors[s].consistent[x];
                let odds = &m.finite.odds.sensors[s][x];
                let Some((near, far)) = m.tray.extent(*p, b.wall) else {
                    let (depth, room) = m.tray.loose_extent(*p, b.wall).unwrap();
                    let broken = loose_grid(b, depth, room);
                    assert!(
                        (broken - odds[0]).abs() <= 4.0 / LOOSE as f64,
                        "{broken} vs {odds:?}"
                    );
                    loose += 1;
                    continue;
                };
                let broken = (0..cells)
                    .map(|k| b.near + (k as f64 + 0.5) * (b.far - b.near) / cells as f64)
                    .filter(|d| near <= *d && *d <= far)
                    .count() as f64
                    / cells as f64;
                for (r, q) in listed.iter().zip(odds) {
                    let f = if *r == 0 { broken } else { 1.0 - broken };
                    assert!(
                        (f - q).abs() <= 2.0 / cells as f64,
                        "{}: {f} vs {q}",
                        t.name
                    );
                }
                uncertain += usize::from(listed.len() == 2);
            }
        }
    }
    assert!(uncertain > 0, "some pose leaves a beam uncertain");
    assert!(
        loose > 0,
        "some part lies across a beam at an unknown place"
    );
}

/// Cells each way of the grid over places and beam distances.
const LOOSE: usize = 600;

/// The broken share of a `LOOSE` x `LOOSE` midpoint grid of the part's
/// near side over `[0, room]` and the beam's distance over its interval.
/// A cell is misassigned only where one of the two edges `d = t` and
/// `d = t + depth` crosses it, at most `2 LOOSE` cells each, so the
/// share is within `4 / LOOSE` of the exact one.
fn loose_grid(b: &super::super::Beam, depth: f64, room: f64) -> f64 {
    let at = |lo: f64, hi: f64, k: usize| lo + (k as f64 + 0.5) * (hi - lo) / LOOSE as f64;
    let mut hits = 0;
    for i in 0..LOOSE {
        let t = at(0.0, room, i);
        for j in 0..LOOSE {
            let d = at(b.near, b.far, j);
            hits += usize::from(t <= d && d <= t + depth);
        }
    }
    hits as f64 / (LOOSE * LOOSE) as f64
}
