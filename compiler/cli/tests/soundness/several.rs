//! The paper's §8 in the campaign's tasks: several parts, parts that may
//! come mirrored, beams the plan places or calibrates, and squeeze tasks
//! that tell parts apart. Every task is valid as the readers state it:
//! names distinct, a squeeze task of several parts frictionless, one
//! placed or calibrated beam per tray task.

use crate::gen::{f, part, q, widths, Rng8, P};
use rand::Rng;
use std::fmt::Write;

/// Two or three named `[[part]]` entries (any of them may come mirrored),
/// or one `[part]` that may come mirrored; their hulls.
pub fn parts(rng: &mut Rng8, max_n: usize) -> (String, Vec<Vec<P>>) {
    let mut text = String::new();
    let mut hulls = Vec::new();
    if rng.random_bool(0.4) {
        let (p, h) = part(rng, max_n);
        text.push_str(&p);
        text.push_str("mirror = true\n");
        if rng.random_bool(0.5) {
            text.push_str("name = \"w\"\n");
        }
        hulls.push(h);
        return (text, hulls);
    }
    for k in 0..rng.random_range(2..=3) {
        let (p, h) = part(rng, max_n);
        text.push_str(&p.replacen("[part]\n", &format!("[[part]]\nname = \"p{k}\"\n"), 1));
        if rng.random_bool(0.2) {
            text.push_str("mirror = true\n");
        }
        hulls.push(h);
    }
    (text, hulls)
}

/// A `[[tray.beam]]` on `wall` that the plan places (`positions_mm` with
/// `configurable`) or calibrates (`calibrate = true` over a wide range);
/// `across` is the tray's extent from that wall.
pub fn beam(rng: &mut Rng8, t: &mut String, wall: &str, across: f64) {
    writeln!(t, "[[tray.beam]]\nwall = \"{wall}\"").unwrap();
    if rng.random_bool(0.5) {
        let mut places = Vec::new();
        for _ in 0..rng.random_range(1..=4) {
            let near = rng.random_range(0.0..0.6 * across);
            let far = (near + rng.random_range(0.0..=(0.2 * across).min(12.0))).min(0.9 * across);
            if !places.contains(&(near, far)) {
                places.push((near, far));
            }
        }
        let list: Vec<String> = places
            .iter()
            .map(|p| format!("[{}, {}]", f(p.0), f(p.1)))
            .collect();
        let how = if rng.random_bool(0.5) { "first" } else { "any" };
        writeln!(
            t,
            "positions_mm = [{}]\nconfigurable = \"{how}\"",
            list.join(", ")
        )
        .unwrap();
    } else {
        let near = rng.random_range(0.0..0.4 * across);
        let far = near + rng.random_range(0.05 * across..0.5 * across);
        writeln!(
            t,
            "distance_mm = [{}, {}]\ncalibrate = true",
            f(near),
            f(far.min(0.95 * across))
        )
        .unwrap();
    }
}

/// A frictionless squeeze task of several parts (or one that may come
/// mirrored), with a finger-separation sensor most of the time.
pub fn squeeze(rng: &mut Rng8, title: &str) -> String {
    let (text, hulls) = parts(rng, 12);
    let mut t = format!("domain = \"squeeze\"\nname = {}\n{text}", q(title));
    if rng.random_bool(0.3) {
        writeln!(t, "[gripper]\nfriction = 0.0").unwrap();
    }
    if rng.random_bool(0.8) {
        let (lo, hi) = hulls
            .iter()
            .map(|h| widths(h))
            .fold((f64::MAX, 0.0f64), |(lo, hi), (a, b)| {
                (lo.min(a), hi.max(b))
            });
        // Bins no narrower than an encoder count at the default 1000/mm.
        let max_bins = (0.9 * (hi - lo) * 1000.0).floor().min(32.0) as i64;
        if max_bins >= 2 {
            let tol = match rng.random_range(0..3) {
                0 => 0.0,
                1 => rng.random_range(0.0..1.0),
                _ => rng.random_range(0.0..=0.05 * hi),
            };
            writeln!(
                t,
                "[sensor]\ntolerance_mm = {}\nbins = {}",
                f(tol),
                rng.random_range(2..=max_bins)
            )
            .unwrap();
        }
    }
    let kinds = ["identify", "orientation", "identify+orientation", ""];
    match kinds[rng.random_range(0..kinds.len())] {
        "" => {}
        k => writeln!(t, "[goal]\nkind = {}", q(k)).unwrap(),
    }
    t
}
