//! Planar polygon geometry: validation, area, centroid, convex hull.

use nalgebra::Vector2;
use std::cmp::Ordering;
use std::collections::BTreeSet;
use std::ops::Bound;

pub type Vec2 = Vector2<f64>;

/// z-component of the cross product.
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Signed area (positive for counter-clockwise).
pub fn signed_area(p: &[Vec2]) -> f64 {
    let n = p.len();
    (0..n).map(|i| cross(p[i], p[(i + 1) % n])).sum::<f64>() / 2.0
}

/// Area centroid of a simple polygon with non-zero area.
pub fn centroid(p: &[Vec2]) -> Vec2 {
    let n = p.len();
    let a = signed_area(p);
    let mut c = Vec2::zeros();
    for i in 0..n {
        let (u, v) = (p[i], p[(i + 1) % n]);
        c += (u + v) * cross(u, v);
    }
    c / (6.0 * a)
}

/// Polar moment of inertia per unit mass of a uniform polygon (vertices in
/// order) about the origin.
pub fn polar_inertia(p: &[Vec2]) -> f64 {
    let (mut twice_area, mut sum) = (0.0, 0.0);
    for (a, b) in p.iter().zip(p.iter().cycle().skip(1)) {
        let k = cross(*a, *b);
        twice_area += k;
        sum += k * (a.dot(a) + a.dot(b) + b.dot(b));
    }
    sum / (6.0 * twice_area)
}

/// Convex hull, counter-clockwise, without collinear points (Andrew's
/// monotone chain).
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Vec2> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                if cross(b - a, p - a) <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Whether `p` lies in the closed convex polygon `hull` (counter-clockwise),
/// with a tolerance `eps` in length units.
pub fn in_convex(hull: &[Vec2], p: Vec2, eps: f64) -> bool {
    let n = hull.len();
    (0..n).all(|i| {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        cross(b - a, p - a) / (b - a).norm() >= -eps
    })
}

/// Whether closed segments `ab` and `cd` intersect.
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o = |p: Vec2, q: Vec2, r: Vec2| cross(q - p, r - p);
    let on = |p: Vec2, q: Vec2, r: Vec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// A pair of non-adjacent edges that intersect (touching counts), as edge
