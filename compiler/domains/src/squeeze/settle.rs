//! The squeeze model point by point, from the hull alone: where a squeeze
//! leaves one orientation, by following the descent from contact to
//! contact. It shares no code with [`super::mechanics`]'s diameter and
//! squeeze functions, so the checker ([`super::check`]), the simulators
//! and the tests can hold those to it.

use crate::part::geometry::{cross, Vec2};
use rustc_hash::FxHashMap;
use std::cell::RefCell;
use std::f64::consts::PI;

/// Where a squeeze leaves the jaw angle `phi` (radians), computed point by
/// point from the hull alone, by following the descent from contact to
/// contact; independent of [`super::mechanics::Diameter`] and [`super::mechanics::SqueezeFn`]. Two outcomes at
/// an unstable maximum (μ = 0).
pub fn settle(hull: &[Vec2], friction: f64, phi: f64) -> Vec<f64> {
    Settler::new(hull, friction).settle(phi)
}

/// [`settle`] for many orientations of one hull: the edge normals, sorted,
/// computed once.
pub struct Settler<'h> {
    hull: &'h [Vec2],
    cone: f64,
    /// Walls lower than this (mm) above a minimum do not hold the part
    /// (`[gripper] shallow_mm`, [`super::mechanics::Contact`]); 0: rigid.
    shallow: f64,
    /// Both normals of every edge, in `[0, 2π)`, ascending.
    normals: Vec<f64>,
    /// The outward normal of every edge (in `[0, 2π)`, ascending) and the
    /// vertex the edge starts at: the hull's support in a direction is the
    /// start of the first edge whose normal is at or past it.
    support: Vec<(f64, usize)>,
    /// What [`Settler::settle`] adds past the shallow walls of a rigid
    /// outcome, by the outcome's bits: `verify`'s thousands of
    /// orientations end at a few minima.
    beyond: RefCell<FxHashMap<u64, Vec<f64>>>,
    /// Where a descent goes on from a breakpoint (the angle's bits and
    /// the direction): every orientation of a piece takes the same path
    /// from its first breakpoint on.
    descents: RefCell<FxHashMap<(u64, bool), f64>>,
}

impl<'h> Settler<'h> {
    pub fn new(hull: &'h [Vec2], friction: f64) -> Self {
        let n = hull.len();
        let mut normals: Vec<f64> = (0..n)
            .flat_map(|i| {
                let e = hull[(i + 1) % n] - hull[i];
                let a = f64::atan2(-e.x, e.y);
                [a.rem_euclid(2.0 * PI), (a + PI).rem_euclid(2.0 * PI)]
            })
            .collect();
        normals.sort_by(f64::total_cmp);
        let mut support: Vec<(f64, usize)> = (0..n)
            .map(|i| {
                let e = hull[(i + 1) % n] - hull[i];
                (f64::atan2(-e.x, e.y).rem_euclid(2.0 * PI), i)
            })
            .collect();
        support.sort_by(|a, b| a.0.total_cmp(&b.0));
        Settler {
            hull,
            cone: friction.max(0.0).atan(),
            shallow: 0.0,
            normals,
            support,
            beyond: RefCell::default(),
            descents: RefCell::default(),
        }
    }

    /// The settler of a task: its hull, friction and shallow-wall rule.
    pub fn for_task(t: &'h super::SqueezeTask) -> Self {
        let s = Settler::new(&t.part.hull, t.friction);
        let widest = s
            .critical()
            .into_iter()
            .map(|phi| s.width(phi))
            .fold(0.0, f64::max);
        Settler {
            shallow: t.contact.shallow(widest),
            ..s
        }
    }

    /// The hull's width between jaws along `u(φ)`.
    pub fn width(&self, phi: f64) -> f64 {
        let u = Vec2::new(phi.cos(), phi.sin());
        (self.hull[self.farthest(phi)] - self.hull[self.farthest(phi + PI)]).dot(&u)
    }

    /// The hull vertex farthest along `u(φ)` (counter-clockwise hull).
    pub fn farthest(&self, phi: f64) -> usize {
        let p = phi.rem_euclid(2.0 * PI);
        let k = self.support.partition_point(|(a, _)| *a < p);
        self.support[k % self.support.len()].1
    }

