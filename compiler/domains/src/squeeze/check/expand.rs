//! What a node does to the items that reach it ([`super::verify`]): each
//! item cut where the node's behaviour may change, and many items shared
//! between two threads.

use super::window::windowed;
use super::{circular_gap, pieces, successors, At, Cuts, Item};
use crate::squeeze::mechanics::wrap;
use crate::squeeze::settle::Settler;
use crate::squeeze::SqueezeTask;
use gwn_runtime::{Node, Plan};

/// What one node does to an item that stands for many orientations: split
/// where the node's behaviour may change, each piece then treated as one
/// (a squeeze either leaves a piece where it is, cocked, or takes all of
/// it to the same place; a reading gives all of it the same branches).
fn expand(
    t: &SqueezeTask,
    settler: &Settler<'_>,
    plan: &Plan<'_>,
    node: Node,
    it: Item,
    cuts: &Cuts,
) -> Result<Vec<(u16, Item)>, String> {
    let e = t.contact.angle_error;
    let sensing = matches!(node, Node::Sense { .. });
    if it.rel.is_some() && sensing {
        // Every orientation of the item reads the same width.
        return successors(t, settler, plan, node, it);
    }
    if e > 0.0 && (it.rel.is_none() || !sensing) {
        return windowed(t, settler, plan, node, it, cuts);
    }
    if it.span == 0.0 {
        return successors(t, settler, plan, node, it);
    }
    let (jaw, cut) = match cuts.at(plan, node, &it)? {
        At::Cut(jaw, cut) => (jaw, cut),
        At::Whole => return successors(t, settler, plan, node, it),
        At::Leaf => return Ok(Vec::new()),
    };
    let mut out = Vec::new();
    let whole = t.prior.folded(t.period, it.theta, it.span);
    for (start, span) in pieces(&it, jaw, cut) {
        // A piece's share of the item's runs: its prior measure (arcs are
        // orientations that have not moved since the start).
        let mass = if whole > 0.0 {
            it.mass * t.prior.folded(t.period, start, span) / whole
        } else {
            0.0
        };
        let one = |theta: f64| Item {
            theta: wrap(theta, t.period),
            span: 0.0,
            mass,
            ..it
        };
        if span == 0.0 {
            out.extend(successors(t, settler, plan, node, one(start))?);
            continue;
        }
        let mid = start + span / 2.0;
        for (c, x) in successors(t, settler, plan, node, one(mid))? {
            // Still where it was (cocked, or a reading): the whole piece.
            let stayed = circular_gap(x.theta, wrap(mid, t.period), t.period) < 1e-12;
            let x = if stayed {
                Item {
                    theta: wrap(start, t.period),
                    span,
                    ..x
                }
            } else {
                x
            };
            out.push((c, x));
        }
    }
    Ok(out)
}

/// Items at a node from which the second half is expanded on a thread of
/// its own: the root's samples, chiefly.
const SPLIT_AT: usize = 2_000;

/// Every item's successors at `node`, in the items' order, and the first
/// problem met. Many items are split between two threads (each with a
/// settler of its own); the result is the same as one thread's.
pub(super) fn expand_all(
    t: &SqueezeTask,
    settler: &Settler<'_>,
    plan: &Plan<'_>,
    node: Node,
    items: &[Item],
    cuts: &Cuts,
) -> (Vec<(u16, Item)>, Option<String>) {
    let run = |settler: &Settler<'_>, cuts: &Cuts, items: &[Item]| {
        let mut out = Vec::with_capacity(items.len() * 2);
        let mut problem = None;
        for it in items {
            match expand(t, settler, plan, node, *it, cuts) {
                Ok(next) => out.extend(next),
                Err(p) => {
                    problem.get_or_insert(p);
                }
            }
        }
        (out, problem)
    };
    if items.len() < SPLIT_AT {
        return run(settler, cuts, items);
    }
    let (first, second) = items.split_at(items.len() / 2);
    std::thread::scope(|scope| {
        let other = scope.spawn(|| {
            let settler = Settler::for_task(t);
            let cuts = Cuts::new(t, plan, &settler);
            run(&settler, &cuts, second)
        });
        let (mut out, problem) = run(settler, cuts, first);
        // A thread that cannot finish is a bug of the check: say so.
        let (rest, later) = other.join().unwrap_or_else(|_| {
            (
                Vec::new(),
                Some("internal: the check's thread failed".into()),
            )
        });
        out.extend(rest);
        (out, problem.or(later))
    })
}
