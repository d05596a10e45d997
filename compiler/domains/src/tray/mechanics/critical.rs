//! The critical azimuths: where a tilt's outcome may change, so that the
//! circle of tilts falls into classes of equal outcome.

use super::corner::holding_limits;
use super::race::Race;
use super::*;

impl Tray {
    /// Azimuths where some outcome from one of `poses` may change: the
    /// wall directions, the friction cones' edges, lines from the centre of
    /// mass through a vertex (tipping), the corner-balance limits and the
    /// directions from a corner pose to where two walls' landings tie.
    pub fn critical(&self, poses: &[Pose]) -> Vec<f64> {
        let mut out = Vec::new();
        self.wall_critical(&mut out);
        self.corner_critical(&mut out);
        for pose in poses {
            let Place::Corner(c) = pose.place else {
                continue;
            };
            self.race_critical(c, pose.theta, &mut out);
            self.landing_critical(c, pose.theta, &mut out);
        }
        let mut out: Vec<f64> = out.into_iter().map(|a| a.rem_euclid(TAU)).collect();
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        out
    }

    /// The wall directions, the friction cones' edges, the grazing slides'
    /// limits ([`GRAZE`]) and tipping.
    fn wall_critical(&self, out: &mut Vec<f64>) {
        let cone = self.friction.atan();
        for w in WALLS {
            let d = w.out();
            let base = d.y.atan2(d.x);
            out.extend([base + PI / 2.0, base - PI / 2.0, base + cone, base - cone]);
            if self.friction > 0.0 {
                let graze = PI / 2.0 - GRAZE;
                out.extend([base + graze, base - graze]);
            }
        }
        // Tipping changes where the stick line from the centre of mass
        // passes a contact vertex: an end of a flush edge, or the vertex a
        // translating part lands on.
        let n = self.hull.len();
        let mut pivots = Vec::new();
        for w in WALLS {
            for i in 0..n {
                let points = self.points(self.flush(w, i));
                let j = (i + 1) % n;
                pivots.extend([(points[i], i, w), (points[j], j, w)]);
                for x in WALLS {
                    let (_, _, lo, hi) = self.contact(&points, x);
                    pivots.extend([(points[lo], lo, x), (points[hi], hi, x)]);
                }
            }
        }
        out.extend(pivots.iter().map(|(p, _, _)| p.y.atan2(p.x)));
        self.bottom_critical(&pivots, out);
    }

    /// Corner balance limits, for every pose a part may turn through in
    /// a corner.
    fn corner_critical(&self, out: &mut Vec<f64>) {
        let n = self.hull.len();
        let dir = |v: Vec2| v.y.atan2(v.x);
        for c in CORNERS {
            let [a, b] = c.walls();
            for i in 0..n {
                for theta in [self.flush(a, i), self.flush(b, i)] {
                    let points = self.points(theta);
                    let (alo, ahi, _, _) = self.contact(&points, a);
                    let (blo, bhi, _, _) = self.contact(&points, b);
                    for (ta, tb) in [(alo, blo), (ahi, bhi)] {
                        let normal = ta * a.out() + tb * b.out();
                        if normal.norm() > EPS {
                            let base = dir(normal);
                            out.extend([base + PI / 2.0, base - PI / 2.0]);
                        }
                    }
                    if self.friction > 0.0 {
                        for (pa, pb) in holding_limits(&self.corner_rows(c, theta)) {
                            out.push(dir(pa * a.out() + pb * b.out()));
                        }
                    }
                }
            }
        }
    }

