//! A part that gravity pulls off its wall crosses the tray.

use super::*;

impl Tray {
    /// Across the tray from a known centre `center`.
    pub(super) fn cross_from(&self, center: Vec2, theta: f64, u: Vec2) -> Outcome {
        let points = self.points(theta);
        let mut hits: Vec<(f64, Wall)> = WALLS
            .into_iter()
            .filter(|w| u.dot(&w.out()) > 0.0)
            .map(|w| {
                let gap = self.offset(w) - Self::support(&points, w.out()) - center.dot(&w.out());
                (gap / u.dot(&w.out()), w)
            })
            .collect();
        hits.sort_by(|x, y| x.0.total_cmp(&y.0));
        let Some(&(s, w)) = hits.first() else {
            return Err(Confusion::Undecided);
        };
        if hits.get(1).is_some_and(|h| h.0 - s < EPS * self.size) {
            return Err(Confusion::Undecided);
        }
        let landed = center + s * u;
        let settled = self.roll(w, theta, u)?;
        // Near a corner the other wall may block the part tipping about the
        // vertex it lands on (it sweeps within `size` of it), and a part
        // resting there may touch that wall.
        let (_, _, lo, _) = self.contact(&points, w);
        let along = (landed + points[lo]).dot(&w.along());
        let clear = self
            .ends(w)
            .iter()
            .all(|end| (end - along).abs() > self.size);
        if !clear && (settled.slide.is_none() || !settled.tips.is_empty()) {
            return Err(Confusion::Undecided);
        }
        if !self.tips_in_time(w, &settled, theta, u, center, s * u.dot(&w.out())) {
            return Err(Confusion::Undecided);
        }
        self.after(w, &settled, u, None)
    }
}

impl Tray {
    /// Where along wall `w` (`Wall::along`, as [`Tray::wall_center`] takes
    /// it) the centre of a part resting on it at `theta` may lie: the
    /// places where it fits between the walls at the ends.
    pub fn wall_range(&self, w: Wall, theta: f64) -> (f64, f64) {
        let points = self.points(theta);
        let t = w.along();
        let ends = self.ends(w);
        let (lo, hi) = (ends[0].min(ends[1]), ends[0].max(ends[1]));
        (
            lo + Self::support(&points, -t),
            hi - Self::support(&points, t),
        )
    }

    /// Across the tray from an unknown place on wall `w` (gravity `u`
    /// pulls the part off it): each wall ahead with the share of the
    /// places along `w` from which the part reaches it first (the place
    /// uniform over where the part fits) and where it ends from there.
    pub fn crossing(
        &self,
        w: Wall,
        theta: f64,
        u: Vec2,
    ) -> Result<Vec<(f64, Vec<Pose>)>, Confusion> {
        let points = self.points(theta);
        let base = (self.offset(w) - Self::support(&points, w.out())) * w.out();
        // Wall `x`'s gap is g - s a at place `a` along `w`.
        let gap = |x: Wall| {
            let g = self.offset(x) - Self::support(&points, x.out()) - base.dot(&x.out());
            (g, x.out().dot(&w.along()))
        };
        let (lo, hi) = self.wall_range(w, theta);
        let mut ahead = Vec::new();
        for x in WALLS {
            let p = u.dot(&x.out());
            if p.abs() < EPS {
                return Err(Confusion::Undecided);
            }
            if p < 0.0 {
                continue;
            }
            let s = self.roll(x, theta, u)?;
            if s.slide.is_none() {
                return Err(Confusion::NoContact);
            }
            let (g, slope) = gap(x);
            // The time to reach `x` from place `a`: (g - slope a) / p.
            ahead.push((x, g / p, -slope / p, self.after(x, &s, u, None)?));
        }
        let share = |k: usize| {
            let (_, t0, t1, _) = &ahead[k];
            let (mut a, mut b) = (lo, hi);
            for (j, (_, s0, s1, _)) in ahead.iter().enumerate() {
                // Wall k first where (t0 - s0) + (t1 - s1) a < 0.
                let (c0, c1) = (t0 - s0, t1 - s1);
                if j == k || c1.abs() < 1e-12 {
                    if j != k && c0 > 0.0 {
                        return 0.0;
                    }
                    continue;
                }
                if c1 > 0.0 {
                    b = b.min(-c0 / c1);
                } else {
                    a = a.max(-c0 / c1);
                }
            }
            if hi - lo > 1e-9 {
                ((b - a) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                f64::from(u8::from(a <= lo + 1e-9 && lo <= b + 1e-9))
            }
        };
        let shares: Vec<f64> = (0..ahead.len()).map(share).collect();
        Ok(ahead
            .into_iter()
            .zip(shares)
            .map(|((_, _, _, to), s)| (s, to))
            .collect())
    }
}