/// indexes `i < j` (edge `i` runs from vertex `i` to `i + 1`): a
/// Shamos-Hoey sweep, `O(n log n)` plus the work on the sweep line. Pairs
/// are confirmed with [`segments_intersect`]; the sweep tests each new
/// neighbour pair and the next ones out, so a borderline order cannot hide
/// a crossing (a test compares it with all pairs on degenerate polygons).
pub fn self_intersection(p: &[Vec2]) -> Option<(usize, usize)> {
    let n = p.len();
    // Centres worth trying for the certificate: a part's own centroid, and
    // the origin of its drawing, which parts are often drawn around.
    if n < 4
        || [centroid(p), Vec2::zeros()]
            .into_iter()
            .any(|c| radially_monotone(p, c))
    {
        return None;
    }
    let lex = |a: &Vec2, b: &Vec2| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y));
    let ends: Vec<(Vec2, Vec2)> = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            if lex(&a, &b).is_le() {
                (a, b)
            } else {
                (b, a)
            }
        })
        .collect();
    let hit = |i: usize, j: usize| {
        let d = i.abs_diff(j);
        let adjacent = d == 1 || d == n - 1;
        let (a, b) = ends[i];
        let (c, e) = ends[j];
        (!adjacent && segments_intersect(a, b, c, e)).then(|| (i.min(j), i.max(j)))
    };
    // Inserts (false) before removals (true) at the same point, so that
    // segments meeting at a point are on the line together.
    let mut events: Vec<(Vec2, bool, usize)> = (0..n)
        .flat_map(|i| [(ends[i].0, false, i), (ends[i].1, true, i)])
        .collect();
    events.sort_by(|x, y| lex(&x.0, &y.0).then(x.1.cmp(&y.1)));
    let mut line: BTreeSet<Seg> = BTreeSet::new();
    let seg = |i: usize| Seg {
        l: ends[i].0,
        r: ends[i].1,
        i,
    };
    for (_, remove, e) in events {
        let s = seg(e);
        let mut below = [usize::MAX; 2];
        let mut above = [usize::MAX; 2];
        for (slot, x) in below.iter_mut().zip(line.range(..s).rev()) {
            *slot = x.i;
        }
        let after = line.range((Bound::Excluded(s), Bound::Unbounded));
        for (slot, x) in above.iter_mut().zip(after) {
            *slot = x.i;
        }
        let real = |x: &usize| *x != usize::MAX;
        let found = if remove {
            line.remove(&s);
            below
                .iter()
                .filter(|b| real(b))
                .find_map(|b| above.iter().filter(|a| real(a)).find_map(|a| hit(*b, *a)))
        } else {
            line.insert(s);
            below
                .iter()
                .chain(&above)
                .filter(|o| real(o))
                .find_map(|o| hit(e, *o))
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

/// An edge on the sweep line, ordered by height: of two edges, the one
/// that starts later is placed against the other's line (its direction
/// breaks a tie, then its index). Edges that do not cross keep this order
/// while both are on the line.
#[derive(Clone, Copy, Debug)]
struct Seg {
    l: Vec2,
    r: Vec2,
    i: usize,
}

impl Ord for Seg {
    fn cmp(&self, o: &Self) -> Ordering {
        if self.i == o.i {
            return Ordering::Equal;
        }
        let later = (o.l.x, o.l.y) >= (self.l.x, self.l.y);
        let (first, second) = if later { (self, o) } else { (o, self) };
        let d = first.r - first.l;
        let side = cross(d, second.l - first.l);
        let turn = cross(d, second.r - second.l);
        let first_below = if side != 0.0 {
            side > 0.0
        } else if turn != 0.0 {
            turn > 0.0
        } else {
            first.i < second.i
        };
        let ord = if first_below {
            Ordering::Less
        } else {
            Ordering::Greater
        };
        if later {
            ord
        } else {
            ord.reverse()
        }
    }
}

impl PartialOrd for Seg {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl PartialEq for Seg {
    fn eq(&self, o: &Self) -> bool {
        self.i == o.i
    }
}

impl Eq for Seg {}

/// Whether the vertices go round `c` one way, each edge turning less than
/// π about it: then every edge lies in a wedge of its own and the polygon
/// is simple (an `O(n)` certificate that convex and most star-shaped parts
/// pass; the sweep decides the rest).
pub fn radially_monotone(p: &[Vec2], c: Vec2) -> bool {
    use std::f64::consts::{PI, TAU};
    let n = p.len();
    let margin = 1e-9;
    let mut total = 0.0;
    for i in 0..n {
        let (a, b) = (p[i] - c, p[(i + 1) % n] - c);
        if a.norm() <= margin || b.norm() <= margin {
            return false;
        }
        // The signed turn about c, in (-π, π].
        let turn = cross(a, b).atan2(a.dot(&b));
        if turn.abs() <= margin || turn.abs() >= PI - margin {
            return false;
        }
        if i > 0 && (turn > 0.0) != (total > 0.0) {
            return false;
        }
        total += turn;
    }
    (total.abs() - TAU).abs() < 1e-6
}

/// The first pair of non-adjacent edges that intersect, trying them all
/// (`O(n²)`): the reference for [`self_intersection`].
pub fn self_intersection_naive(p: &[Vec2]) -> Option<(usize, usize)> {
    let n = p.len();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            if segments_intersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Two vertices within `eps` of each other, as indexes `i < j`: sorted by
/// `x`, each vertex is compared with those less than `eps` to its right.
pub fn near_duplicate(p: &[Vec2], eps: f64) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|a, b| p[*a].x.total_cmp(&p[*b].x));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if p[j].x - p[i].x > eps {
                break;
            }
            if (p[i] - p[j]).norm() <= eps {
                return Some((i.min(j), i.max(j)));
            }
        }
    }
    None
}

/// Order of the polygon's rotational symmetry about `center`: the largest
/// `k` such that rotating by `2π/k` maps the vertex set onto itself within
/// `eps`. Collinear vertices should be removed first.
pub fn rotational_symmetry(p: &[Vec2], center: Vec2, eps: f64) -> usize {
    let n = p.len();
    (2..=n)
        .rev()
        .filter(|k| n.is_multiple_of(*k))
        .find(|&k| {
            let (s, c) = (std::f64::consts::TAU / k as f64).sin_cos();
            p.iter().all(|v| {
                let d = v - center;
                let r = center + Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
                p.iter().any(|w| (w - r).norm() <= eps)
            })
        })
        .unwrap_or(1)
}

/// Drops vertices that lie on the line through their neighbours.
pub fn without_collinear(p: &[Vec2], eps: f64) -> Vec<Vec2> {
    let n = p.len();
    (0..n)
        .filter(|&i| {
            let (a, b, c) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
            cross(b - a, c - a).abs() / (c - a).norm().max(f64::MIN_POSITIVE) > eps
        })
        .map(|i| p[i])
        .collect()
}

