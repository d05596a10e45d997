//! A part on one wall: it sticks or slides, and tips over a contact
//! vertex onto the next edge until the contact force's line meets the
//! contact segment.

use super::*;

impl Tray {
    /// Stick or slide on wall `w` pressed by `u`, and tip until the contact
    /// force's line meets the contact segment.
    pub(super) fn roll(&self, w: Wall, theta: f64, u: Vec2) -> Result<Settled, Confusion> {
        let (d, t) = (w.out(), w.along());
        let (press, tang) = (u.dot(&d), u.dot(&t));
        if press < EPS {
            return Err(Confusion::Undecided);
        }
        let excess = tang.abs() - self.friction * press;
        if excess.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        let slide = self.slides(excess)?.then_some(tang.signum());
        // Direction from the centre of mass along the contact force's line
        // to the wall: sticking, the wall's friction holds what the bottom
        // does not (all of it on a frictionless bottom).
        let line = match slide {
            None => d + self.least_friction(press, tang) * t,
            Some(s) => d + self.friction * s * t,
        };
        let (theta, tips) = self.tip_over(w, theta, line)?;
        if slide.is_none() && !self.tips_beat_bottom(&tips, u) {
            return Err(Confusion::Undecided);
        }
        Ok(Settled { theta, slide, tips })
    }

    /// Tips a part on wall `w` until the contact force's line, direction
    /// `line` from the centre of mass, meets the contact segment.
    pub(super) fn tip_over(
        &self,
        w: Wall,
        theta: f64,
        line: Vec2,
    ) -> Result<(f64, Vec<Tip>), Confusion> {
        let d = w.out();
        let slope = line.dot(&w.along()) / line.dot(&d);
        let n = self.hull.len();
        let mut theta = theta;
        let mut tips: Vec<Tip> = Vec::new();
        for _ in 0..=n {
            let points = self.points(theta);
            let (lo, hi, ilo, ihi) = self.contact(&points, w);
            let h = Self::support(&points, d);
            let hit = h * slope;
            let margin = EPS * self.size;
            if hit > lo + margin && hit < hi - margin {
                return Ok((theta, tips));
            }
            let dir = if hit >= hi + margin {
                1.0
            } else if hit <= lo - margin {
                -1.0
            } else {
                return Err(Confusion::Undecided);
            };
            if tips.last().is_some_and(|l| l.dir != dir) {
                // It would come back: a rest on a vertex.
                return Err(Confusion::Undecided);
            }
            // Counter-clockwise, the edge after the +t end goes up on the
            // +t side; the edge before the -t end on the -t side.
            let (edge, at) = if dir > 0.0 {
                (ihi, ihi)
            } else {
                ((ilo + n - 1) % n, ilo)
            };
            let to = self.flush(w, edge);
            let turn = (to - theta).rem_euclid(self.period);
            tips.push(Tip {
                dir,
                pivot: points[at],
                pivot_end: self.points(to)[at],
                vertex: at,
                angle: turn.min(self.period - turn),
                to,
            });
            theta = to;
        }
        Err(Confusion::Undecided)
    }

    /// Where a part on wall `w` ends after settling `s` under `u`.
    pub(super) fn after(
        &self,
        w: Wall,
        s: &Settled,
        u: Vec2,
        from_corner: Option<Wall>,
    ) -> Outcome {
        match s.slide {
            None => Ok(vec![Pose {
                place: Place::Mid(w),
                theta: s.theta,
            }]),
            Some(dir) => {
                let ahead = Wall::facing(dir * w.along());
                if from_corner == Some(ahead) {
                    return Err(Confusion::Undecided);
                }
                let corner = Corner::of(w, ahead).ok_or(Confusion::Undecided)?;
                // Sliding along a wall it barely presses, a part hitting
                // the wall ahead may turn off it there, though the corner
                // could hold it at rest (see [`GRAZE`]).
                if self.friction > 0.0 && u.dot(&w.out()) < GRAZE.sin() {
                    return Err(Confusion::Undecided);
                }
                self.corner_rest(corner, s.theta, u)
            }
        }
    }

    pub(super) fn tilt_mid(&self, w: Wall, theta: f64, u: Vec2) -> Outcome {
        let press = u.dot(&w.out());
        if press.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        if press > 0.0 {
            let s = self.roll(w, theta, u)?;
            if s.slide.is_some() && !s.tips.is_empty() {
                return Err(Confusion::Undecided);
            }
            return self.after(w, &s, u, None);
        }
        // Across the tray from an unknown position: any wall ahead.
        let ahead = self.crossing(w, theta, u)?;
        Ok(ahead.into_iter().flat_map(|(_, to)| to).collect())
    }
}
