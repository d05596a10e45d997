//! Random task files, as TOML text, over the space a user can write: every
//! domain's sections and optional keys, with values drawn from the whole of
//! each documented range. Every task is valid (the generator checks the
//! constraints the readers state), so `gwn plan` exiting 1 is a fault.

use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

pub type Rng8 = ChaCha8Rng;

/// A float as TOML reads it back exactly (`{:?}` always has a `.` or an
/// exponent, so TOML never takes it for an integer).
pub fn f(x: f64) -> String {
    format!("{x:?}")
}

/// A TOML basic string.
pub fn q(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn list(items: impl IntoIterator<Item = String>) -> String {
    format!("[{}]", items.into_iter().collect::<Vec<_>>().join(", "))
}

// ---- finite ----------------------------------------------------------

/// A state, action or reading name: plain, spaced, quoted or non-ASCII, as
/// users write them.
fn name(rng: &mut Rng8, stem: &str, i: usize) -> String {
    match rng.random_range(0..10) {
        0 => format!("{stem} {i}"),
        1 => format!("{stem}-\u{e9}t\u{e0}t-{i}"),
        2 => format!("{stem}\"{i}\""),
        _ => format!("{stem}{i}"),
    }
}

/// A non-empty random subset of `0..n`, about `p` of it.
fn subset(rng: &mut Rng8, n: usize, p: f64) -> Vec<usize> {
    let mut s: Vec<usize> = (0..n).filter(|_| rng.random_bool(p.min(1.0))).collect();
    if s.is_empty() {
        s.push(rng.random_range(0..n));
    }
    s
}

/// A finite task as drawn: states `0..n`, each action's effect per state
/// (`None`: it stays), each sensor's readings per state.
pub struct Finite {
    pub n: usize,
    pub initial: Vec<usize>,
    pub goals: Vec<Vec<usize>>,
    pub actions: Vec<Vec<Option<Vec<usize>>>>,
    /// (readings, consistent readings per state)
    pub sensors: Vec<(usize, Vec<Vec<usize>>)>,
}

/// Random graphs: any state may lead anywhere, effects may be left out
/// (the state stays) or nondeterministic, sensors noisy or useless, goals
/// several and initial sets partial; many are unsolvable.
pub fn finite(rng: &mut Rng8) -> Finite {
    let n = match rng.random_range(0..20) {
        0 => rng.random_range(60..=70), // across the first bitset word
        1 => 1,
        _ => rng.random_range(2..=12),
    };
    let initial = if rng.random_bool(0.5) {
        (0..n).collect()
    } else {
        subset(rng, n, 0.5)
    };
    let goals = (0..rng.random_range(1..=3))
        .map(|_| subset(rng, n, 1.5 / n as f64))
        .collect();
    let nondeterminism = [0.0, 0.2, 0.5][rng.random_range(0..3)];
    let actions = (0..rng.random_range(0..=4))
        .map(|_| {
            (0..n)
                .map(|_| {
                    if rng.random_bool(0.2) {
                        return None;
                    }
                    let mut to = vec![rng.random_range(0..n)];
                    while rng.random_bool(nondeterminism) && to.len() < n {
                        let x = rng.random_range(0..n);
                        if !to.contains(&x) {
                            to.push(x);
                        }
                    }
                    Some(to)
                })
                .collect()
        })
        .collect();
    let sensors = (0..rng.random_range(0..=3))
        .map(|_| {
            let k = rng.random_range(1..=4);
            let noise = [0.0, 0.2, 0.5][rng.random_range(0..3)];
            let consistent = (0..n)
                .map(|_| {
                    if rng.random_bool(noise) {
                        subset(rng, k, 0.6)
                    } else {
                        vec![rng.random_range(0..k)]
                    }
                })
                .collect();
            (k, consistent)
        })
        .collect();
    Finite {
        n,
        initial,
        goals,
        actions,
        sensors,
    }
}

impl Finite {
    pub fn toml(&self, rng: &mut Rng8, title: &str) -> String {
        let states: Vec<String> = (0..self.n).map(|i| name(rng, "s", i)).collect();
        let pick = |ix: &[usize]| list(ix.iter().map(|&i| q(&states[i])));
        let mut t = String::new();
        writeln!(t, "domain = \"finite\"\nname = {}\n[finite]", q(title)).unwrap();
        writeln!(t, "states = {}", list(states.iter().map(|s| q(s)))).unwrap();
        writeln!(t, "initial = {}", pick(&self.initial)).unwrap();
        writeln!(t, "goals = {}", list(self.goals.iter().map(|g| pick(g)))).unwrap();
        for (a, effect) in self.actions.iter().enumerate() {
            let effect: Vec<String> = effect
                .iter()
                .enumerate()
                .filter_map(|(s, to)| Some(format!("{} = {}", q(&states[s]), pick(to.as_ref()?))))
                .collect();
            writeln!(
                t,
                "[[finite.action]]\nname = {}\neffect = {{ {} }}",
                q(&name(rng, "act", a)),
                effect.join(", ")
            )
            .unwrap();
        }
        for (d, (k, consistent)) in self.sensors.iter().enumerate() {
            let readings: Vec<String> = (0..*k).map(|r| format!("r{r}")).collect();
            let consistent: Vec<String> = consistent
                .iter()
                .enumerate()
                .map(|(s, rs)| {
                    let rs = list(rs.iter().map(|&r| q(&readings[r])));
                    format!("{} = {rs}", q(&states[s]))
                })
                .collect();
            writeln!(
                t,
                "[[finite.sensor]]\nname = {}\nreadings = {}\nconsistent = {{ {} }}",
                q(&name(rng, "sense", d)),
                list(readings.iter().map(|r| q(r))),
                consistent.join(", ")
            )
            .unwrap();
        }
        t
    }

    /// The fewest worst-case steps of any plan (`None`: no winning
    /// strategy), by value iteration over every belief; `None` too when
    /// the task is too large for that (over 14 states).
    pub fn optimum(&self) -> Option<Option<u32>> {
        if self.n > 14 {
            return None;
        }
        let full = (1usize << self.n) - 1;
        let mask = |ix: &[usize]| ix.iter().fold(0usize, |m, &i| m | 1 << i);
        let goals: Vec<usize> = self.goals.iter().map(|g| mask(g)).collect();
        let image = |a: &[Option<Vec<usize>>], b: usize| {
            (0..self.n)
                .filter(|s| b >> s & 1 == 1)
                .fold(0, |m, s| m | a[s].as_ref().map_or(1 << s, |to| mask(to)))
        };
        let mut v: Vec<u32> = (0..=full)
            .map(|b| {
                if goals.iter().any(|g| b & !g == 0) {
                    0
                } else {
                    u32::MAX
                }
            })
            .collect();
        loop {
            let mut changed = false;
            for b in 1..=full {
                let mut best = v[b];
                for a in &self.actions {
                    best = best.min(v[image(a, b)].saturating_add(1));
                }
                for (k, cons) in &self.sensors {
                    let worst = (0..*k)
                        .map(|r| {
                            (0..self.n)
                                .filter(|&s| b >> s & 1 == 1 && cons[s].contains(&r))
                                .fold(0, |m, s| m | 1 << s)
                        })
                        .filter(|&part| part != 0)
                        .map(|part| v[part])
                        .max()
                        .unwrap_or(u32::MAX);
                    best = best.min(worst.saturating_add(1));
                }
                if best < v[b] {
                    v[b] = best;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let root = v[mask(&self.initial)];
        Some((root != u32::MAX).then_some(root))
    }
}

// ---- polygons ----------------------------------------------------------

pub type P = (f64, f64);

/// A star-shaped polygon about the origin: `n` angles, sorted and
/// distinct, each at a radius in `[r * inner, r]`.
fn star(rng: &mut Rng8, n: usize, r: f64, inner: f64) -> Vec<P> {
    use std::f64::consts::{PI, TAU};
    // Every gap under half a turn, or the outline could cross itself.
    let angles = loop {
        let mut a: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..TAU)).collect();
        a.sort_by(f64::total_cmp);
        a.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
        let wrap = a[0] + TAU - a[a.len() - 1];
        if a.len() >= 3 && a.windows(2).all(|w| w[1] - w[0] < 0.95 * PI) && wrap < 0.95 * PI {
            break a;
        }
    };
    angles
        .iter()
        .map(|a| {
            let rho = r * rng.random_range(inner..=1.0);
            (rho * a.cos(), rho * a.sin())
        })
        .collect()
}

fn regular(k: usize, r: f64, turn: f64) -> Vec<P> {
    (0..k)
        .map(|i| {
            let a = turn + std::f64::consts::TAU * i as f64 / k as f64;
            (r * a.cos(), r * a.sin())
        })
        .collect()
}

fn cross(o: P, a: P, b: P) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

/// Andrew's monotone chain, counter-clockwise, no collinear points.
fn hull(points: &[P]) -> Vec<P> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut h: Vec<P> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        for &x in &p {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], x) <= 0.0 {
                h.pop();
            }
            h.push(x);
        }
        h.pop();
        if pass == 0 {
            p.reverse();
        }
    }
    h
}

