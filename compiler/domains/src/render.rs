//! Plans as text (`gwn explain`) and as Graphviz (`gwn dot`).
//!
//! Without the task, nodes, actions and readings are shown by index; with
//! it, by name, and each node with what can be present there (computed by
//! the domain's checker, not taken from the planner).

use crate::graph::{Edge, Graph, Look, Vertex};
use crate::report::Reach;
use gwn_runtime::gripper::GripperConfig;
use gwn_runtime::{Action, Node, Objective, Plan, Sensor};
use std::fmt::Write;

/// Names for a plan's records and nodes: from the plan alone
/// ([`Labels::of_plan`]), or from its task ([`crate::task::Task::labels`]).
pub struct Labels {
    /// Per action record.
    pub actions: Vec<String>,
    /// Per sensor record.
    pub sensors: Vec<String>,
    /// Per sensor record, per branch.
    pub readings: Vec<Vec<String>>,
    /// Per goal index.
    pub goals: Vec<String>,
    /// What can be present at each node, when the task is known.
    pub reach: Option<Reach>,
}

/// A table's action record as `explain` names it.
pub fn action_name(a: Action) -> String {
    match a {
        Action::Finite { index } => format!("action#{index}"),
        Action::Squeeze { angle } => format!("SQUEEZE {:.2}°", angle.to_degrees()),
        Action::Tilt { azimuth } => format!("TILT {:.2}°", azimuth.to_degrees()),
        Action::Open => "OPEN (release the part)".into(),
        Action::MoveBeam { beam, distance_mm } => {
            format!("MOVE BEAM{beam} TO {distance_mm:.2} mm")
        }
    }
}

/// A table's sensor record as `explain` names it.
pub fn sensor_name(s: Sensor) -> String {
    match s {
        Sensor::Beam { index } => format!("BEAM{index}"),
        Sensor::Finite { index, .. } => format!("sensor#{index}"),
        Sensor::Separation { bins, .. } => format!("SEPARATION/{bins}"),
    }
}

impl Labels {
    /// What the table itself says.
    pub fn of_plan(plan: &Plan<'_>) -> Labels {
        let action = |a: Option<Action>| a.map_or("unreadable action".into(), action_name);
        let sensor = |s: Option<Sensor>| s.map_or("unreadable sensor".into(), sensor_name);
        let readings = |s: Option<Sensor>| -> Vec<String> {
            let count = s.map_or(0, Sensor::branches);
            (0..count)
                .map(|branch| match s {
                    Some(Sensor::Separation { bins, first }) => {
                        let edge = |k: u8| plan.threshold(first + u16::from(k)).map(|(_, mm)| mm);
                        let lo = branch.checked_sub(1).and_then(edge);
                        let hi = (branch + 1 < bins).then(|| edge(branch)).flatten();
                        match (lo, hi) {
                            (None, Some(h)) => format!("<{h:.2}mm"),
                            (Some(l), None) => format!(">={l:.2}mm"),
                            (Some(l), Some(h)) => format!("{l:.2}-{h:.2}mm"),
                            (None, None) => "any".into(),
                        }
                    }
                    Some(Sensor::Finite { .. } | Sensor::Beam { .. }) | None => branch.to_string(),
                })
                .collect()
        };
        Labels {
            actions: (0..plan.action_count())
                .map(|i| action(plan.action(i)))
                .collect(),
            sensors: (0..plan.sensor_count())
                .map(|i| sensor(plan.sensor(i)))
                .collect(),
            readings: (0..plan.sensor_count())
                .map(|i| readings(plan.sensor(i)))
                .collect(),
            goals: (0..plan.goal_count())
                .map(
                    |g| match GripperConfig::decode(plan.rig_config()).and_then(|c| c.grasp(g)) {
                        Some(a) => format!(
                            "goal {g} (held with the jaws at {:.2}° in the part's frame)",
                            a.to_degrees()
                        ),
                        None => format!("goal {g}"),
                    },
                )
                .collect(),
            reach: None,
        }
    }

    pub fn with_reach(self, reach: Reach) -> Labels {
        Labels {
            reach: Some(reach),
            ..self
        }
    }

