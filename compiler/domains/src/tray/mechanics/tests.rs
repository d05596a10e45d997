//! Checks of the tray mechanics on simple parts, and of the critical
//! azimuths on random ones.

use super::*;
use crate::part::geometry::random_polygon;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A `w` x `h` rectangle centred on its centre of mass.
fn rectangle(w: f64, h: f64, friction: f64) -> Tray {
    let hull = vec![
        Vec2::new(-w / 2.0, -h / 2.0),
        Vec2::new(w / 2.0, -h / 2.0),
        Vec2::new(w / 2.0, h / 2.0),
        Vec2::new(-w / 2.0, h / 2.0),
    ];
    Tray::new(hull, 300.0, 200.0, friction, 2)
}

fn deg(a: f64) -> f64 {
    a.to_radians()
}

fn mid(w: Wall, theta: f64) -> Pose {
    Pose {
        place: Place::Mid(w),
        theta,
    }
}

#[test]
fn straight_down_a_stable_edge_stays() {
    let t = rectangle(40.0, 20.0, 0.3);
    let lying = t.flush(Wall::South, 0);
    assert_eq!(t.stable(Wall::South).len(), 2);
    let out = t
        .tilt(mid(Wall::South, lying), gravity(deg(-90.0)))
        .unwrap();
    assert_eq!(out, vec![mid(Wall::South, lying)]);
}

#[test]
fn friction_cone_decides_stick_or_slide() {
    // atan(0.3) = 16.7°: 10° off the normal sticks, 30° slides east.
    let t = rectangle(40.0, 20.0, 0.3);
    let lying = t.flush(Wall::South, 0);
    let stick = t
        .tilt(mid(Wall::South, lying), gravity(deg(-80.0)))
        .unwrap();
    assert_eq!(stick, vec![mid(Wall::South, lying)]);
    let slide = t
        .tilt(mid(Wall::South, lying), gravity(deg(-60.0)))
        .unwrap();
    assert_eq!(slide.len(), 1);
    assert_eq!(slide[0].place, Place::Corner(Corner::SouthEast));
    // The corner pose's centre is half the sides from both walls.
    let c = t.corner_center(Corner::SouthEast, slide[0].theta);
    assert!((c - Vec2::new(300.0 - 20.0, 10.0)).norm() < 1e-9, "{c:?}");
}

#[test]
fn a_tall_part_tips_over_onto_its_side() {
    // Standing on its 10 mm end, 60 mm tall: the stick line leaves the
    // base beyond atan(5 / 30) = 9.5° off the normal.
    let t = rectangle(60.0, 10.0, 1.0);
    let standing = t.flush(Wall::South, 1);
    let lying = t.flush(Wall::South, 0);
    let upright = t
        .tilt(mid(Wall::South, standing), gravity(deg(-85.0)))
        .unwrap();
    assert_eq!(upright, vec![mid(Wall::South, standing)]);
    let fallen = t
        .tilt(mid(Wall::South, standing), gravity(deg(-70.0)))
        .unwrap();
    assert_eq!(fallen.len(), 1);
    assert!(t.same(fallen[0].theta, lying), "{fallen:?}");
    assert_eq!(fallen[0].place, Place::Mid(Wall::South));
}

#[test]
fn crossing_from_an_unknown_place_ends_in_the_corner_ahead() {
    let t = rectangle(40.0, 20.0, 0.3);
    let on_north = t.flush(Wall::North, 0);
    let out = t
        .tilt(mid(Wall::North, on_north), gravity(deg(-45.0)))
        .unwrap();
    assert!(!out.is_empty());
    assert!(out
        .iter()
        .all(|p| p.place == Place::Corner(Corner::SouthEast)));
    // Nearly straight across, it may rest anywhere on the south wall, or
    // graze along the east wall into the corner (undecided, `GRAZE`).
    assert!(matches!(
        t.tilt(mid(Wall::North, on_north), gravity(deg(-89.0))),
        Err(Confusion::NoContact | Confusion::Undecided)
    ));
    assert_eq!(
        t.tilt(mid(Wall::North, on_north), gravity(deg(-91.0))),
        Err(Confusion::NoContact)
    );
}