/// The least and greatest width of a convex polygon (the squeeze's
/// diameter function's range), by brute force.
pub fn widths(h: &[P]) -> (f64, f64) {
    let n = h.len();
    let mut lo = f64::MAX;
    let mut hi: f64 = 0.0;
    for i in 0..n {
        let (a, b) = (h[i], h[(i + 1) % n]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let far = h
            .iter()
            .map(|&p| cross(a, b, p).abs() / len)
            .fold(0.0, f64::max);
        lo = lo.min(far);
        for &p in h {
            hi = hi.max(((p.0 - a.0).powi(2) + (p.1 - a.1).powi(2)).sqrt());
        }
    }
    (lo, hi)
}

fn centroid(p: &[P]) -> P {
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let (u, v) = (p[i], p[(i + 1) % p.len()]);
        let c = u.0 * v.1 - v.0 * u.1;
        a += c;
        cx += (u.0 + v.0) * c;
        cy += (u.1 + v.1) * c;
    }
    (cx / (3.0 * a), cy / (3.0 * a))
}

/// A part: random star-shaped, regular (symmetric) or a rectangle; tiny
/// (under 1 mm), ordinary or slender; either winding; sometimes far from
/// the origin or with its own centre of mass. `max_n` bounds the vertices.
/// Returns the `[part]` section and the part's hull.
pub fn part(rng: &mut Rng8, max_n: usize) -> (String, Vec<P>) {
    let size = match rng.random_range(0..10) {
        0 => rng.random_range(0.15..0.45), // tiny: under 1 mm across
        1 => rng.random_range(100.0..300.0),
        _ => rng.random_range(3.0..60.0),
    };
    let (mut pts, symmetric) = match rng.random_range(0..10) {
        0 => (
            regular(rng.random_range(3..=12), size, rng.random_range(0.0..1.0)),
            true,
        ),
        1 => {
            let w = size * rng.random_range(0.2..1.0);
            (
                vec![(0.0, 0.0), (2.0 * size, 0.0), (2.0 * size, w), (0.0, w)],
                true,
            )
        }
        _ => {
            let n = rng.random_range(3..=max_n);
            let inner = [0.05, 0.3, 0.7, 0.95][rng.random_range(0..4)];
            (star(rng, n, size, inner), false)
        }
    };
    if rng.random_bool(0.15) {
        // Slender: a linear map keeps the outline simple and star-shaped.
        let s = rng.random_range(0.02..0.15);
        pts.iter_mut().for_each(|p| p.1 *= s);
    }
    if rng.random_bool(0.1) {
        let (dx, dy) = (rng.random_range(-1e3..1e3), rng.random_range(-1e3..1e3));
        pts.iter_mut().for_each(|p| *p = (p.0 + dx, p.1 + dy));
    }
    let h = hull(&pts);
    let mut s = String::from("[part]\n");
    let mut written = pts.clone();
    if rng.random_bool(0.3) {
        written.reverse();
    }
    writeln!(
        s,
        "vertices = {}",
        list(written.iter().map(|p| format!("[{}, {}]", f(p.0), f(p.1))))
    )
    .unwrap();
    if !symmetric && rng.random_bool(0.2) {
        // Between the centroid and a hull vertex: inside the hull.
        let c = centroid(&pts);
        let v = h[rng.random_range(0..h.len())];
        let t = rng.random_range(0.0..0.8);
        let com = (c.0 + t * (v.0 - c.0), c.1 + t * (v.1 - c.1));
        writeln!(s, "center_of_mass = [{}, {}]", f(com.0), f(com.1)).unwrap();
    }
    (s, h)
}

