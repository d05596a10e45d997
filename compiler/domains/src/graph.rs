//! Plan and task graphs, and their one writer for Graphviz (`gwn dot`) and
//! for SVG (the plan pictures of `gwn plot`).
//!
//! A graph is drawn as in the paper's Figures 2 and 7: each node a belief,
//! goal nodes marked, sensing arcs (AND arcs) with a dot at their common
//! tail. In SVG the nodes sit in rows by their depth in the plan, and the
//! domain draws each node's contents (a dial, a tray) in its box.

use crate::svg::{escape, header};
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
    /// centre, `y` its top).
    pub fn svg(
        &self,
        title: &str,
        l: &Layout,
        mut draw: impl FnMut(&mut String, usize, f64, f64),
    ) -> String {
        let rows = self.nodes.iter().map(|n| n.row + 1).max().unwrap_or(1);
        let mut per_row = vec![0usize; rows];
        for n in &self.nodes {
            per_row[n.row] += 1;
        }
        let widest = per_row.iter().copied().max().unwrap_or(1).max(1);
        let w = (widest as f64 * l.col).max(420.0);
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
        let mut labels = String::new();
        for e in &self.edges {
            let ((x, y), (x2, y2)) = (pos[e.from], pos[e.to]);
            let y = y + l.box_h;
            let _ = writeln!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"#555\"/>"
            );
            let _ = writeln!(labels, "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#333\">{}</text>", (x + x2) / 2.0, (y + y2) / 2.0 + 4.0, escape(&e.label));
        }
        out.push_str(&labels);
        for (k, (x, y)) in pos.iter().enumerate() {
            draw(&mut out, k, *x, *y);
        }
        out.push_str("</svg>\n");
        out
    }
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
            Choice::Done { .. } => {}
        }
    }
    (g, nodes)
}