#[test]
fn a_corner_pose_crosses_to_a_known_landing() {
    let t = rectangle(40.0, 20.0, 0.3);
    let theta = t.flush(Wall::South, 0);
    let corner = Pose {
        place: Place::Corner(Corner::SouthWest),
        theta,
    };
    // Straight north from the south-west corner: it lands against the
    // north wall, and slides back west (the tilt leans 30° west).
    let out = t.tilt(corner, gravity(deg(120.0))).unwrap();
    assert_eq!(out.len(), 1);
    assert_eq!(out[0].place, Place::Corner(Corner::NorthWest));
}

/// A part that tips while it slides races the slide to the corner
/// ahead; whether it is flush by then depends on speeds the model does
/// not have (the engine's parts often arrive mid-tip).
#[test]
fn tipping_while_sliding_is_undecided() {
    // Standing on its 10 mm end and sliding (30° off the normal, past
    // the 16.7° cone): the cone's line leaves the base, so it tips too.
    let t = rectangle(60.0, 10.0, 0.3);
    let standing = t.flush(Wall::South, 1);
    assert_eq!(
        t.tilt(mid(Wall::South, standing), gravity(deg(-60.0))),
        Err(Confusion::Undecided)
    );
    // A triangle in the south-west corner, flush on the south wall,
    // touching the west wall with a vertex, sent north along the west
    // wall: it must turn to lie flush on it while it slides.
    let pts = [
        Vec2::new(0.0, 0.0),
        Vec2::new(40.0, 0.0),
        Vec2::new(10.0, 25.0),
    ];
    let com = crate::part::geometry::centroid(&pts);
    let t = Tray::new(pts.iter().map(|p| p - com).collect(), 300.0, 200.0, 0.0, 1);
    let corner = Pose {
        place: Place::Corner(Corner::SouthWest),
        theta: t.flush(Wall::South, 0),
    };
    // Pressed lightly into the west wall, the slide wins the race.
    assert_eq!(
        t.tilt(corner, gravity(deg(95.0))),
        Err(Confusion::Undecided)
    );
    // Pressed hard, it is flush long before it nears the north wall.
    let out = t.tilt(corner, gravity(deg(150.0))).unwrap();
    assert!(
        out.iter()
            .all(|p| p.place == Place::Corner(Corner::NorthWest)),
        "{out:?}"
    );
    // In between, the race is lost exactly where the limit says.
    let center = t.corner_center(Corner::SouthWest, corner.theta);
    let (_, tips) = t
        .tip_over(Wall::West, corner.theta, Wall::West.out())
        .unwrap();
    assert!(!tips.is_empty());
    // The sign of north along the west wall.
    let sigma = Wall::West.along().y;
    let x = t.race_limit(Wall::West, sigma, corner.theta, &tips, center, 0.0);
    let at = |x: f64| {
        let u = Wall::West.out() + x * sigma * Wall::West.along();
        t.tilt(corner, u / u.norm())
    };
    assert!(at(x * 0.99).is_ok(), "{x}");
    assert_eq!(at(x * 1.01), Err(Confusion::Undecided));
}

