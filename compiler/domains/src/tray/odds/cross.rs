//! A crossing from an unknown place along a wall: its outcomes weighed by
//! the share of the places leading to each (`Tray::crossing`), integrated
//! over a stretch of azimuths.

use super::super::mechanics::{gravity, Place, Pose, Tray, Wall};
use crate::part::geometry::Vec2;

/// Gauss-Legendre pieces per stretch: a share is smooth in the azimuth
/// (a ratio of its sine and cosine) but for kinks where it reaches 0 or
/// 1, and the nodes are inside, clear of the critical azimuths at the
/// stretch's ends.
const PIECES: usize = 16;

/// Adds to `out` the measure of the azimuths in `[from, to]` that take a
/// part in `poses[x]` to each pose, by share; false (and `out` as it
/// was) where the tilt is no crossing from a wall, or the shares do not
/// name the model's poses.
pub fn measure(
    tray: &Tray,
    poses: &[Pose],
    x: usize,
    (from, to): (f64, f64),
    out: &mut Vec<(usize, f64)>,
) -> bool {
    let Place::Mid(w) = poses[x].place else {
        return false;
    };
    let h = (to - from) / PIECES as f64;
    let g = 0.5 / 3f64.sqrt();
    let start = out.len();
    for k in 0..PIECES {
        let mid = from + (k as f64 + 0.5) * h;
        for node in [mid - g * h, mid + g * h] {
            let u = gravity(node);
            let ok = u.dot(&w.out()) < 0.0 && add(tray, poses, w, x, u, h / 2.0, out);
            if !ok {
                out.truncate(start);
                return false;
            }
        }
    }
    true
}

/// One node's shares, each times `weight`, into `out`.
fn add(
    tray: &Tray,
    poses: &[Pose],
    w: Wall,
    x: usize,
    u: Vec2,
    weight: f64,
    out: &mut Vec<(usize, f64)>,
) -> bool {
    let Ok(ahead) = tray.crossing(w, poses[x].theta, u) else {
        return false;
    };
    for (share, to) in ahead {
        for p in &to {
            let theta = tray.normalize(p.theta);
            let Some(y) = poses
                .iter()
                .position(|q| q.place == p.place && tray.same(q.theta, theta))
            else {
                return false;
            };
            out.push((y, weight * share / to.len() as f64));
        }
    }
    true
}
