//! A part pressed into a corner: it rests if wall forces inside the
//! friction cones can balance it (a small linear program), else it turns;
//! and a part leaving a corner.

use super::*;

impl Tray {
    /// Torque limits of the normal forces on a part pressed into `corner`
    /// by `u`: 0 must lie strictly between them for it to balance.
    pub(super) fn corner_torque(&self, corner: Corner, theta: f64, u: Vec2) -> (f64, f64) {
        let points = self.points(theta);
        let [a, b] = corner.walls();
        let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
        let (alo, ahi, _, _) = self.contact(&points, a);
        let (blo, bhi, _, _) = self.contact(&points, b);
        // Normal forces pa, pb at tangent coordinates tau give torque
        // pa * tau_a + pb * tau_b about the centre.
        (pa * alo + pb * blo, pa * ahi + pb * bhi)
    }

    /// A part pressed into `corner` by `u` rests if wall forces within the
    /// friction cones can balance it ([`holds`]). Otherwise, on frictionless
    /// walls, it turns the way the torque drives it, keeping both contacts,
    /// to the next pose with an edge flush on either wall, and again;
    /// turning back means it would rest on two vertices. With friction it
    /// may jam part way, so that is left undecided.
    pub(super) fn corner_rest(&self, corner: Corner, theta: f64, u: Vec2) -> Outcome {
        let margin = EPS * self.size;
        let [a, b] = corner.walls();
        if self.friction > 0.0 {
            let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
            return if holds(&self.corner_rows(corner, theta), pa, pb) {
                Ok(vec![Pose {
                    place: Place::Corner(corner),
                    theta,
                }])
            } else {
                // It turns, and friction at both walls may jam it part way,
                // resting on two vertices: not a state.
                Err(Confusion::Undecided)
            };
        }
        let flush: Vec<f64> = (0..self.hull.len())
            .flat_map(|i| [self.flush(a, i), self.flush(b, i)])
            .collect();
        let mut theta = theta;
        let mut last = 0.0;
        for _ in 0..=flush.len() {
            let (low, high) = self.corner_torque(corner, theta, u);
            if low < -margin && high > margin {
                return Ok(vec![Pose {
                    place: Place::Corner(corner),
                    theta,
                }]);
            }
            // The bottom resists the turn, which may stop on two vertices.
            if low.abs() <= margin || high.abs() <= margin || self.bottom() > 0.0 {
                return Err(Confusion::Undecided);
            }
            let dir = if low > 0.0 { 1.0 } else { -1.0 };
            if last == -dir {
                return Err(Confusion::Undecided);
            }
            last = dir;
            let step = flush
                .iter()
                .map(|f| (dir * (f - theta)).rem_euclid(self.period))
                .filter(|d| *d > 1e-9)
                .fold(f64::MAX, f64::min);
            if step == f64::MAX {
                return Err(Confusion::Undecided);
            }
            theta = self.normalize(theta + dir * step);
        }
        Err(Confusion::Undecided)
    }

    /// The balance of a part in `corner` as homogeneous linear constraints
    /// `row · (pa, pb, fa, fb) >= 0`: `pa`, `pb` gravity's components into
    /// the two walls, `fa`, `fb` the friction forces along them. Rows: the
    /// four friction-cone sides, then the torque limits (divided by the
    /// part's size) of the normal forces spread over the contacts.
    pub(super) fn corner_rows(&self, corner: Corner, theta: f64) -> [[f64; 4]; 6] {
        let points = self.points(theta);
        let [a, b] = corner.walls();
        let (alo, ahi, _, _) = self.contact(&points, a);
        let (blo, bhi, _, _) = self.contact(&points, b);
        let (ha, hb) = (
            Self::support(&points, a.out()),
            Self::support(&points, b.out()),
        );
        // Wall b's friction pushes along a's normal and the other way round:
        // Na = pa + sb fb, Nb = pb + sa fa.
        let sa = a.along().dot(&b.out());
        let sb = b.along().dot(&a.out());
        let mu = self.friction;
        let k = 1.0 / self.size;
        [
            [mu, 0.0, -1.0, mu * sb],
            [mu, 0.0, 1.0, mu * sb],
            [0.0, mu, mu * sa, -1.0],
            [0.0, mu, mu * sa, 1.0],
            [
                -alo * k,
                -blo * k,
                -(sa * blo + ha) * k,
                -(sb * alo + hb) * k,
            ],
            [ahi * k, bhi * k, (sa * bhi + ha) * k, (sb * ahi + hb) * k],
        ]
    }

