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
    let mut keys: Vec<(u64, u64)> = points
        .iter()
        .map(|v| (ordered(v.x), ordered(v.y)))
        .collect();
    keys.sort_unstable();
    let mut pts: Vec<Vec2> = keys
        .into_iter()
        .map(|(x, y)| Vec2::new(unordered(x), unordered(y)))
        .collect();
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

/// The largest distance between two vertices of a convex polygon
/// (counter-clockwise, no collinear vertices): for each edge, the vertex
/// farthest from its line advances monotonically round the hull (rotating
/// calipers), and the farthest pair is among those antipodal pairs.
pub fn hull_diameter(h: &[Vec2]) -> f64 {
    let n = h.len();
    if n < 3 {
        return h
            .iter()
            .flat_map(|a| h.iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
    }
    let mut best: f64 = 0.0;
    let mut j = 1;
    // Each vertex is passed at most twice round; the bound guards against
    // a hull that is not strictly convex.
    let mut steps = 0;
    for i in 0..n {
        let e = h[(i + 1) % n] - h[i];
        while steps < 2 * n && cross(e, h[(j + 1) % n] - h[j]) > 0.0 {
            j = (j + 1) % n;
            steps += 1;
        }
        best = best
            .max((h[i] - h[j]).norm())
            .max((h[(i + 1) % n] - h[j]).norm());
    }
    best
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
    // Centres worth trying for the certificate: a part's own centroid, the
    // origin of its drawing, which parts are often drawn around, and then
    // points of its kernel found by linear programming (a spiky star).
    if n < 4
        || [centroid(p), Vec2::zeros()]
            .into_iter()
            .any(|c| radially_monotone(p, c))
        || super::kernel::kernel_points(p).any(|c| radially_monotone(p, c))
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

/// Two vertices within `eps` of each other, as indexes `i < j`: a sweep
/// in `x` keeps the vertices less than `eps` to the left ordered by `y`,
/// and each vertex is compared with those of them less than `eps` above
/// or below it, `O(n log n)` (points in that box more than `eps` apart are
/// few, so each comparison that fails costs O(1) amortised).
pub fn near_duplicate(p: &[Vec2], eps: f64) -> Option<(usize, usize)> {
    let mut keyed: Vec<(u64, usize)> = p.iter().map(|v| ordered(v.x)).zip(0..).collect();
    keyed.sort_unstable();
    let order: Vec<usize> = keyed.into_iter().map(|(_, i)| i).collect();
    // Runs of vertices each within `eps` in x of the one before: vertices
    // of different runs are farther apart than that, so each run of two
    // or more is swept alone (most vertices of a curved part are alone).
    let mut start = 0;
    for k in 1..=order.len() {
        let apart = order
            .get(k)
            .is_none_or(|&i| p[i].x - p[order[k - 1]].x > eps);
        if apart {
            if k - start >= 2 {
                if let Some(pair) = near_in_run(p, &order[start..k], eps) {
                    return Some(pair);
                }
            }
            start = k;
        }
    }
    None
}

/// [`near_duplicate`] over the vertices `order` (sorted by x).
fn near_in_run(p: &[Vec2], order: &[usize], eps: f64) -> Option<(usize, usize)> {
    let key = |i: usize| (Total(p[i].y), i);
    let mut window: BTreeSet<(Total, usize)> = BTreeSet::new();
    let mut left = 0;
    for &i in order {
        while p[i].x - p[order[left]].x > eps {
            window.remove(&key(order[left]));
            left += 1;
        }
        let from = (Total(p[i].y - eps), 0);
        let to = (Total(p[i].y + eps), usize::MAX);
        for &(_, j) in window.range(from..=to) {
            if (p[i] - p[j]).norm() <= eps {
                return Some((i.min(j), i.max(j)));
            }
        }
        window.insert(key(i));
    }
    None
}

/// `x`'s bits as an integer in the order of `f64::total_cmp` (the sign
/// bit flipped for positive numbers, all bits for negative ones): integer
/// keys sort faster than comparisons of floats.
fn ordered(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The `f64` of an [`ordered`] key.
fn unordered(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// An `f64` ordered by `total_cmp`, for keys.
#[derive(Clone, Copy, Debug)]
struct Total(f64);

impl Ord for Total {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0)
    }
}

impl PartialOrd for Total {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl PartialEq for Total {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o).is_eq()
    }
}

impl Eq for Total {}

/// Order of the polygon's rotational symmetry about `center`: the largest
/// `k` such that rotating by `2π/k` maps the polygon onto itself within
/// `eps`. A rotation that does maps the outline's vertex cycle onto itself
/// shifted, so each divisor `k` of `n` costs `O(n)`: the shift is where
/// vertex 0 lands, and every other vertex is checked against its image.
/// Collinear vertices should be removed first.
pub fn rotational_symmetry(p: &[Vec2], center: Vec2, eps: f64) -> usize {
    let n = p.len();
    let turn = |v: Vec2, (s, c): (f64, f64)| {
        let d = v - center;
        center + Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y)
    };
    // Vertex 0's image is within `eps` of a vertex only if that vertex is
    // within `eps` of its distance from the centre: the nearest vertex is
    // sought among those (as among all, when it is near enough to pass).
    let radius: Vec<f64> = p.iter().map(|v| (v - center).norm()).collect();
    let near = |j: &usize| (radius[*j] - radius[0]).abs() <= eps;
    (2..=n)
        .rev()
        .filter(|k| n.is_multiple_of(*k))
        .find(|&k| {
            let sc = (std::f64::consts::TAU / k as f64).sin_cos();
            let first = turn(p[0], sc);
            let Some(shift) = (0..n)
                .filter(near)
                .min_by(|a, b| (p[*a] - first).norm().total_cmp(&(p[*b] - first).norm()))
            else {
                return false;
            };
            (0..n).all(|i| (turn(p[i], sc) - p[(i + shift) % n]).norm() <= eps)
        })
        .unwrap_or(1)
}

/// Drops the vertices that lie within `eps` of the line through the last
/// vertex kept before them and the next vertex, in one pass round the
/// outline from a corner of the hull (the vertex farthest from their mean),
/// which is tested last against its kept neighbours.
pub fn without_collinear(p: &[Vec2], eps: f64) -> Vec<Vec2> {
    let n = p.len();
    if n < 3 {
        return p.to_vec();
    }
    let mean = p.iter().fold(Vec2::zeros(), |s, v| s + v) / n as f64;
    let start = (0..n)
        .max_by(|a, b| (p[*a] - mean).norm().total_cmp(&(p[*b] - mean).norm()))
        .unwrap_or(0);
    let off = |a: Vec2, b: Vec2, c: Vec2| {
        cross(b - a, c - a).abs() / (c - a).norm().max(f64::MIN_POSITIVE)
    };
    let mut kept = vec![p[start]];
    for k in 1..n {
        let (b, c) = (p[(start + k) % n], p[(start + k + 1) % n]);
        let a = kept[kept.len() - 1];
        if off(a, b, c) > eps {
            kept.push(b);
        }
    }
    // The start vertex itself, against its kept neighbours.
    if kept.len() >= 3 && off(kept[kept.len() - 1], kept[0], kept[1]) <= eps {
        kept.remove(0);
    }
    kept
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
mod tests;
