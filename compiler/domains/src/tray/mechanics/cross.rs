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
