//! Tests of the polygon geometry, against brute force where it has one.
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

/// The old vertex-set test of symmetry, `O(n²)` per order: the reference.
fn symmetry_naive(p: &[Vec2], center: Vec2, eps: f64) -> usize {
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

/// Symmetry by the cyclic shift agrees with the vertex-set test on
/// polygons made of `k` copies of a random arm, and on random ones.
#[test]
fn symmetry_agrees_with_the_vertex_sets() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for case in 0..400 {
        let k = rng.random_range(1..7);
        let arm = rng.random_range(1..6);
        let mut p = Vec::new();
        let radii: Vec<f64> = (0..arm).map(|_| rng.random_range(1.0..5.0)).collect();
        for j in 0..k * arm {
            let a = std::f64::consts::TAU * j as f64 / (k * arm) as f64;
            let r = if case % 3 == 0 { 3.0 } else { radii[j % arm] };
            p.push(v(r * a.cos(), r * a.sin()));
        }
        if p.len() < 3 || self_intersection_naive(&p).is_some() {
            continue;
        }
        let c = centroid(&p);
        assert_eq!(
            rotational_symmetry(&p, c, 1e-7),
            symmetry_naive(&p, c, 1e-7),
            "{p:?}"
        );
    }
    // A regular 100,000-gon keeps all its vertices and its symmetry.
    let n = 100_000;
    let p: Vec<Vec2> = (0..n)
        .map(|j| {
            let a = std::f64::consts::TAU * j as f64 / n as f64;
            v(50.0 * a.cos(), 50.0 * a.sin())
        })
        .collect();
    let simple = without_collinear(&p, 1e-12 * 100.0);
    assert_eq!(simple.len(), n);
    assert_eq!(rotational_symmetry(&simple, Vec2::zeros(), 1e-7 * 100.0), n);
}

/// Collinear vertices go, corners stay, whichever vertex comes first.
#[test]
fn collinear_vertices_are_dropped() {
    let mut p = vec![
        v(0.0, 0.0),
        v(1.0, 0.0),
        v(2.0, 0.0),
        v(2.0, 1.0),
        v(2.0, 2.0),
        v(1.0, 2.0),
        v(0.0, 2.0),
        v(0.0, 1.0),
    ];
    for _ in 0..p.len() {
        let mut s = without_collinear(&p, 1e-12);
        s.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        assert_eq!(s, [v(0.0, 0.0), v(0.0, 2.0), v(2.0, 0.0), v(2.0, 2.0)]);
        p.rotate_left(1);
    }
}

/// The sweep for near duplicates agrees with all pairs, also where many
/// vertices share an `x` (which made the old scan quadratic).
#[test]
fn near_duplicates_agree_with_all_pairs() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    for _ in 0..3000 {
        let n = rng.random_range(2..12);
        let p: Vec<Vec2> = (0..n)
            .map(|_| {
                v(
                    f64::from(rng.random_range(0..3)),
                    f64::from(rng.random_range(0..4)) * 0.4e-9,
                )
            })
            .collect();
        let slow = (0..n).any(|i| (i + 1..n).any(|j| (p[i] - p[j]).norm() <= 1e-9));
        assert_eq!(near_duplicate(&p, 1e-9).is_some(), slow, "{p:?}");
    }
    let column: Vec<Vec2> = (0..200_000).map(|i| v(0.0, f64::from(i))).collect();
    let start = std::time::Instant::now();
    assert_eq!(near_duplicate(&column, 1e-9), None);
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
}

/// The calipers' diameter is the largest distance between hull vertices.
#[test]
fn hull_diameter_is_the_farthest_pair() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
    for _ in 0..500 {
        let n = rng.random_range(3..40);
        let pts: Vec<Vec2> = (0..n)
            .map(|_| v(rng.random_range(-9.0..9.0), rng.random_range(-3.0..3.0)))
            .collect();
        let h = convex_hull(&pts);
        let brute = h
            .iter()
            .flat_map(|a| h.iter().map(move |b| (a - b).norm()))
            .fold(0.0, f64::max);
        assert_eq!(hull_diameter(&h), brute, "{h:?}");
    }
}

/// The integer keys sort as `total_cmp` does and give back the number.
#[test]
fn ordered_keys_sort_as_total_cmp() {
    let xs = [
        f64::NEG_INFINITY,
        -1e300,
        -2.5,
        -f64::MIN_POSITIVE,
        -5e-324,
        -0.0,
        0.0,
        5e-324,
        1.0,
        1e300,
        f64::INFINITY,
        f64::NAN,
    ];
    for a in xs {
        assert_eq!(unordered(ordered(a)).to_bits(), a.to_bits());
        for b in xs {
            assert_eq!(ordered(a).cmp(&ordered(b)), a.total_cmp(&b), "{a} {b}");
        }
    }
}

/// A random star, moved so that neither its centroid nor the origin
/// is in its kernel often: the linear program finds a centre the
/// certificate accepts on every one.
#[test]
fn a_spiky_star_has_a_kernel_point_the_certificate_accepts() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for n in [10, 100, 1000, 10_000] {
        let p: Vec<Vec2> = random_polygon(n, 40.0, &mut rng)
            .into_iter()
            .map(|v| v + Vec2::new(17.0, -5.0))
            .collect();
        let mut cw = p.clone();
        cw.reverse();
        for q in [&p, &cw] {
            let c = crate::part::kernel::kernel_points(q).find(|c| radially_monotone(q, *c));
            assert!(c.is_some(), "{n} vertices: no kernel point");
            // The part's centroid does not do at this size: the sweep
            // would have had to decide it.
            if n >= 1000 {
                assert!(!radially_monotone(q, centroid(q)), "{n} vertices");
            }
        }
    }
}

/// A comb (not star-shaped) has no kernel: none is offered.
#[test]
fn a_comb_has_no_kernel_point() {
    let mut p = vec![Vec2::new(0.0, 0.0), Vec2::new(50.0, 0.0)];
    for k in (0..5).rev() {
        let x = 10.0 * f64::from(k);
        p.extend([
            Vec2::new(x + 10.0, 30.0),
            Vec2::new(x + 6.0, 30.0),
            Vec2::new(x + 6.0, 5.0),
            Vec2::new(x, 5.0),
        ]);
    }
    assert_eq!(self_intersection_naive(&p), None);
    assert_eq!(crate::part::kernel::kernel_points(&p).count(), 0, "{p:?}");
}