    /// Where tipping stops winning its race with a slide, from corner
    /// pose (`c`, `theta`), on each wall the part leaves along or lands on.
    fn race_critical(&self, c: Corner, theta: f64, out: &mut Vec<f64>) {
        let dir = |v: Vec2| v.y.atan2(v.x);
        let points = self.points(theta);
        let center = self.corner_center(c, theta);
        for w in WALLS {
            let (d, t) = (w.out(), w.along());
            let [a, b] = c.walls();
            // Leaving the corner along one of its walls, it slides away
            // from the other; landing on another wall, either way.
            let (gap, other) = if w == a || w == b {
                (0.0, Some(if w == a { b } else { a }))
            } else {
                let gap = self.offset(w) - Self::support(&points, d) - center.dot(&d);
                (gap, None)
            };
            for sigma in [1.0, -1.0] {
                if other.is_some_and(|o| (sigma * t).dot(&o.out()) > 0.0) {
                    continue;
                }
                let line = d + self.friction * sigma * t;
                if let Ok((_, tips)) = self.tip_over(w, theta, line) {
                    if !tips.is_empty() && self.bottom() > 0.0 {
                        let race = Race {
                            w,
                            sigma,
                            theta,
                            tips: &tips,
                            center,
                            gap,
                        };
                        self.race_on_bottom_critical(race, out);
                    } else if !tips.is_empty() {
                        let x = self.race_limit(w, sigma, theta, &tips, center, gap);
                        // Below the cone it does not slide: no race.
                        if x > self.friction {
                            out.push(dir(d + x * sigma * t));
                        }
                    }
                }
            }
        }
    }

    /// Where [`Tray::tips_win_on_bottom`] changes, found by scanning the
    /// angles off the wall's normal (a degree apart, each change then
    /// bisected).
    fn race_on_bottom_critical(&self, race: Race<'_>, out: &mut Vec<f64>) {
        let (d, t) = (race.w.out(), race.w.along());
        let u = |a: f64| a.cos() * d + a.sin() * race.sigma * t;
        let wins = |a: f64| self.tips_win_on_bottom(race, u(a));
        let steps = 90;
        let angle = |i: usize| (i as f64 / steps as f64) * (PI / 2.0 - 1e-6);
        for i in 0..steps {
            let (mut lo, mut hi) = (angle(i), angle(i + 1));
            let at_lo = wins(lo);
            if at_lo == wins(hi) {
                continue;
            }
            for _ in 0..40 {
                let mid = (lo + hi) / 2.0;
                if wins(mid) == at_lo {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let g = u((lo + hi) / 2.0);
            out.push(g.y.atan2(g.x));
        }
    }

    /// Landings from corner pose (`c`, `theta`) clear of the corners, and
    /// the directions to where two walls' landings tie.
    fn landing_critical(&self, c: Corner, theta: f64, out: &mut Vec<f64>) {
        let dir = |v: Vec2| v.y.atan2(v.x);
        let points = self.points(theta);
        let center = self.corner_center(c, theta);
        // Landings must be clear of the corners.
        for x in WALLS {
            let (_, _, lo, _) = self.contact(&points, x);
            let base = (self.offset(x) - Self::support(&points, x.out())) * x.out();
            for end in self.ends(x) {
                for a in [end - self.size, end + self.size] {
                    let v = base + (a - points[lo].dot(&x.along())) * x.along() - center;
                    if v.norm() > EPS {
                        out.push(dir(v));
                    }
                }
            }
        }
        for k in CORNERS {
            let [x, y] = k.walls();
            let gap =
                |w: Wall| self.offset(w) - Self::support(&points, w.out()) - center.dot(&w.out());
            let v = gap(x) * x.out() + gap(y) * y.out();
            if v.norm() > EPS {
                out.push(dir(v));
            }
        }
    }

    /// The classes of azimuths: the middle of each gap between consecutive
    /// critical azimuths and the gap's width, skipping gaps narrower than
    /// `min_gap`.
    pub fn classes(&self, poses: &[Pose], min_gap: f64) -> Vec<(f64, f64)> {
        classes_between(&self.critical(poses), min_gap)
    }
}

/// The classes between the critical azimuths `c` (sorted, in `[0, 2π)`):
/// the middle of each gap and its width, skipping gaps narrower than
/// `min_gap`.
pub fn classes_between(c: &[f64], min_gap: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (k, a) in c.iter().enumerate() {
        let b = c.get(k + 1).copied().unwrap_or(c[0] + TAU);
        if b - a >= min_gap {
            out.push((((a + b) / 2.0).rem_euclid(TAU), b - a));
        }
    }
    out
}

/// The critical azimuths of several parts' trays together, each with its
/// own poses: every part's outcome is constant between them.
pub fn union_critical(trays: &[&Tray], poses: &[Vec<Pose>]) -> Vec<f64> {
    if let ([t], [p]) = (trays, poses) {
        return t.critical(p);
    }
    let mut out: Vec<f64> = trays
        .iter()
        .zip(poses)
        .flat_map(|(t, p)| t.critical(p))
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    out
}
