//! Plan and task graphs, and their one writer for Graphviz (`gwn dot`) and
//! for SVG (the plan pictures of `gwn plot`).
//!
//! A graph is drawn as in the paper's Figures 2 and 7: each node a belief,
//! goal nodes marked, sensing arcs (AND arcs) with a dot at their common
//! tail. In SVG the nodes sit in rows by their depth in the plan, and the
//! domain draws each node's contents (a dial, a tray) in its box.

use crate::svg::{escape, header, text_width};
use gwn_planner::encode::table_nodes;
use gwn_planner::search::{Choice, Strategy};
use gwn_planner::Encode;
use std::fmt::Write;

/// How a node or an arc stands out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Look {
    Plain,
    /// Part of the plan, drawn over the task graph.
    Bold,
    /// Part of the task graph only.
    Faded,
}

#[derive(Clone, Debug)]
pub struct Vertex {
    pub label: String,
    pub goal: bool,
    pub look: Look,
    /// Its row in SVG: steps from the root along the plan.
    pub row: usize,
}

#[derive(Clone, Debug)]
pub struct Edge {
    pub from: usize,
    pub to: usize,
    pub label: String,
    /// One branch of a sensing with several (an AND arc).
    pub and: bool,
    pub look: Look,
}

#[derive(Clone, Debug)]
pub struct Graph {
    /// Graphviz's name for it, and the prefix of its node names.
    pub name: &'static str,
    pub prefix: &'static str,
    pub nodes: Vec<Vertex>,
    pub edges: Vec<Edge>,
}

/// Where SVG puts the node boxes: `col` apart in a row, rows `row` apart,
/// the first row's boxes with their top at `top`.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub col: f64,
    pub row: f64,
    pub top: f64,
    /// A node box's width and height.
    pub box_w: f64,
    pub box_h: f64,
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

