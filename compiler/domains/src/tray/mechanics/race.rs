//! Races (see the module doc of [`super`]): a part that tips while it
//! slides must finish tipping before it reaches the corner ahead.

use super::*;

/// A race: a part from `center` at rest crossing `gap` to wall `w` (0 if
/// on it) and sliding on it in direction `sigma` while it tips through
/// `tips` from `theta`.
#[derive(Clone, Copy)]
pub(super) struct Race<'a> {
    pub w: Wall,
    pub sigma: f64,
    pub theta: f64,
    pub tips: &'a [Tip],
    pub center: Vec2,
    pub gap: f64,
}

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
        let room = self.room(w, sigma, theta, tips, center);
        (room + k * self.friction) / (k + gap)
    }

    /// How far a part from `center` may slide on wall `w` in direction
    /// `sigma` before it touches the wall ahead, in any pose of its tips.
    fn room(&self, w: Wall, sigma: f64, theta: f64, tips: &[Tip], center: Vec2) -> f64 {
        let ahead = Wall::facing(sigma * w.along());
        let reach = std::iter::once(theta)
            .chain(tips.iter().map(|tip| tip.to))
            .map(|th| Self::support(&self.points(th), ahead.out()))
            .fold(f64::MIN, f64::max);
        self.offset(ahead) - reach - center.dot(&ahead.out())
    }

    /// [`Self::race_limit`]'s race on a bottom with friction, at gravity
    /// `u`: each tip's drive less the bottom's most moment about its pivot
    /// (`mechanics::bottom`), the slide slowed by the bottom's least.
    pub(super) fn tips_win_on_bottom(&self, r: Race<'_>, u: Vec2) -> bool {
        let Race {
            w,
            sigma,
            theta,
            tips,
            center,
            gap,
        } = r;
        let (d, t) = (w.out(), w.along());
        let press = u.dot(&d);
        let x = u.dot(&t).abs() / press;
        let line = d + self.friction * sigma * t;
        let mut root = 0.0;
        for tip in tips {
            let lever = crate::part::geometry::cross(tip.pivot, line).abs();
            let drive = press * lever - self.bottom() * self.spread[tip.vertex];
            if drive < EPS * self.size {
                return false;
            }
            root += (2.0 * tip.angle * (self.inertia + tip.pivot.norm_squared()) / drive).sqrt();
        }
        let length = self.room(w, sigma, theta, tips, center) - gap * x;
        // The slide at its fastest: the bottom at its least.
        let accel = press * (x - self.friction) - self.bottom[0];
        length > 0.0
            && accel > 0.0
            && RACE_MARGIN * RACE_MARGIN * root * root * accel < 2.0 * length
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
        if self.bottom() > 0.0 {
            let race = Race {
                w,
                sigma,
                theta,
                tips: &s.tips,
                center,
                gap,
            };
            return self.tips_win_on_bottom(race, u);
        }
        let x = u.dot(&w.along()).abs() / u.dot(&w.out());
        x < self.race_limit(w, sigma, theta, &s.tips, center, gap) - EPS
    }
}
