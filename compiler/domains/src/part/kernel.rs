//! A point of a polygon's kernel (the points that see the whole outline),
//! found by linear programming: the certificate of simplicity
//! (`geometry::radially_monotone`) needs a centre the vertices go
//! round, and a star-shaped part whose centroid is not in its kernel (a
//! spiky random star) would otherwise go to the sweep.

use nalgebra::Vector2;

type Vec2 = Vector2<f64>;

/// z-component of the cross product (as [`super::geometry`] has it: this
/// module stands below the geometry, which uses it).
fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Twice the signed area (positive for counter-clockwise).
fn twice_area(p: &[Vec2]) -> f64 {
    p.iter()
        .zip(p.iter().cycle().skip(1))
        .map(|(a, b)| cross(*a, *b))
        .sum()
}

/// A half-plane `n · c >= d`, `n` of unit length.
#[derive(Clone, Copy)]
struct Half {
    n: Vec2,
    d: f64,
}

/// The margins tried, as shares of the part's size: a centre this far
/// inside every edge's line turns by a measurable angle along each edge.
const MARGINS: [f64; 3] = [1e-7, 1e-5, 1e-3];

/// Past this many constraint visits per edge, the linear program gives up
/// (its expected cost is a few per edge; a fixed order can be unlucky).
const WORK_PER_EDGE: usize = 64;

/// Points at least a margin ([`MARGINS`], smallest first) inside every
/// edge's line of the polygon `p` (either winding, no zero-length edges),
/// which the vertices then go round one way: none when there is none with
/// the smallest margin, and none past a margin for which there is none or
/// the search gave up. The points are not checked here: the caller's
/// certificate checks each.
pub fn kernel_points(p: &[Vec2]) -> impl Iterator<Item = Vec2> + '_ {
    let n = p.len();
    let sign = if twice_area(p) >= 0.0 { 1.0 } else { -1.0 };
    let (lo, hi) = p
        .iter()
        .fold((p[0], p[0]), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
    let size = (hi - lo).max();
    let mut order: Vec<usize> = (0..n).collect();
    shuffle(&mut order);
    let edges: Vec<(Vec2, Vec2)> = order
        .iter()
        .map(|&i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            let e = b - a;
            let normal = Vec2::new(-e.y, e.x) * (sign / e.norm());
            (normal, a)
        })
        .collect();
    let mut feasible = true;
    MARGINS.into_iter().map_while(move |share| {
        if !feasible || !size.is_finite() || size <= 0.0 {
            return None;
        }
        let t = share * size;
        let mut halves = box_halves(lo, hi);
        halves.extend(edges.iter().map(|&(n, a)| Half {
            n,
            d: n.dot(&a) + t,
        }));
        let c = seidel(&halves, 1e-12 * size);
        feasible = c.is_some();
        c
    })
}

/// The four sides of the box `lo..hi`, which bound the program.
fn box_halves(lo: Vec2, hi: Vec2) -> Vec<Half> {
    let h = |x: f64, y: f64, d: f64| Half {
        n: Vec2::new(x, y),
        d,
    };
    vec![
        h(1.0, 0.0, lo.x),
        h(-1.0, 0.0, -hi.x),
        h(0.0, 1.0, lo.y),
        h(0.0, -1.0, -hi.y),
    ]
}

/// A point in every half-plane (within `tol`), the first four being a
/// box: Seidel's incremental linear program, maximising a fixed direction;
/// a constraint the point breaks moves it to that constraint's line, to
/// the best point there that keeps the constraints before it.
fn seidel(h: &[Half], tol: f64) -> Option<Vec2> {
    let f = Vec2::new(0.6, 0.8);
    let (first, rest) = h.split_at(4);
    let mut c = Vec2::new(
        if f.x > 0.0 { -first[1].d } else { first[0].d },
        if f.y > 0.0 { -first[3].d } else { first[2].d },
    );
    let mut budget = WORK_PER_EDGE.saturating_mul(h.len());
    for (k, hi) in rest.iter().enumerate() {
        if hi.n.dot(&c) >= hi.d - tol {
            continue;
        }
        let before = &h[..4 + k];
        budget = budget.checked_sub(before.len())?;
        c = on_line(*hi, before, f, tol)?;
    }
    Some(c)
}

/// The best point (along `f`) on the line `n · c = d` of `line` within
/// the half-planes `before`; `None` when they leave none of it.
fn on_line(line: Half, before: &[Half], f: Vec2, tol: f64) -> Option<Vec2> {
    let q = line.n * line.d;
    let u = Vec2::new(-line.n.y, line.n.x);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for b in before {
        let a = b.n.dot(&u);
        let rhs = b.d - b.n.dot(&q);
        if a.abs() <= 1e-15 {
            if rhs > tol {
                return None;
            }
        } else if a > 0.0 {
            lo = lo.max(rhs / a);
        } else {
            hi = hi.min(rhs / a);
        }
    }
    if lo > hi || !lo.is_finite() || !hi.is_finite() {
        return None;
    }
    let s = if cross(line.n, f) >= 0.0 { hi } else { lo };
    Some(q + u * s)
}

/// A fixed shuffle (xorshift), so that results do not depend on a seed.
fn shuffle(v: &mut [usize]) {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    for i in (1..v.len()).rev() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let j = usize::try_from(state % (i as u64 + 1)).unwrap_or(0);
        v.swap(i, j);
    }
}