impl Graph {
    pub fn new(name: &'static str, prefix: &'static str) -> Graph {
        Graph {
            name,
            prefix,
            nodes: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// Graphviz text: each node followed by its arcs.
    pub fn dot(&self) -> String {
        let p = self.prefix;
        let mut out = format!(
            "digraph {} {{\n  node [shape=ellipse, fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\"];\n",
            self.name
        );
        for (i, n) in self.nodes.iter().enumerate() {
            let goal = if n.goal { ", peripheries=2" } else { "" };
            let look = match n.look {
                Look::Plain => "",
                Look::Bold => ", penwidth=2",
                Look::Faded => ", color=gray50, fontcolor=gray50",
            };
            let _ = writeln!(out, "  {p}{i} [label={}{goal}{look}];", quote(&n.label));
            for e in self.edges.iter().filter(|e| e.from == i) {
                let look = match e.look {
                    Look::Plain => "",
                    Look::Bold => ", style=bold",
                    Look::Faded => ", color=gray60, fontcolor=gray50",
                };
                let and = if e.and {
                    ", arrowtail=dot, dir=both"
                } else {
                    ""
                };
                let _ = writeln!(
                    out,
                    "  {p}{i} -> {p}{} [label={}{look}{and}];",
                    e.to,
                    quote(&e.label)
                );
            }
        }
        out.push_str("}\n");
        out
    }

    /// An SVG picture: arcs as lines with their labels, then each node's
    /// box, whose contents `draw(out, node, x, y)` writes (`x` the box's
    /// centre, `y` its top), returning a note the graph writes beside the
    /// box (right of it, or left where the right has no room).
    ///
    /// The picture is wide enough for its title. Each arc's label goes on
    /// the arc as near its middle as it can be clear of the title, the
    /// boxes, their notes and the labels placed before it.
    pub fn svg(
        &self,
        title: &str,
        l: &Layout,
        mut draw: impl FnMut(&mut String, usize, f64, f64) -> Option<String>,
    ) -> String {
        let rows = self.nodes.iter().map(|n| n.row + 1).max().unwrap_or(1);
        let mut per_row = vec![0usize; rows];
        for n in &self.nodes {
            per_row[n.row] += 1;
        }
        let widest = per_row.iter().copied().max().unwrap_or(1).max(1);
        let w = (widest as f64 * l.col)
            .max(420.0)
            .max(text_width(title, 14.0) + 20.0)
            .ceil();
        let h = rows as f64 * l.row + 60.0;
        // Each row spread evenly over the width, in node order.
        let mut seen = vec![0usize; rows];
        let pos: Vec<(f64, f64)> = self
            .nodes
            .iter()
            .map(|n| {
                let c = seen[n.row];
                seen[n.row] += 1;
                (
                    (c as f64 + 0.5) * w / per_row[n.row] as f64,
                    l.top + n.row as f64 * l.row,
                )
            })
            .collect();
        let mut out = header(w, h, title);
        let mut boxes = String::new();
        // What a label must keep clear of: the title, then the boxes.
        let mut taken = vec![Rect::new(0.0, 0.0, w, 26.0)];
        for (k, &(x, y)) in pos.iter().enumerate() {
            taken.push(Rect::new(x - l.box_w / 2.0, y, l.box_w, l.box_h).grow(6.0));
            let Some(note) = draw(&mut boxes, k, x, y) else {
                continue;
            };
            let width = text_width(&note, 10.0);
            let right = x + l.box_w / 2.0 + 4.0;
            let (nx, anchor) = if right + width <= w - 4.0 {
                (right, "start")
            } else {
                (x - l.box_w / 2.0 - 4.0, "end")
            };
            let ny = y + l.box_h / 2.0 + 3.0;
            let left = if anchor == "start" { nx } else { nx - width };
            taken.push(label_rect(left + width / 2.0, ny, width));
            let _ = writeln!(
                boxes,
                "<text x=\"{nx:.1}\" y=\"{ny:.1}\" font-size=\"10\" text-anchor=\"{anchor}\">{}</text>",
                escape(&note)
            );
        }
        let mut labels = String::new();
        for e in &self.edges {
            let ((x, y), (x2, y2)) = (pos[e.from], pos[e.to]);
            let y = y + l.box_h;
            let _ = writeln!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#555\"/>"
            );
            let width = text_width(&e.label, 10.0);
            // Places along the arc, a label's height apart, nearest the
            // middle first.
            let span = (y2 - y).abs().max(1.0);
            let slots = (span / 13.0) as i32 / 2;
            let at = |k: i32| {
                let t = 0.5 + f64::from(k) * 13.0 / span;
                let cx = (x + t * (x2 - x)).clamp(width / 2.0 + 2.0, w - width / 2.0 - 2.0);
                (cx, y + t * (y2 - y) + 4.0)
            };
            let (lx, ly) = (0..=slots)
                .flat_map(|k| [k, -k])
                .map(at)
                .find(|&(cx, cy)| {
                    let r = label_rect(cx, cy, width);
                    taken.iter().all(|t| !t.meets(&r))
                })
                .unwrap_or_else(|| at(0));
            taken.push(label_rect(lx, ly, width));
            let _ = writeln!(labels, "<text x=\"{lx:.1}\" y=\"{ly:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#333\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">{}</text>", escape(&e.label));
        }
        out.push_str(&labels);
        out.push_str(&boxes);
        out.push_str("</svg>\n");
        out
    }
}

/// A box in the picture, for keeping labels apart.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

impl Rect {
    fn new(x: f64, y: f64, w: f64, h: f64) -> Rect {
        Rect { x, y, w, h }
    }

    fn grow(self, by: f64) -> Rect {
        Rect::new(
            self.x - by,
            self.y - by,
            self.w + 2.0 * by,
            self.h + 2.0 * by,
        )
    }

    fn meets(&self, o: &Rect) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }
}

/// The box of a 10 px label centred on `cx` with its baseline at `y`.
fn label_rect(cx: f64, y: f64, width: f64) -> Rect {
    Rect::new(cx - width / 2.0, y - 10.0, width, 13.0)
}

/// Why a domain's plan picture cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlanPictureError {
    #[error(transparent)]
    Search(#[from] gwn_planner::search::SearchError),
    /// Nature wins: `what` has no winning strategy, planned `how`.
    #[error("{what} has no winning strategy{how}")]
    NoStrategy { what: String, how: &'static str },
}

/// The graph of a strategy as the table lays it out (see
/// [`table_nodes`]), with the table node (strategy node and frame) of each
/// vertex. Arcs are labelled by `act` (an action in the frame it is taken
/// in) and `sense` (a sensing's branch).
pub fn of_strategy<D: Encode>(
    d: &D,
    strategy: &Strategy<D>,
    act: impl Fn(&D::Action, &D::Frame) -> String,
    sense: impl Fn(&D::Sensor, u8) -> String,
) -> (Graph, Vec<(usize, D::Frame)>) {
    let nodes = table_nodes(d, strategy);
    let depth = strategy.worst_case();
    let index: std::collections::HashMap<&(usize, D::Frame), usize> =
        nodes.iter().enumerate().map(|(k, n)| (n, k)).collect();
    let mut g = Graph::new("plan", "n");
    for (k, (i, frame)) in nodes.iter().enumerate() {
        let n = &strategy.nodes[*i];
        g.nodes.push(Vertex {
            label: format!("n{k}"),
            goal: matches!(n.choice, Choice::Done { .. }),
            look: Look::Plain,
            row: (depth - n.steps_to_go) as usize,
        });
        match &n.choice {
            Choice::Act { action, next } => {
                let to = (*next, d.frame_after(frame, action));
                if let Some(&c) = index.get(&to) {
                    g.edges.push(Edge {
                        from: k,
                        to: c,
                        label: act(action, frame),
                        and: false,
                        look: Look::Plain,
                    });
                }
            }
            Choice::Sense { sensor, branches } => {
                for (b, c) in branches {
                    if let Some(&c) = index.get(&(*c, frame.clone())) {
                        g.edges.push(Edge {
                            from: k,
                            to: c,
                            label: sense(sensor, *b),
                            and: branches.len() > 1,
                            look: Look::Bold,
                        });
                    }
                }
            }
            Choice::Done { .. } | Choice::Hope { .. } | Choice::GiveUp => {}
        }
    }
    (g, nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An arc past a row puts its label beside that row's box, not on it,
    /// and two arcs between the same nodes get a label each.
    #[test]
    fn svg_labels_keep_clear_of_boxes_and_each_other() {
        let mut g = Graph::new("plan", "n");
        for row in 0..3 {
            g.nodes.push(Vertex {
                label: format!("n{row}"),
                goal: false,
                look: Look::Plain,
                row,
            });
        }
        for (to, label) in [(1, "first"), (1, "second"), (2, "skips a row")] {
            g.edges.push(Edge {
                from: 0,
                to,
                label: label.into(),
                and: true,
                look: Look::Bold,
            });
        }
        let l = Layout {
            col: 180.0,
            row: 150.0,
            top: 40.0,
            box_w: 60.0,
            box_h: 60.0,
        };
        let svg = g.svg("t", &l, |_, _, _, _| None);
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let labels: Vec<Rect> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text") && n.attribute("font-size") == Some("10"))
            .map(|n| {
                let at = |a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
                label_rect(at("x"), at("y"), text_width(n.text().unwrap(), 10.0))
            })
            .collect();
        assert_eq!(labels.len(), 3, "{svg}");
        let middle = Rect::new(210.0 - 30.0, 40.0 + 150.0, 60.0, 60.0);
        for (i, a) in labels.iter().enumerate() {
            assert!(!a.meets(&middle), "{a:?} on the middle box\n{svg}");
            for b in &labels[i + 1..] {
                assert!(!a.meets(b), "{a:?} and {b:?}\n{svg}");
            }
        }
    }
}
