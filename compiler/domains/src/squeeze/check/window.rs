//! Following items through a table when the wrist errs, and merging the
//! items that then meet ([`super::verify`]).

use super::{pieces, successors, At, Cuts, Item};
use crate::squeeze::mechanics::wrap;
use crate::squeeze::settle::Settler;
use crate::squeeze::SqueezeTask;
use gwn_runtime::{Node, Plan};

/// What a node does to an item when the wrist may be off by up to `±E`
/// (`[gripper] angle_error_deg`), exactly: the node sees the item's jaw
/// angles widened by `E` either side, cut where its behaviour may change.
/// A piece that stays (cocked, or a reading) keeps the orientations of the
/// item that some angle of the window puts in it; a piece that slides
/// leaves the part at its stop in the jaws' frame, turned in the world by
/// the errors that put an orientation of the item in the piece.
pub(super) fn windowed(
    t: &SqueezeTask,
    settler: &Settler<'_>,
    plan: &Plan<'_>,
    node: Node,
    it: Item,
    cuts: &Cuts,
) -> Result<Vec<(u16, Item)>, String> {
    let e = t.contact.angle_error;
    let (jaw, cut) = match cuts.at(plan, node, &it)? {
        At::Cut(jaw, cut) => (jaw, cut),
        At::Whole => return successors(t, settler, plan, node, it),
        At::Leaf => return Ok(Vec::new()),
    };
    // Orientations seen through the window: θ − e for |e| ≤ E; when the
    // window alone spans a period, every orientation is seen from every
    // one, and a slid part may lie anywhere in the world.
    let full = 2.0 * e >= t.period;
    let seen = Item {
        theta: if full { it.theta } else { it.theta - e },
        span: if full { t.period } else { it.span + 2.0 * e },
        ..it
    };
    let (lo, hi) = (it.theta, it.theta + it.span);
    let mut out = Vec::new();
    for (start, span) in pieces(&seen, jaw, cut) {
        let mass = it.mass * span / seen.span;
        let one = Item {
            theta: wrap(start + span / 2.0, t.period),
            span: 0.0,
            rel: None,
            mass,
            ..it
        };
        for (c, x) in successors(t, settler, plan, node, one)? {
            let (a, b) = match x.rel {
                // Any error of the window: θ' = α + e − stop.
                Some(_) if full => (-e, e.min(t.period - e)),
                // Slid: the errors e = θ − θ_seen that put the item here.
                Some(_) => ((lo - start - span).max(-e), (hi - start).min(e)),
                None if full => (lo, hi),
                // Stayed: the orientations some error puts here.
                None => ((start - e).max(lo), (start + span + e).min(hi)),
            };
            if a > b {
                continue;
            }
            let x = match x.rel {
                Some(_) => Item {
                    theta: wrap(x.theta + a, t.period),
                    span: b - a,
                    ..x
                },
                None => Item {
                    theta: wrap(a, t.period),
                    span: b - a,
                    ..x
                },
            };
            out.push((c, x));
        }
    }
    Ok(out)
}