    /// The jaw angles where [`Settler::settle`]'s outcome may change:
    /// the breakpoints (edge normals), and in each piece between them the
    /// angles where the contact chord is along the squeeze (a maximum) or
    /// at the edge of the friction cone. Between two consecutive ones, a
    /// squeeze either leaves every angle where it is (cocked) or takes all
    /// of them to the same breakpoint.
    pub fn critical(&self) -> Vec<f64> {
        let mut out = self.normals.clone();
        for piece in self.chords() {
            let a = piece.y.atan2(piece.x);
            for d in [0.0, self.cone, -self.cone] {
                out.push((a + d).rem_euclid(2.0 * PI));
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// The jaw angles where the width between the jaws is `w`: in each
    /// piece the width is `|c| cos(φ - arg c)` for its contact chord `c`.
    pub fn crossings(&self, w: f64) -> Vec<f64> {
        let mut out = Vec::new();
        for c in self.chords() {
            let len = c.norm();
            if len > 0.0 && w.abs() <= len {
                let (a, d) = (c.y.atan2(c.x), (w / len).acos());
                out.extend([(a + d).rem_euclid(2.0 * PI), (a - d).rem_euclid(2.0 * PI)]);
            }
        }
        out
    }

    /// The contact chord (top minus bottom vertex) of each piece between
    /// consecutive breakpoints.
    fn chords(&self) -> Vec<Vec2> {
        let m = self.normals.len();
        (0..m)
            .map(|k| {
                let (a, b) = (self.normals[k], self.normals[(k + 1) % m]);
                let mid = a + (b - a).rem_euclid(2.0 * PI) / 2.0;
                self.hull[self.farthest(mid)] - self.hull[self.farthest(mid + PI)]
            })
            .collect()
    }

    /// Where a squeeze leaves the jaw angle `phi`: the rigid outcomes, and
    /// past each wall lower than `shallow` of a minimum among them.
    pub fn settle(&self, phi: f64) -> Vec<f64> {
        let rigid = self.rigid(phi);
        if self.shallow <= 0.0 {
            return rigid;
        }
        let mut out = rigid;
        for k in 0..out.len() {
            let m = out[k];
            if let Some(b) = self.beyond.borrow().get(&m.to_bits()) {
                out.extend(b);
                continue;
            }
            let b = self.past_shallow_walls(m);
            out.extend(&b);
            self.beyond.borrow_mut().insert(m.to_bits(), b);
        }
        out
    }

    /// Where a part whose rigid outcome is `m` may end past the walls of
    /// `m` lower than `shallow`, if `m` is a minimum.
    fn past_shallow_walls(&self, m: f64) -> Vec<f64> {
        if !self.is_minimum(m) {
            return Vec::new();
        }
        [-1.0, 1.0]
            .into_iter()
            .filter_map(|dir| self.wall(m, dir))
            .filter(|(top, _)| self.width(*top) - self.width(m) < self.shallow)
            .map(|(_, beyond)| beyond)
            .collect()
    }

    /// The signed angle of the contact chord to the squeeze direction just
    /// beside `phi` (`side` ±1): positive when the width falls as φ grows.
    fn tilt_beside(&self, phi: f64, side: f64) -> f64 {
        let x = phi + side * 1e-9;
        let c = self.hull[self.farthest(x)] - self.hull[self.farthest(x + PI)];
        let u = Vec2::new(x.cos(), x.sin());
        cross(c, u).atan2(c.dot(&u))
    }

    /// Whether a part at `phi` is held by friction (in a cone on either
    /// side), rather than slid to a stop or at a minimum.
    pub fn cocked(&self, phi: f64) -> bool {
        self.cone > 0.0
            && (self.tilt_beside(phi, -1.0).abs() <= self.cone + 1e-12
                || self.tilt_beside(phi, 1.0).abs() <= self.cone + 1e-12)
    }

    /// Whether `phi` is a minimum of the width outside every friction cone.
    fn is_minimum(&self, phi: f64) -> bool {
        let (l, r) = (self.tilt_beside(phi, -1.0), self.tilt_beside(phi, 1.0));
        l > 0.0 && r <= 0.0 && l.abs() > self.cone && r.abs() > self.cone
    }

    /// The top of the wall beside the minimum `m` in direction `dir`, where
    /// the width stops rising (a maximum, or a friction cone's edge), and
    /// where a part carried over it ends: the next minimum beyond a
    /// maximum, the cone's edge itself.
    fn wall(&self, m: f64, dir: f64) -> Option<(f64, f64)> {
        let mut phi = m;
        for _ in 0..=self.normals.len() {
            if self.tilt_beside(phi, dir).abs() <= self.cone && phi != m {
                return Some((phi, phi));
            }
            let step = self.next_break(phi, dir);
            let end = phi + dir * step;
            // Within the piece the chord is fixed: the width peaks (or
            // enters the cone) where the chord is within the cone of u.
            let x = phi + dir * step / 2.0;
            let c = self.hull[self.farthest(x)] - self.hull[self.farthest(x + PI)];
            let a = c.y.atan2(c.x);
            let a = x + (a - x + PI / 2.0).rem_euclid(PI) - PI / 2.0;
            let edge = a - dir * self.cone;
            if (edge - phi) * dir > 0.0 && (end - edge) * dir >= 0.0 {
                let beyond = if self.cone > 0.0 {
                    edge
                } else {
                    self.rigid(edge + dir * 1e-7).into_iter().next()?
                };
                return Some((edge, beyond));
            }
            phi = end;
        }
        None
    }

    /// The distance to the next breakpoint at least `eps` beyond φ in
    /// direction `dir`. Normals come in pairs (and more, on parts with
    /// parallel edges), so skip every one within `eps` of φ, however
    /// many there are.
    fn next_break(&self, phi: f64, dir: f64) -> f64 {
        let eps = 1e-9;
        let (m, tau) = (self.normals.len(), 2.0 * PI);
        let p = phi.rem_euclid(tau);
        let at = |k: usize, turns: f64| self.normals[k] + turns * tau;
        if dir > 0.0 {
            let (mut k, mut turns) = (self.normals.partition_point(|a| *a < p + eps), 0.0);
            loop {
                if k == m {
                    (k, turns) = (0, turns + 1.0);
                }
                if at(k, turns) - p >= eps {
                    return at(k, turns) - p;
                }
                k += 1;
            }
        }
        let (mut k, mut turns) = (self.normals.partition_point(|a| *a <= p - eps), 0.0);
        loop {
            if k == 0 {
                (k, turns) = (m, turns - 1.0);
            }
            k -= 1;
            if p - at(k, turns) >= eps {
                return p - at(k, turns);
            }
        }
    }

    /// Where a squeeze leaves `phi` in the rigid model (no shallow walls).
    pub fn rigid(&self, phi: f64) -> Vec<f64> {
        let (hull, cone) = (self.hull, self.cone);
        // The contact chord (top minus bottom vertex) for jaws along u(φ).
        let chord = |phi: f64| hull[self.farthest(phi)] - hull[self.farthest(phi + PI)];
        // The angle of the chord to the squeeze direction, signed: positive
        // when D decreases as φ grows.
        let tilt = |phi: f64, c: Vec2| {
            let u = Vec2::new(phi.cos(), phi.sin());
            cross(c, u).atan2(c.dot(&u))
        };
        // The contact on either side of φ, in case φ is a breakpoint.
        let h = 1e-9;
        let (tl, tr) = (tilt(phi - h, chord(phi - h)), tilt(phi + h, chord(phi + h)));
        let tol = 1e-12;
        if cone > 0.0 && (tl.abs() <= cone + tol || tr.abs() <= cone + tol) {
            return vec![phi];
        }
        match (tl > 0.0, tr > 0.0) {
            // D falls to the left and rises to the right: a minimum.
            (true, false) => vec![phi],
            (true, true) => vec![self.descend(phi, 1.0, &chord, &tilt)],
            (false, false) => vec![self.descend(phi, -1.0, &chord, &tilt)],
            // An unstable maximum: either way.
            (false, true) => [-1.0, 1.0]
                .into_iter()
                .map(|dir| self.descend(phi, dir, &chord, &tilt))
                .collect(),
        }
    }

    /// Where the width's descent from `phi` in direction `dir` stops: the
    /// first breakpoint past which the width rises, or the contact is in
    /// the friction cone.
    fn descend(
        &self,
        start: f64,
        dir: f64,
        chord: &impl Fn(f64) -> Vec2,
        tilt: &impl Fn(f64, Vec2) -> f64,
    ) -> f64 {
        let mut phi = start + dir * self.next_break(start, dir);
        let first = (phi.to_bits(), dir > 0.0);
        if let Some(end) = self.descents.borrow().get(&first) {
            return *end;
        }
        for _ in 0..10_000 {
            // Just past the breakpoint the contact is the new piece's chord.
            let ahead = tilt(phi + dir * 1e-9, chord(phi + dir * 1e-9));
            if ahead * dir <= 0.0 || ahead.abs() <= self.cone {
                break;
            }
            phi += dir * self.next_break(phi, dir);
        }
        self.descents.borrow_mut().insert(first, phi);
        phi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::Part;
    use rand::{Rng, SeedableRng};

    /// Between two consecutive critical angles, every jaw angle settles
    /// alike: all stay where they are (cocked), or all go to one angle.
    #[test]
    fn outcomes_change_only_at_critical_angles() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut checked = 0;
        for trial in 0..60 {
            let Some(part) = Part::random(3 + trial % 9, 30.0, &mut rng) else {
                continue;
            };
            let friction = [0.0, 0.1, 0.4][trial % 3];
            let s = Settler::new(&part.hull, friction);
            let c = s.critical();
            for (k, lo) in c.iter().enumerate() {
                let hi = c.get(k + 1).copied().unwrap_or(c[0] + 2.0 * PI);
                if hi - lo < 1e-6 {
                    continue;
                }
                let at = |f: f64| s.settle(lo + f * (hi - lo));
                let fb = rng.random_range(0.01..0.99);
                let (a, b) = (at(0.5), at(fb));
                let cocked =
                    |x: &[f64], f: f64| x.len() == 1 && (x[0] - (lo + f * (hi - lo))).abs() < 1e-9;
                let same = a.len() == 1
                    && b.len() == 1
                    && ((a[0] - b[0]).rem_euclid(2.0 * PI) < 1e-7
                        || (b[0] - a[0]).rem_euclid(2.0 * PI) < 1e-7);
                assert!(
                    same || (cocked(&a, 0.5) && cocked(&b, fb)),
                    "trial {trial}, μ {friction}: piece [{lo}, {hi}] settles to {a:?} and {b:?}"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{checked} pieces");
    }

    /// On a centrally symmetric part every normal comes twice: a descent
    /// still stops at the first minimum, never going round a turn (it
    /// used to skip a breakpoint and end at another "minimum").
    #[test]
    fn descents_on_parallel_edges_stop_at_the_first_minimum() {
        let half = [
            (-67.25373230816865, -4.2602533799728235),
            (-59.1622126349896, -6.802552406409632),
            (-43.144459412818605, -8.433482220962446),
            (-23.492416682097428, -8.716036496910192),
            (-5.471833422144755, -7.574505044194552),
            (6.0886896353973725, -5.314760293705376),
        ];
        // The part from the campaign's case squeeze-1-930, made exactly
        // symmetric about its centre.
        let (cx, cy) = (-29.5808, -3.3580);
        let mut hull: Vec<Vec2> = half
            .iter()
            .map(|(x, y)| Vec2::new(x - cx, y - cy))
            .collect();
        hull.extend(half.iter().map(|(x, y)| Vec2::new(cx - x, cy - y)));
        let s = Settler::new(&hull, 0.0);
        let mut angles = s.critical();
        angles.extend((0..720).map(|i| f64::from(i) / 720.0 * 2.0 * PI));
        for phi in angles {
            for out in s.settle(phi) {
                assert!(
                    (out - phi).abs() <= PI,
                    "from {phi} the descent went to {out}"
                );
            }
        }
    }
}