// ---- squeeze ----------------------------------------------------------

/// Encoder calibrations: coarse (1, 3 counts per mm) to fine (1000).
const COUNTS_PER_MM: [f64; 6] = [1.0, 3.0, 10.0, 25.4, 30.0, 1000.0];

/// `friction_sensing`: false leaves out the sensor of tasks with friction.
pub fn squeeze(rng: &mut Rng8, title: &str, friction_sensing: bool) -> String {
    if rng.random_bool(0.25) {
        return crate::several::squeeze(rng, title);
    }
    let (part, h) = part(rng, 60);
    let mut t = format!("domain = \"squeeze\"\nname = {}\n{part}", q(title));
    let mut mu = 0.0;
    if rng.random_bool(0.85) {
        mu = match rng.random_range(0..6) {
            0 | 1 => 0.0,
            2 => [0.01, 0.05, 0.1, 0.3, 1.0][rng.random_range(0..5)],
            _ => rng.random_range(0.0..=1.0),
        };
        writeln!(t, "[gripper]\nfriction = {}", f(mu)).unwrap();
    }
    // The wrist's error and the shallow-wall rule, now and then.
    let mut gripper = Vec::new();
    if rng.random_bool(0.3) {
        let e = match rng.random_range(0..3) {
            0 => [0.01, 0.1, 0.25, 0.5, 1.0][rng.random_range(0..5)],
            _ => rng.random_range(0.0..=1.0),
        };
        gripper.push(format!("angle_error_deg = {}", f(e)));
    }
    if rng.random_bool(0.15) {
        let d = [0.0, 0.01, 0.1, 1.0][rng.random_range(0..4)];
        gripper.push(format!("shallow_mm = {}", f(d)));
    }
    if !gripper.is_empty() {
        if !t.contains("[gripper]") {
            t.push_str("[gripper]\n");
        }
        for line in gripper {
            writeln!(t, "{line}").unwrap();
        }
    }
    if rng.random_bool(0.7) && (friction_sensing || mu == 0.0) {
        let (lo, hi) = widths(&h);
        // Bins no narrower than an encoder count (with a margin for
        // rounding): the reader refuses finer ones.
        let bins_at = |c: f64| (0.9 * (hi - lo) * c).floor().min(32.0) as i64;
        let mut cals: Vec<Option<f64>> = COUNTS_PER_MM.iter().copied().map(Some).collect();
        cals.push(None); // the default, 1000
        cals.shuffle(rng);
        if let Some(cal) = cals.into_iter().find(|c| bins_at(c.unwrap_or(1000.0)) >= 2) {
            let max_bins = bins_at(cal.unwrap_or(1000.0));
            let tol = match rng.random_range(0..4) {
                0 => 0.0,
                1 => rng.random_range(0.0..4.0),
                _ => rng.random_range(0.0..=0.1 * hi),
            };
            writeln!(t, "[sensor]\ntolerance_mm = {}", f(tol)).unwrap();
            if rng.random_bool(0.9) || max_bins < 16 {
                writeln!(t, "bins = {}", rng.random_range(2..=max_bins)).unwrap();
            }
            match rng.random_range(0..4) {
                0 => writeln!(t, "resolution = \"fixed\"").unwrap(),
                1 | 2 => writeln!(t, "resolution = \"variable\"").unwrap(),
                _ => {}
            }
            if let Some(c) = cal {
                writeln!(t, "counts_per_mm = {}", f(c)).unwrap();
            }
        }
    }
    match rng.random_range(0..4) {
        0 => {}
        1 => writeln!(t, "[goal]\nkind = \"orientation\"\nrelease = true").unwrap(),
        2 => writeln!(t, "[goal]\nkind = \"orientation\"\nrelease = false").unwrap(),
        _ => writeln!(t, "[goal]\nkind = \"orientation\"").unwrap(),
    }
    t
}