/// Merges repeated items, adding their masses: equal items have one
/// future. Items of parts slid to the same stop (the same `rel`, jaws and
/// steps) whose orientations overlap become one: the wrist's error would
/// otherwise cut them finer at every squeeze. When it errs (`windowed`),
/// single orientations merge too: each sample meets the critical angles
/// of its window as single errors, and at ±0.5° those points, kept apart,
/// multiplied at every squeeze until the check ran out of memory. Parts
/// held cocked in the same jaws merge alike: each squeeze cuts them at its
/// critical angles, and the next cuts them at its own, so the pieces of
/// one squeeze need not stay apart (kept apart, a 270-squeeze friction
/// plan carried 25,000 of them to a node and took 4.6 s to check).
/// Merging never changes the orientations an item stands for.
pub(super) fn dedup(items: &mut Vec<Item>, period: f64, windowed: bool) {
    let b = |v: Option<f64>| v.map(f64::to_bits);
    let mut seen: rustc_hash::FxHashMap<_, usize> = rustc_hash::FxHashMap::default();
    seen.reserve(items.len());
    let mut out: Vec<Item> = Vec::with_capacity(items.len());
    let mut slid: std::collections::BTreeMap<_, Vec<Item>> = std::collections::BTreeMap::new();
    for x in items.drain(..) {
        let cocked = x.rel.is_none() && x.jaw.is_some();
        if cocked || (x.rel.is_some() && (x.span > 0.0 || windowed)) {
            // Stops the descent reached by different paths differ in the
            // last bits: one stop to within 0.1 µrad.
            let stop = x.rel.map(|r| (wrap(r, period) * 1e7).round() as i64);
            slid.entry((stop, b(x.jaw), b(x.held), x.steps))
                .or_default()
                .push(x);
            continue;
        }
        let key = (
            x.theta.to_bits(),
            x.span.to_bits(),
            b(x.jaw),
            b(x.held),
            b(x.rel),
            x.steps,
        );
        match seen.get(&key) {
            Some(&k) => out[k].mass += x.mass,
            None => {
                seen.insert(key, out.len());
                out.push(x);
            }
        }
    }
    for (_, mut group) in slid {
        group.sort_by(|p, q| wrap(p.theta, period).total_cmp(&wrap(q.theta, period)));
        let mut merged: Vec<Item> = Vec::with_capacity(group.len());
        for x in group {
            let x = Item {
                theta: wrap(x.theta, period),
                ..x
            };
            match merged.last_mut() {
                Some(m) if x.theta <= m.theta + m.span + 1e-12 => {
                    m.span = m.span.max(x.theta + x.span - m.theta);
                    m.mass += x.mass;
                }
                _ => merged.push(x),
            }
        }
        out.extend(merged);
    }
    *items = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Single orientations slid to a stop merge into that stop's item
    /// that holds them when the wrist errs, and stay apart otherwise.
    #[test]
    fn points_merge_into_their_stops_item_when_the_wrist_errs() {
        let item = |theta: f64, span: f64| Item {
            theta,
            span,
            jaw: Some(0.5),
            held: Some(0.5),
            rel: Some(1.25),
            steps: 3,
            mass: 0.01,
        };
        let mut items = vec![item(0.1, 0.02)];
        items.extend((0..100).map(|k| item(0.1 + f64::from(k) * 1e-4, 0.0)));
        // One point beyond the item's end stays apart.
        items.push(item(0.2, 0.0));
        let period = 2.0 * std::f64::consts::PI;
        let mut erring = items.clone();
        dedup(&mut erring, period, true);
        assert_eq!(erring.len(), 2);
        assert!((erring.iter().map(|x| x.mass).sum::<f64>() - 1.02).abs() < 1e-9);
        assert!((erring[0].span - 0.02).abs() < 1e-12);
        dedup(&mut items, period, false);
        assert_eq!(items.len(), 102);
        // Cocked pieces in the same jaws merge where they touch, with the
        // points between them; open jaws' items stay as they are.
        let cocked = |theta: f64, span: f64, jaw: Option<f64>| Item {
            rel: None,
            jaw,
            ..item(theta, span)
        };
        let j = Some(0.5);
        let mut items = vec![
            cocked(0.1, 0.01, j),
            cocked(0.11, 0.0, j),
            cocked(0.11, 0.02, j),
            cocked(0.3, 0.01, j),
            cocked(0.1, 0.01, None),
            cocked(0.11, 0.02, None),
        ];
        dedup(&mut items, period, false);
        assert_eq!(items.len(), 4, "{items:?}");
        let joined = items
            .iter()
            .find(|x| x.jaw.is_some() && x.theta < 0.2)
            .unwrap();
        assert!((joined.span - 0.03).abs() < 1e-12);
    }
}