    fn action(&self, i: u16) -> String {
        self.actions
            .get(usize::from(i))
            .cloned()
            .unwrap_or_else(|| "None".into())
    }

    fn sensor(&self, i: u16) -> String {
        self.sensors
            .get(usize::from(i))
            .cloned()
            .unwrap_or_else(|| "None".into())
    }

    fn reading(&self, i: u16, branch: u8) -> String {
        self.readings
            .get(usize::from(i))
            .and_then(|r| r.get(usize::from(branch)))
            .cloned()
            .unwrap_or_else(|| branch.to_string())
    }

    fn goal(&self, g: u16) -> String {
        self.goals
            .get(usize::from(g))
            .cloned()
            .unwrap_or_else(|| format!("goal {g}"))
    }

    fn belief(&self, i: usize) -> Option<String> {
        self.reach.as_ref()?.labels.get(i).cloned()
    }
}

/// The branches of a sense node that exist, with their readings.
pub fn branches(plan: &Plan<'_>, sensor: u16, first_edge: u16) -> Vec<(u8, u16)> {
    let count = plan.sensor(sensor).map_or(0, Sensor::branches);
    (0..count)
        .filter_map(|b| plan.child(first_edge, b).map(|c| (b, c)))
        .collect()
}

/// A stochastic plan's objective as a task names it.
pub fn objective_name(o: Objective) -> String {
    match o {
        Objective::Worst => "worst".into(),
        Objective::Expected => "expected".into(),
        Objective::Within { steps } => format!("within:{steps}"),
        Objective::Chance { at_least } => format!("chance:{at_least}"),
    }
}

/// The promise of a version-2 table and its leaves' probabilities; nothing
/// for version 1.
fn promise(out: &mut String, plan: &Plan<'_>) {
    let Some(p) = plan.promise() else { return };
    let _ = writeln!(
        out,
        "promise: objective {}; success probability {:.4}; expected steps {:.2}; {} hopeful leaves",
        objective_name(p.objective),
        p.success,
        p.expected_steps,
        plan.leaf_count()
    );
    for leaf in 0..plan.leaf_count() {
        let q = u16::try_from(leaf)
            .ok()
            .and_then(|l| plan.leaf_probability(l));
        if let Some(q) = q {
            let _ = writeln!(out, "  leaf {leaf}: p {q:.4}");
        }
    }
}

/// What goal `goal` holds beyond itself, where the table's identity
/// section says: `; part J; beam 0 at 18.00 to 22.00 mm`.
pub fn goal_identity(plan: &Plan<'_>, goal: u16) -> String {
    use gwn_runtime::table::Calibration;
    let Some(info) = plan.goal_info(goal) else {
        return String::new();
    };
    let mut out = String::new();
    if let Some(name) = info.part.and_then(|p| plan.part_name(p)) {
        let _ = write!(out, "; part {name}");
    }
    match info.calibration {
        Some(Calibration::Beam { beam, lo_mm, hi_mm }) => {
            let _ = write!(out, "; beam {beam} at {lo_mm:.2} to {hi_mm:.2} mm");
        }
        Some(Calibration::Offset { lo_mm, hi_mm }) => {
            let _ = write!(out, "; encoder offset {lo_mm:.2} to {hi_mm:.2} mm");
        }
        None => {}
    }
    out
}

/// The parts a version-3 table tells apart; nothing before version 3.
fn identity(out: &mut String, plan: &Plan<'_>) {
    if plan.part_count() == 0 {
        return;
    }
    let names: Vec<&str> = (0..plan.part_count())
        .filter_map(|p| plan.part_name(p))
        .collect();
    let _ = writeln!(out, "parts: {}", names.join(", "));
}