// ---- tray ---------------------------------------------------------------

const WALLS: [&str; 4] = ["north", "east", "south", "west"];

/// The tray's walls' and bottom's friction and the tilt's size.
fn surfaces(rng: &mut Rng8, t: &mut String) -> Option<f64> {
    if rng.random_bool(0.85) {
        let mu = match rng.random_range(0..4) {
            0 => 0.0,
            1 => [0.1, 0.3, 0.6, 1.0][rng.random_range(0..4)],
            _ => rng.random_range(0.0..=1.0),
        };
        writeln!(t, "wall_friction = {}", f(mu)).unwrap();
    }
    let tilt = rng.random_bool(0.7).then(|| rng.random_range(2.0..29.0));
    if let Some(a) = tilt {
        writeln!(t, "tilt_deg = {}", f(a)).unwrap();
    }
    // A bottom with friction, below what holds the part at the given tilt
    // (the slack is the model's); without a tilt, the planner chooses one.
    if rng.random_bool(0.25) {
        let most = tilt.map_or(0.2, |a: f64| a.to_radians().tan() / 1.1 * 0.95);
        writeln!(
            t,
            "bottom_friction = {}",
            f(rng.random_range(0.005..most.max(0.01)))
        )
        .unwrap();
    }
    tilt
}

pub fn tray(rng: &mut Rng8, title: &str) -> String {
    let several = rng.random_bool(0.25);
    let (part, hulls) = if several {
        crate::several::parts(rng, 10)
    } else {
        let (p, h) = part(rng, 14);
        (p, vec![h])
    };
    let d = hulls.iter().map(|h| widths(h).1).fold(0.0, f64::max);
    let mut t = format!("domain = \"tray\"\nname = {}\n{part}", q(title));
    // At least 3 part diameters, as the reader asks, with a margin.
    let width = 3.05 * d + rng.random_range(0.0..(4.0 * d).max(50.0));
    let height = 3.05 * d + rng.random_range(0.0..(4.0 * d).max(50.0));
    writeln!(
        t,
        "[tray]\nwidth_mm = {}\nheight_mm = {}",
        f(width),
        f(height)
    )
    .unwrap();
    let tilt = surfaces(rng, &mut t);
    // At most one beam that is placed by the plan or calibrated by it.
    let mut special = rng.random_bool(0.3);
    for _ in 0..rng.random_range(0..=4) {
        let wall = WALLS[rng.random_range(0..4)];
        let across = if matches!(wall, "north" | "south") {
            height
        } else {
            width
        };
        if std::mem::take(&mut special) {
            crate::several::beam(rng, &mut t, wall, across);
            continue;
        }
        let near = rng.random_range(0.0..0.6 * across);
        let far = (near + rng.random_range(0.0..=(0.2 * across).min(12.0))).min(0.9 * across);
        writeln!(
            t,
            "[[tray.beam]]\nwall = \"{wall}\"\ndistance_mm = [{}, {}]",
            f(near),
            f(far)
        )
        .unwrap();
    }
    if rng.random_bool(0.4) {
        let mut ws = WALLS.to_vec();
        ws.shuffle(rng);
        ws.truncate(rng.random_range(1..=4));
        writeln!(t, "[start]\nwalls = {}", list(ws.iter().map(|w| q(w)))).unwrap();
    }
    let kinds: &[&str] = if several {
        &[
            "pose",
            "orientation",
            "identify",
            "identify+orientation",
            "identify+pose",
            "",
        ]
    } else {
        &["pose", "orientation", ""]
    };
    match kinds[rng.random_range(0..kinds.len())] {
        "" => {}
        k => writeln!(t, "[goal]\nkind = {}", q(k)).unwrap(),
    }
    rig(rng, &mut t, tilt);
    t
}

/// An optional `[rig]` section; `tilt` is the task's tilt, if given.
fn rig(rng: &mut Rng8, t: &mut String, tilt: Option<f64>) {
    if rng.random_bool(0.3) {
        let max_deg: f64 = rng.random_range(35.0..90.0);
        let limit = rng.random_range(tilt.unwrap_or(10.0) + 1.0..=max_deg.min(40.0));
        writeln!(
            *t,
            "[rig]\nsettle_ms = {}\nservo_min_us = {}\nservo_center_us = {}\nservo_max_us = {}\nservo_max_deg = {}\nservo_limit_deg = {}",
            rng.random_range(0..=1000),
            f(rng.random_range(500.0..1200.0)),
            f(rng.random_range(1400.0..1600.0)),
            f(rng.random_range(1800.0..2500.0)),
            f(max_deg),
            f(limit)
        )
        .unwrap();
    }
}