/// A random simple polygon of `n` vertices, star-shaped about the origin:
/// the k-th vertex at an angle jittered within the k-th of `n` equal
/// sectors (so no gap reaches π for `n >= 4`), at a radius between 0.4 and
/// 1 times `radius`.
pub fn random_polygon(n: usize, radius: f64, rng: &mut impl rand::Rng) -> Vec<Vec2> {
    let sector = std::f64::consts::TAU / n as f64;
    (0..n)
        .map(|k| {
            let a = (k as f64 + rng.random_range(0.0..0.5)) * sector;
            let r = radius * rng.random_range(0.4..1.0);
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn polar_inertia_of_a_rectangle() {
        // (w² + h²) / 12 for a w x h rectangle about its centre, plus the
        // squared distance to the origin (parallel axes).
        let r = [v(1.0, 1.0), v(5.0, 1.0), v(5.0, 3.0), v(1.0, 3.0)];
        assert!((polar_inertia(&r) - (20.0 / 12.0 + 9.0 + 4.0)).abs() < 1e-12);
    }

    #[test]
    fn square_basics() {
        let sq = [v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)];
        assert_eq!(signed_area(&sq), 4.0);
        assert_eq!(centroid(&sq), v(1.0, 1.0));
        assert_eq!(rotational_symmetry(&sq, v(1.0, 1.0), 1e-9), 4);
        assert!(self_intersection(&sq).is_none());
        let bow = [v(0.0, 0.0), v(2.0, 2.0), v(2.0, 0.0), v(0.0, 2.0)];
        assert_eq!(self_intersection(&bow), Some((0, 2)));
    }

    /// The sweep finds a crossing exactly when trying all pairs does, on
    /// polygons of a small grid: collinear, vertical and touching edges
    /// and vertices on edges galore.
    #[test]
    fn the_sweep_agrees_with_all_pairs() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut crossing, mut simple) = (0, 0);
        for case in 0..20_000 {
            let n = rng.random_range(4..12);
            let grid = if case % 2 == 0 { 4 } else { 9 };
            let p: Vec<Vec2> = (0..n)
                .map(|_| {
                    v(
                        f64::from(rng.random_range(0..grid)),
                        f64::from(rng.random_range(0..grid)),
                    )
                })
                .collect();
            if near_duplicate(&p, 1e-9).is_some() {
                continue;
            }
            let slow = self_intersection_naive(&p);
            let fast = self_intersection(&p);
            assert_eq!(
                fast.is_some(),
                slow.is_some(),
                "{p:?}: {fast:?} vs {slow:?}"
            );
            if let Some((i, j)) = fast {
                assert!(i < j);
            }
            match slow {
                Some(_) => crossing += 1,
                None => simple += 1,
            }
        }
        assert!(
            crossing > 1000 && simple > 100,
            "{crossing} crossing, {simple} simple"
        );
        for n in [10, 100, 1000] {
            let p = random_polygon(n, 40.0, &mut rng);
            assert_eq!(self_intersection(&p), None);
            assert_eq!(self_intersection_naive(&p), None);
        }
    }

    /// What the radial certificate accepts is simple.
    #[test]
    fn radially_monotone_polygons_are_simple() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut accepted = 0;
        for case in 0..20_000 {
            let n = rng.random_range(4..10);
            let p: Vec<Vec2> = if case % 2 == 0 {
                (0..n)
                    .map(|_| {
                        v(
                            f64::from(rng.random_range(0..6)),
                            f64::from(rng.random_range(0..6)),
                        )
                    })
                    .collect()
            } else {
                let mut q = random_polygon(n, 10.0, &mut rng);
                if case % 4 == 1 {
                    q.reverse();
                }
                q
            };
            if radially_monotone(&p, centroid(&p)) {
                accepted += 1;
                assert_eq!(self_intersection_naive(&p), None, "{p:?}");
            }
        }
        assert!(accepted > 5000, "{accepted}");
    }

    #[test]
    fn near_duplicates_are_found() {
        let p = [v(0.0, 0.0), v(5.0, 0.0), v(5.0, 5.0), v(1e-12, 0.0)];
        assert_eq!(near_duplicate(&p, 1e-9), Some((0, 3)));
        assert_eq!(near_duplicate(&p[..3], 1e-9), None);
    }

    #[test]
    fn hull_of_l_shape() {
        let l = [
            v(0.0, 0.0),
            v(60.0, 0.0),
            v(60.0, 20.0),
            v(20.0, 20.0),
            v(20.0, 50.0),
            v(0.0, 50.0),
        ];
        let h = convex_hull(&l);
        assert_eq!(h.len(), 5);
        assert!(signed_area(&h) > 0.0);
        assert!(in_convex(&h, v(30.0, 30.0), 1e-9));
        assert!(!in_convex(&h, v(61.0, 30.0), 1e-9));
        assert_eq!(rotational_symmetry(&l, centroid(&l), 1e-9), 1);
    }
}
