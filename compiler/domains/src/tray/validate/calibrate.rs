//! The model's probabilities against the engine: for start poses and
//! tilts the model gives several outcomes, how often the engine ends in
//! each, the azimuth drawn uniform within `TILT_SLACK` of the tilt's (the
//! servo error the odds assume) and a mid-wall start placed uniformly
//! over where it fits along its wall (the place the odds take as unknown;
//! the agreement cases keep clear of the corners instead).

use super::super::mechanics::{Place, Pose, Tray};
use super::super::{TrayModel, TrayTask, TILT_SLACK};
use super::{describe, matches, params, place, TOLERANCE_DEG};
use crate::report::{Calibrated, Calibration, Settings};
use gwn_physics::tray::PartPose;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Start pose and tilt pairs calibrated, at most: a seeded choice among
/// all the model's nondeterministic ones.
pub const PAIRS: usize = 8;

/// Runs per pair: a tenth of the agreement cases, at least one.
pub fn runs(s: &Settings) -> usize {
    (s.cases / 10).max(1)
}

pub fn calibrate(
    t: &TrayTask,
    model: &TrayModel,
    s: &Settings,
    rng: &mut ChaCha8Rng,
) -> Vec<Calibration> {
    let mut pairs: Vec<(usize, usize)> = model
        .finite
        .actions
        .iter()
        .enumerate()
        .flat_map(|(a, act)| {
            act.effect
                .iter()
                .enumerate()
                .filter(|(_, e)| e.len() > 1)
                .map(move |(x, _)| (a, x))
        })
        .collect();
    let n = pairs.len().min(PAIRS);
    for k in 0..n {
        let j = rng.random_range(k..pairs.len());
        pairs.swap(k, j);
    }
    pairs.truncate(n);
    pairs.sort_unstable();
    pairs
        .into_iter()
        .map(|(a, x)| pair(t, model, s, rng, a, x))
        .collect()
}

/// Tilts the part from state `x` by action `a`, [`runs`] times.
fn pair(
    t: &TrayTask,
    model: &TrayModel,
    s: &Settings,
    rng: &mut ChaCha8Rng,
    a: usize,
    x: usize,
) -> Calibration {
    let effect = &model.finite.actions[a].effect[x];
    let odds = &model.finite.odds.actions[a][x];
    let (psi, from) = (model.azimuths[a], model.poses[x]);
    let runs = runs(s);
    let mut ended = vec![0; effect.len()];
    let mut elsewhere = 0;
    for _ in 0..runs {
        let az = psi + rng.random_range(-TILT_SLACK..=TILT_SLACK);
        let start = anywhere(&model.tray, &from, rng);
        let r = super::engine_tilt(t, &model.tray, start, az, &params(s));
        let hit = effect.iter().position(|y| {
            r.settled
                && matches(
                    &model.tray,
                    r.touching,
                    &r.pose,
                    &model.poses[*y],
                    TOLERANCE_DEG,
                )
        });
        match hit {
            Some(k) => ended[k] += 1,
            None => elsewhere += 1,
        }
    }
    let outcomes = effect
        .iter()
        .zip(odds)
        .zip(&ended)
        .map(|((y, p), e)| Calibrated {
            pose: describe(&model.poses[*y]),
            probability: *p,
            ended: *e,
            frequency: *e as f64 / runs as f64,
        })
        .collect();
    Calibration {
        from: describe(&from),
        tilt_deg: psi.to_degrees(),
        runs,
        outcomes,
        elsewhere,
    }
}

/// A model pose placed in the tray; mid-wall, uniformly over where the
/// part fits along its wall, 0.01 mm clear of everything.
fn anywhere(tray: &Tray, p: &Pose, rng: &mut ChaCha8Rng) -> PartPose {
    let Place::Mid(w) = p.place else {
        return place(tray, p, rng);
    };
    let (lo, hi) = tray.wall_range(w, p.theta);
    let along = rng.random_range(lo + 0.01..=(hi - 0.01).max(lo + 0.01));
    let center = tray.wall_center(w, p.theta, along) - 0.01 * w.out();
    PartPose {
        center: [center.x, center.y],
        theta: p.theta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Every run is counted once, beside the model's distribution.
    #[test]
    fn every_run_ends_in_one_outcome_or_elsewhere() {
        let t = crate::tray::batch::default_tray().unwrap();
        let model = TrayModel::new(&t, false);
        let s = Settings {
            cases: 20,
            ..Settings::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let rows = calibrate(&t, &model, &s, &mut rng);
        assert_eq!(rows.len(), PAIRS, "the default tray has many");
        for c in &rows {
            assert_eq!(c.runs, 2);
            assert!(c.outcomes.len() > 1, "only nondeterministic tilts");
            let ended: usize = c.outcomes.iter().map(|o| o.ended).sum();
            assert_eq!(ended + c.elsewhere, c.runs, "{c:?}");
            let p: f64 = c.outcomes.iter().map(|o| o.probability).sum();
            assert!((p - 1.0).abs() < 1e-9, "{c:?}");
        }
    }
}