/// Within a class of azimuths every pose has the same outcome: the
/// critical azimuths are all the boundaries there are.
#[test]
fn outcomes_are_constant_between_critical_azimuths() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut checked = 0;
    for n in [3, 4, 6, 9] {
        let pts = random_polygon(n, 20.0, &mut rng);
        let com = crate::part::geometry::centroid(&pts);
        let hull: Vec<Vec2> = crate::part::geometry::convex_hull(&pts)
            .iter()
            .map(|p| p - com)
            .collect();
        // Wall friction, and the bottom's friction at a tilt size.
        for (friction, bottom, tilt) in [
            (0.0, 0.0, 10.0),
            (0.3, 0.0, 10.0),
            (0.0, 0.2, 20.0),
            (0.3, 0.15, 15.0),
        ] {
            let t =
                Tray::new(hull.clone(), 400.0, 300.0, friction, 1).with_bottom(bottom, deg(tilt));
            let mut poses: Vec<Pose> = Vec::new();
            for w in WALLS {
                for theta in t.stable(w) {
                    poses.push(mid(w, theta));
                    for c in CORNERS.into_iter().filter(|c| c.walls().contains(&w)) {
                        poses.push(Pose {
                            place: Place::Corner(c),
                            theta,
                        });
                    }
                }
            }
            let critical = t.critical(&poses);
            let reps = t.classes(&poses, 0.0);
            for _ in 0..200 {
                let psi = rng.random_range(0.0..TAU);
                let k = critical.partition_point(|c| *c < psi);
                let (lo, hi) = match k {
                    0 => (critical[critical.len() - 1] - TAU, critical[0]),
                    k if k == critical.len() => (critical[k - 1], critical[0] + TAU),
                    k => (critical[k - 1], critical[k]),
                };
                if (psi - lo).min(hi - psi) < 1e-6 {
                    continue;
                }
                let mid_angle = ((lo + hi) / 2.0).rem_euclid(TAU);
                let rep = reps
                    .iter()
                    .map(|c| c.0)
                    .find(|r| (r - mid_angle).abs() < 1e-9)
                    .expect("a representative per class");
                for p in &poses {
                    let a = t.tilt(*p, gravity(psi));
                    let b = t.tilt(*p, gravity(rep));
                    assert_eq!(
                        a, b,
                        "n {n} mu {friction} bottom {bottom} pose {p:?} at {psi} vs {rep}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 10000, "{checked}");
}

/// A crossing's shares against a grid of places along the wall, each
/// place's first wall found vertex by vertex: every midpoint place is
/// assigned by the wall it reaches first, so a share is within one cell
/// (1 / places) of the grid's fraction, bar the cell the tie falls in.
#[test]
fn crossing_shares_are_the_fractions_of_places_reaching_each_wall_first() {
    let places = 2000;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut compared, mut mixed) = (0, 0);
    for _ in 0..200 {
        let hull = random_polygon(rng.random_range(3..8), 20.0, &mut rng);
        let tray = Tray::new(hull, 200.0, 150.0, 0.3, 1);
        let w = WALLS[rng.random_range(0..4)];
        let Some(theta) = tray.stable(w).first().copied() else {
            continue;
        };
        let psi = rng.random_range(0.0..std::f64::consts::TAU);
        let u = gravity(psi);
        if u.dot(&w.out()) >= 0.0 {
            continue;
        }
        let Ok(ahead) = tray.crossing(w, theta, u) else {
            continue;
        };
        let walls: Vec<Wall> = WALLS
            .into_iter()
            .filter(|x| u.dot(&x.out()) > 0.0)
            .collect();
        assert_eq!(walls.len(), ahead.len());
        let (lo, hi) = tray.wall_range(w, theta);
        let points = tray.points(theta);
        let mut first = vec![0usize; walls.len()];
        for k in 0..places {
            let a = lo + (k as f64 + 0.5) * (hi - lo) / places as f64;
            let c = tray.wall_center(w, theta, a);
            let time = |x: &Wall| {
                points
                    .iter()
                    .map(|p| (tray.offset(*x) - (c + p).dot(&x.out())) / u.dot(&x.out()))
                    .fold(f64::INFINITY, f64::min)
            };
            let k = (0..walls.len())
                .min_by(|i, j| time(&walls[*i]).total_cmp(&time(&walls[*j])))
                .unwrap();
            first[k] += 1;
        }
        let total: f64 = ahead.iter().map(|s| s.0).sum();
        assert!((total - 1.0).abs() < 1e-9, "shares add up to {total}");
        for ((share, _), n) in ahead.iter().zip(&first) {
            let f = *n as f64 / places as f64;
            assert!(
                (share - f).abs() <= 1.0 / places as f64 + 1e-9,
                "{share} vs {f}"
            );
        }
        compared += 1;
        mixed += usize::from(ahead.iter().any(|s| s.0 > 0.05 && s.0 < 0.95));
    }
    assert!(
        compared >= 20 && mixed >= 5,
        "{compared} crossings compared, {mixed} mixed"
    );
}

/// The bottom's friction against the in-plane gravity, `μb / tan θ`: a
/// part pressed on a frictionless wall slides along it only where the
/// push along the wall beats it, with the model's slack either side.
#[test]
fn the_bottom_holds_a_part_until_the_push_along_the_wall_beats_it() {
    let t = rectangle(60.0, 20.0, 0.0).with_bottom(0.2, deg(20.0));
    let k = 0.2 / deg(20.0).tan();
    let flat = mid(Wall::South, t.flush(Wall::South, 0));
    // Gravity `a` off the south wall's normal, toward the east: the push
    // along the wall is sin a.
    let at = |a: f64| {
        let down = Wall::South.out();
        t.tilt(flat, gravity(down.y.atan2(down.x) + a))
    };
    let stays = at((k * (1.0 - BOTTOM_SLACK) * 0.99).asin()).unwrap();
    assert_eq!(stays.len(), 1);
    assert_eq!(stays[0].place, Place::Mid(Wall::South));
    assert_eq!(at(k.asin()), Err(Confusion::Undecided));
    let slides = at((k * (1.0 + BOTTOM_SLACK) * 1.01).asin()).unwrap();
    assert!(
        slides
            .iter()
            .all(|p| p.place == Place::Corner(Corner::SouthEast)),
        "{slides:?}"
    );
    // On a frictionless bottom the least push slides it.
    let free = rectangle(60.0, 20.0, 0.0);
    let down = Wall::South.out();
    let out = free
        .tilt(flat, gravity(down.y.atan2(down.x) + deg(1.0)))
        .unwrap();
    assert!(out
        .iter()
        .all(|p| p.place == Place::Corner(Corner::SouthEast)));
}

/// Below the bottom's friction angle nothing moves, from any pose; at it
/// the model will not say.
#[test]
fn below_the_friction_angle_nothing_moves() {
    let t = rectangle(60.0, 20.0, 0.3);
    let flat = mid(Wall::South, t.flush(Wall::South, 0));
    let across = gravity(deg(120.0));
    let held = t.clone().with_bottom(0.5, deg(20.0));
    assert_eq!(held.tilt(flat, across), Ok(vec![flat]));
    let edge = t.clone().with_bottom(deg(20.0).tan(), deg(20.0));
    assert_eq!(edge.tilt(flat, across), Err(Confusion::Undecided));
    // Across the tray to the north-west corner, sliding on either wall.
    let free = t.with_bottom(0.05, deg(20.0));
    let out = free.tilt(flat, across).unwrap();
    assert!(
        !out.is_empty()
            && out
                .iter()
                .all(|p| p.place == Place::Corner(Corner::NorthWest)),
        "{out:?}"
    );
}

/// A tall bar standing on its end, gravity 20° off the wall's normal
/// (wall friction 0.6 keeps it from sliding): on a frictionless bottom it
/// tips over. With the bottom's friction `k` (against the in-plane
/// gravity) it rests where the wall's least friction line meets its base,
/// `sin a - (w/h) cos a <= k` at the bottom's least; it tips where
/// gravity's moment about the base's corner `p`, `(h/2)(sin a - (w/h) cos
/// a)`, beats `k r̄ₚ` at the bottom's most; in between, undecided.
#[test]
fn a_tip_must_beat_the_bottoms_moment() {
    let (w, h) = (10.0, 60.0);
    let bar = rectangle(w, h, 0.6);
    let standing = mid(Wall::South, bar.flush(Wall::South, 0));
    assert!(bar.same(standing.theta, 0.0));
    let a = deg(20.0);
    let down = Wall::South.out();
    let u = gravity(down.y.atan2(down.x) + a);
    let free = bar.tilt(standing, u).unwrap();
    assert!(free.iter().all(|p| p.place == Place::Mid(Wall::South)));
    assert!(free.iter().all(|p| !bar.same(p.theta, standing.theta)));
    let excess = a.sin() - w / h * a.cos();
    let p = Vec2::new(w / 2.0, -h / 2.0);
    let about_p: Vec<Vec2> = bar.hull.iter().map(|q| q - p).collect();
    let moment_k = (h / 2.0) * excess / mean_distance(&about_p);
    // `k` such that the bottom's most is `k (1 + slack)`, its least
    // `k (1 - slack)`; the tilt is 30°.
    let tilt = deg(30.0);
    let at = |k: f64| {
        bar.clone()
            .with_bottom(k * tilt.tan(), tilt)
            .tilt(standing, u)
    };
    assert_eq!(at(moment_k / (1.0 + BOTTOM_SLACK) * 0.95), Ok(free));
    let between = excess / (1.0 - BOTTOM_SLACK) * 0.95;
    assert!(
        between * (1.0 + BOTTOM_SLACK) > moment_k,
        "{between} {moment_k}"
    );
    assert_eq!(at(between), Err(Confusion::Undecided));
    assert_eq!(at(excess / (1.0 - BOTTOM_SLACK) * 1.05), Ok(vec![standing]));
}

/// The mean distance of a square's area from its centre, against its
/// closed form `(√2 + ln(1 + √2)) / 3` per half side.
#[test]
fn mean_distance_of_a_square() {
    let square = [
        Vec2::new(-1.0, -1.0),
        Vec2::new(1.0, -1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(-1.0, 1.0),
    ];
    let exact = (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 3.0;
    assert!((mean_distance(&square) - exact).abs() < 1e-6 * exact);
}
