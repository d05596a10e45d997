//! Races (see the module doc of [`super`]): a part that tips while it
//! slides must finish tipping before it reaches the corner ahead.

use super::*;

impl Tray {
    /// For a part that starts from `center` at rest, crosses a gap `gap`
    /// to wall `w` (0 if it is on it) and slides on it in direction
    /// `sigma` while tipping through `tips` from `theta`: the largest
    /// `x = |tangential| / press` of gravity at which every tip surely ends
    /// before the part can reach the wall ahead.
    ///
    /// Gravity's press `p` on the wall turns the part about a tip's pivot
    /// `c` with angular acceleration `p |c × l| / (I + |c|²)`, `l` the
    /// contact force's direction; the slide accelerates at
    /// `p (x - μ)`, and the gap ahead shrinks by `gap · x` where it lands.
    /// From rest the tips take `(Σ √(2 angle / α))²` against the slide's
    /// `2 L / a`; both scale as `1 / p`, so the race is won below one `x`.
    pub(super) fn race_limit(
        &self,
        w: Wall,
        sigma: f64,
        theta: f64,
        tips: &[Tip],
        center: Vec2,
        gap: f64,
    ) -> f64 {
        let (d, t) = (w.out(), w.along());
        let line = d + self.friction * sigma * t;
        let mut root = 0.0;
        for tip in tips {
            let lever = crate::part::geometry::cross(tip.pivot, line).abs();
            if lever < EPS * self.size {
                return self.friction;
            }
            root += (tip.angle * (self.inertia + tip.pivot.norm_squared()) / lever).sqrt();
        }
        let k = RACE_MARGIN * RACE_MARGIN * root * root;
        let ahead = Wall::facing(sigma * t);
        let reach = std::iter::once(theta)
            .chain(tips.iter().map(|tip| tip.to))
            .map(|th| Self::support(&self.points(th), ahead.out()))
            .fold(f64::MIN, f64::max);
        let room = self.offset(ahead) - reach - center.dot(&ahead.out());
        (room + k * self.friction) / (k + gap)
    }

    /// Whether a part settled as `s` on wall `w` (from `theta`, see
    /// [`Self::race_limit`]) is surely flush before it can reach the
    /// corner: no tip, or tips quick enough against the slide.
    pub(super) fn tips_in_time(
        &self,
        w: Wall,
        s: &Settled,
        theta: f64,
        u: Vec2,
        center: Vec2,
        gap: f64,
    ) -> bool {
        let Some(sigma) = s.slide else {
            return true;
        };
        if s.tips.is_empty() {
            return true;
        }
        let x = u.dot(&w.along()).abs() / u.dot(&w.out());
        x < self.race_limit(w, sigma, theta, &s.tips, center, gap) - EPS
    }
}