pub fn explain(plan: &Plan<'_>, names: &Labels) -> String {
    let h = plan.header();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "plan {:08x} for the {} domain: worst case {} steps; {} nodes, {} actions, {} sensors, {} goals; {} bytes",
        plan.id(),
        format!("{:?}", plan.domain()).to_lowercase(),
        plan.max_depth(),
        h.nodes,
        h.actions,
        h.sensors,
        h.goals,
        h.total_len
    );
    promise(&mut out, plan);
    identity(&mut out, plan);
    for i in 0..plan.node_count() {
        let at = names
            .belief(i.into())
            .map(|b| format!("  {b}"))
            .unwrap_or_default();
        let _ = write!(out, "n{i}{at}");
        if let Some(r) = &names.reach {
            let to_go = r.steps_to_go.get(usize::from(i)).copied().unwrap_or(0);
            let _ = write!(out, "  ({to_go} to go)");
        }
        let _ = writeln!(out);
        match plan.node(i) {
            Some(Node::Done { goal }) => {
                let _ = writeln!(
                    out,
                    "    DONE {}{}",
                    names.goal(goal),
                    goal_identity(plan, goal)
                );
            }
            Some(Node::Hopeful { goal, leaf }) => {
                let p = plan.leaf_probability(leaf).unwrap_or(f64::NAN);
                let _ = writeln!(
                    out,
                    "    HOPE {} (p {p:.4}, leaf {leaf}){}",
                    names.goal(goal),
                    goal_identity(plan, goal)
                );
            }
            Some(Node::GiveUp) => {
                let _ = writeln!(out, "    GIVE UP");
            }
            Some(Node::Act { action, next }) => {
                let _ = writeln!(out, "    {} -> n{next}", names.action(action));
            }
            Some(Node::Sense { sensor, first_edge }) => {
                let _ = writeln!(out, "    SENSE {}", names.sensor(sensor));
                for (b, c) in branches(plan, sensor, first_edge) {
                    let _ = writeln!(out, "      {} -> n{c}", names.reading(sensor, b));
                }
            }
            None => {
                let _ = writeln!(out, "    (unreadable)");
            }
        }
    }
    out
}

/// The strategy as a graph in the style of the paper's Figure 2: each node
/// a belief (or its index), goal nodes double-circled, sense arcs labelled
/// `SENSOR=reading`.
pub fn plan_graph(plan: &Plan<'_>, names: &Labels) -> Graph {
    let mut g = Graph::new("plan", "n");
    for i in 0..plan.node_count() {
        let node = plan.node(i);
        g.nodes.push(Vertex {
            label: names.belief(i.into()).unwrap_or_else(|| format!("n{i}")),
            goal: matches!(node, Some(Node::Done { .. } | Node::Hopeful { .. })),
            look: Look::Plain,
            row: 0,
        });
        let from = usize::from(i);
        match node {
            Some(Node::Act { action, next }) => g.edges.push(Edge {
                from,
                to: usize::from(next),
                label: names.action(action),
                and: false,
                look: Look::Plain,
            }),
            Some(Node::Sense { sensor, first_edge }) => {
                let bs = branches(plan, sensor, first_edge);
                let and = bs.len() > 1;
                for (b, c) in bs {
                    g.edges.push(Edge {
                        from,
                        to: usize::from(c),
                        label: format!("{}={}", names.sensor(sensor), names.reading(sensor, b)),
                        and,
                        look: Look::Bold,
                    });
                }
            }
            Some(Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp) | None => {}
        }
    }
    g
}

/// The labels of a plan's arcs out of node `i`, with their children, as
/// [`plan_graph`] writes them.
pub fn arcs_of(plan: &Plan<'_>, names: &Labels, i: u16) -> Vec<(u16, String)> {
    match plan.node(i) {
        Some(Node::Act { action, next }) => vec![(next, names.action(action))],
        Some(Node::Sense { sensor, first_edge }) => branches(plan, sensor, first_edge)
            .into_iter()
            .map(|(b, c)| {
                (
                    c,
                    format!("{}={}", names.sensor(sensor), names.reading(sensor, b)),
                )
            })
            .collect(),
        Some(Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp) | None => Vec::new(),
    }
}

/// Graphviz for `gwn dot`: the task graph with the plan in bold where the
/// domain draws one (see [`crate::task::Task::task_graph`]), else the plan.
pub fn dot(plan: &Plan<'_>, names: &Labels, task_graph: Option<Graph>) -> String {
    task_graph.unwrap_or_else(|| plan_graph(plan, names)).dot()
}