    pub(super) fn tilt_corner(&self, c: Corner, theta: f64, u: Vec2) -> Outcome {
        let [a, b] = c.walls();
        let (pa, pb) = (u.dot(&a.out()), u.dot(&b.out()));
        if pa.abs() < EPS || pb.abs() < EPS {
            return Err(Confusion::Undecided);
        }
        match (pa > 0.0, pb > 0.0) {
            (true, true) => self.corner_rest(c, theta, u),
            (true, false) => self.leave_corner(c, a, b, theta, u),
            (false, true) => self.leave_corner(c, b, a, theta, u),
            (false, false) => self.cross_from(self.corner_center(c, theta), theta, u),
        }
    }

    /// In corner `c`, pressed into wall `on` only, away from wall `off`.
    pub(super) fn leave_corner(
        &self,
        c: Corner,
        on: Wall,
        off: Wall,
        theta: f64,
        u: Vec2,
    ) -> Outcome {
        let s = self.roll(on, theta, u)?;
        let toward_off = on.along().dot(&off.out()).signum();
        if s.tips.iter().any(|tip| tip.dir == toward_off) {
            return Err(Confusion::Undecided);
        }
        match (s.slide, s.tips.is_empty()) {
            // It does not move.
            (None, true) => Ok(vec![Pose {
                place: Place::Corner(c),
                theta,
            }]),
            // Tipping away from `off` lifts the part off it, though perhaps
            // by less than it can tell: it may still touch.
            (None, false) => Err(Confusion::Undecided),
            (Some(_), _) => {
                // Tipping while it slides races the slide to the corner.
                if !self.tips_in_time(on, &s, theta, u, self.corner_center(c, theta), 0.0) {
                    return Err(Confusion::Undecided);
                }
                self.after(on, &s, u, Some(off))
            }
        }
    }
}

/// Whether friction forces `(fa, fb)` satisfy every row with margin
/// [`EPS`] for gravity components `(pa, pb)`: a 2-D feasibility test by
/// the vertices of the region (bounded by a box of 10 times gravity).
fn holds(rows: &[[f64; 4]; 6], pa: f64, pb: f64) -> bool {
    let mut lines: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [r[2], r[3], r[0] * pa + r[1] * pb - EPS])
        .collect();
    let bound = 10.0;
    lines.extend([
        [1.0, 0.0, bound],
        [-1.0, 0.0, bound],
        [0.0, 1.0, bound],
        [0.0, -1.0, bound],
    ]);
    let ok = |x: f64, y: f64| lines.iter().all(|l| l[0] * x + l[1] * y + l[2] >= -1e-12);
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (p, q) = (lines[i], lines[j]);
            let det = p[0] * q[1] - p[1] * q[0];
            if det.abs() < 1e-12 {
                continue;
            }
            let x = (-p[2] * q[1] + q[2] * p[1]) / det;
            let y = (-p[0] * q[2] + q[0] * p[2]) / det;
            if ok(x, y) {
                return true;
            }
        }
    }
    false
}

/// The gravity directions `(pa, pb)` where [`holds`] may change: rays of
/// the cone of feasible `(pa, pb, fa, fb)`, three rows tight.
pub(super) fn holding_limits(rows: &[[f64; 4]; 6]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 0..6 {
        for j in i + 1..6 {
            for k in j + 1..6 {
                let m = [rows[i], rows[j], rows[k]];
                // The null vector of three rows in 4-D, by cofactors.
                let minor = |c: [usize; 3]| {
                    let e = |r: usize, col: usize| m[r][c[col]];
                    e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1))
                        - e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0))
                        + e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0))
                };
                let z = [
                    minor([1, 2, 3]),
                    -minor([0, 2, 3]),
                    minor([0, 1, 3]),
                    -minor([0, 1, 2]),
                ];
                for sign in [1.0, -1.0] {
                    let z = z.map(|v| v * sign);
                    let feasible = rows
                        .iter()
                        .all(|r| r.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>() >= -1e-9);
                    if feasible && z[0] > 1e-12 && z[1] > 1e-12 {
                        out.push((z[0], z[1]));
                    }
                }
            }
        }
    }
    out
}
