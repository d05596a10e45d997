//! Writing a strategy as a runtime decision table (format owned by
//! `gwn_runtime::table`).
//!
//! Table nodes are strategy nodes paired with their frame (see
//! [`Encode::Frame`]); in domains without frames the two are the same.

use crate::game::Encode;
pub use crate::game::Identities;
use crate::search::{Choice, Strategy};
use gwn_runtime::table::{
    self, identity, DomainKind, Node, Parts, Promise, Sections, WriteError, NO_BRANCH,
};
use indexmap::IndexSet;

#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("the plan does not fit the table format: {0}")]
    Format(String),
    /// Larger than the format's counts or indexes allow: a limit of the
    /// format, not a fault of the task (`gwn plan` exits 4).
    #[error("the plan is too large for the table format: {0}")]
    TooLarge(String),
}

impl From<WriteError> for EncodeError {
    fn from(e: WriteError) -> Self {
        match e {
            WriteError::Oversize { .. } => EncodeError::TooLarge(e.to_string()),
            _ => EncodeError::Format(e.to_string()),
        }
    }
}

fn index(i: usize, what: &str) -> Result<u16, EncodeError> {
    u16::try_from(i)
        .ok()
        .filter(|i| *i < NO_BRANCH)
        .ok_or_else(|| {
            EncodeError::TooLarge(format!(
                "{what} index {i} exceeds the format's 16-bit indexes"
            ))
        })
}

/// The table's nodes: (strategy node, frame), each child after its parent.
pub fn table_nodes<D: Encode>(domain: &D, strategy: &Strategy<D>) -> Vec<(usize, D::Frame)> {
    let mut nodes: IndexSet<(usize, D::Frame)> = IndexSet::new();
    nodes.insert((0, D::Frame::default()));
    let mut head = 0;
    while head < nodes.len() {
        let (i, frame) = nodes[head].clone();
        match &strategy.nodes[i].choice {
            Choice::Done { .. } | Choice::Hope { .. } | Choice::GiveUp => {}
            Choice::Act { action, next } => {
                nodes.insert((*next, domain.frame_after(&frame, action)));
            }
            Choice::Sense { branches, .. } => {
                for (_, c) in branches {
                    nodes.insert((*c, frame.clone()));
                }
            }
        }
        head += 1;
    }
    // Strategy children have fewer steps to go, so this order is forward.
    let mut order: Vec<(usize, D::Frame)> = nodes.into_iter().collect();
    order.sort_by_key(|(i, _)| std::cmp::Reverse(strategy.nodes[*i].steps_to_go));
    order
}

/// Encodes `strategy`; `goals` is the number of goal sets of the task.
pub fn encode<D: Encode>(
    domain: &D,
    kind: DomainKind,
    goals: usize,
    strategy: &Strategy<D>,
) -> Result<Vec<u8>, EncodeError> {
    encode_promised(domain, kind, goals, strategy, None)
}

/// As [`encode`], with the plan's promise (a version-2 table; without
/// one, version 1, as every `worst` plan is written). Hopeful ends need a
/// promise.
pub fn encode_promised<D: Encode>(
    domain: &D,
    kind: DomainKind,
    goals: usize,
    strategy: &Strategy<D>,
    promise: Option<&Promise>,
) -> Result<Vec<u8>, EncodeError> {
    let order = table_nodes(domain, strategy);
    let position: std::collections::HashMap<&(usize, D::Frame), usize> =
        order.iter().enumerate().map(|(k, n)| (n, k)).collect();
    let at = |n: (usize, D::Frame)| {
        position
            .get(&n)
            .copied()
            .ok_or_else(|| EncodeError::Format("internal: unplaced node".into()))
    };
    let mut sensing = Sensing::<D>::new();
    let mut nodes = Vec::with_capacity(order.len() * 4);
    // With a release action every Done becomes Act(release) to a Done
    // appended after all other nodes, so edges still point forward.
    let release = domain.release();
    let mut actions: IndexSet<(D::Action, D::Frame)> = order
        .iter()
        .filter_map(|(i, frame)| match &strategy.nodes[*i].choice {
            Choice::Act { action, .. } => Some((action.clone(), frame.clone())),
            _ => None,
        })
        .collect();
    // The release record follows every other action.
    let release_index = actions.len();
    let mut dones: Vec<Node> = Vec::new();
    // Each hopeful end's probability, by its leaf number.
    let mut leaves: Vec<f64> = Vec::new();
    for (i, frame) in &order {
        let end = end_node(&strategy.nodes[*i].choice, promise.is_some(), &mut leaves)?;
        let node = match (&strategy.nodes[*i].choice, end) {
            (_, Some(end)) if release.is_some() => {
                dones.push(end);
                Node::Act {
                    action: index(release_index, "action")?,
                    next: index(order.len() + dones.len() - 1, "node")?,
                }
            }
            (_, Some(end)) => end,
            (Choice::GiveUp, None) => Node::GiveUp,
            (Choice::Act { action, next }, None) => {
                let child = at((*next, domain.frame_after(frame, action)))?;
                Node::Act {
                    action: index(
                        actions.insert_full((action.clone(), frame.clone())).0,
                        "action",
                    )?,
                    next: index(child, "node")?,
                }
            }
            (Choice::Sense { sensor, branches }, None) => {
                sensing.node(domain, sensor, branches, |c| at((c, frame.clone())))?
            }
            (Choice::Done { .. } | Choice::Hope { .. }, None) => {
                return Err(EncodeError::Format(
                    "internal: an end without its node".into(),
                ))
            }
        };
        nodes.extend(node.encode());
    }
    for d in &dones {
        nodes.extend(d.encode());
    }
    let actions = action_bytes(domain, &actions, release);
    let sensor_bytes: Vec<u8> = sensing.records.iter().flat_map(|s| s.encode()).collect();
    let promise_bytes = promise_section(promise, &leaves)?;
    let rig = domain.rig_config();
    let identity = identity_section(domain.identities().as_ref(), goals)?;
    let parts = Parts {
        domain: kind,
        goals: u32::try_from(goals).unwrap_or(u32::MAX),
        root: 0,
        max_depth: strategy.worst_case() + u32::from(release.is_some()),
        sections: Sections {
            actions: &actions,
            sensors: &sensor_bytes,
            nodes: &nodes,
            edges: &sensing.edges,
            data: &sensing.data,
            rig: &rig,
            promise: &promise_bytes,
            identity: &identity,
        },
    };
    write(&parts)
}

/// The identity section (empty without identities: a version-1 or -2
/// table, as before version 3).
pub fn identity_section(ids: Option<&Identities>, goals: usize) -> Result<Vec<u8>, EncodeError> {
    let Some(ids) = ids else {
        return Ok(Vec::new());
    };
    if ids.goals.len() != goals {
        return Err(EncodeError::Format(format!(
            "internal: {} goal identities for {goals} goals",
            ids.goals.len()
        )));
    }
    let names: Vec<&str> = ids.parts.iter().map(String::as_str).collect();
    let mut out = vec![0u8; identity::encoded_len(names.len(), goals)];
    let len = identity::encode_into(&names, &ids.goals, &mut out).map_err(|e| {
        EncodeError::Format(format!(
            "the parts' names or goal records do not fit the table ({e}): names are 1 to {} bytes",
            identity::NAME_BYTES
        ))
    })?;
    out.truncate(len);
    Ok(out)
}

/// The table node of an end that goes to a goal (`Done`, or `Hopeful`,
/// its probability pushed to `leaves`); `None` for any other choice.
fn end_node<D: Encode>(
    choice: &Choice<D>,
    promised: bool,
    leaves: &mut Vec<f64>,
) -> Result<Option<Node>, EncodeError> {
    Ok(match choice {
        Choice::Done { goal } => Some(Node::Done {
            goal: index(*goal, "goal")?,
        }),
        Choice::Hope { goal, probability } => {
            if !promised {
                return Err(EncodeError::Format(
                    "internal: a hopeful end in a plan without a promise".into(),
                ));
            }
            leaves.push(*probability);
            Some(Node::Hopeful {
                goal: index(*goal, "goal")?,
                leaf: index(leaves.len() - 1, "leaf")?,
            })
        }
        Choice::GiveUp | Choice::Act { .. } | Choice::Sense { .. } => None,
    })
}

/// The promise section (empty without a promise: a version-1 table).
fn promise_section(promise: Option<&Promise>, leaves: &[f64]) -> Result<Vec<u8>, EncodeError> {
    let Some(p) = promise else {
        return Ok(Vec::new());
    };
    let mut out = vec![0u8; Promise::encoded_len(leaves.len())];
    p.encode_into(leaves, &mut out)?;
    Ok(out)
}

/// The action records in table order, the release (if any) last.
fn action_bytes<D: Encode>(
    domain: &D,
    actions: &IndexSet<(D::Action, D::Frame)>,
    release: Option<gwn_runtime::Action>,
) -> Vec<u8> {
    let records = actions.iter().map(|(a, f)| domain.action_record(a, f));
    records.chain(release).flat_map(|a| a.encode()).collect()
}

/// The sensor records as they are met, their data and the sense nodes'
/// edges.
struct Sensing<D: Encode> {
    sensors: IndexSet<D::Sensor>,
    records: Vec<gwn_runtime::Sensor>,
    data: Vec<u8>,
    edges: Vec<u8>,
}

impl<D: Encode> Sensing<D> {
    fn new() -> Self {
        Sensing {
            sensors: IndexSet::new(),
            records: Vec::new(),
            data: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// A sense node, its edges to the table nodes that `at` places each
    /// branch's strategy node at.
    fn node(
        &mut self,
        domain: &D,
        sensor: &D::Sensor,
        branches: &[(u8, usize)],
        at: impl Fn(usize) -> Result<usize, EncodeError>,
    ) -> Result<Node, EncodeError> {
        let (s, new) = self.sensors.insert_full(sensor.clone());
        if new {
            self.records
                .push(domain.sensor_record(sensor, &mut self.data));
        }
        let first = self.edges.len() / 2;
        let count = self.records[s].branches() as usize;
        let mut slots = vec![NO_BRANCH; count];
        for (b, child) in branches {
            let slot = slots.get_mut(*b as usize).ok_or_else(|| {
                EncodeError::Format(format!("branch {b} beyond the sensor's {count} readings"))
            })?;
            *slot = index(at(*child)?, "node")?;
        }
        self.edges
            .extend(slots.iter().flat_map(|e| e.to_le_bytes()));
        Ok(Node::Sense {
            sensor: index(s, "sensor")?,
            first_edge: index(first, "edge")?,
        })
    }
}

/// `table` again with each `Done` node's goal replaced by `goal_of(node,
/// goal)`, `goals` goal sets, and `rig` as its rig section: for domains
/// that learn what their goals and calibration are only once the table
/// exists (the squeeze domain: how the part is held at each `Done`).
pub fn regoal(
    table: &[u8],
    goal_of: impl Fn(u16, u16) -> u16,
    goals: usize,
    rig: &[u8],
) -> Result<Vec<u8>, EncodeError> {
    regoal_identified(table, goal_of, goals, rig, None)
}

/// As [`regoal`], with the identity section for the new goals (`None`:
/// none, whatever the table had).
pub fn regoal_identified(
    table: &[u8],
    goal_of: impl Fn(u16, u16) -> u16,
    goals: usize,
    rig: &[u8],
    identities: Option<&Identities>,
) -> Result<Vec<u8>, EncodeError> {
    let identity = identity_section(identities, goals)?;
    let plan = gwn_runtime::Plan::parse(table)
        .map_err(|e| EncodeError::Format(format!("the table does not load: {e}")))?;
    let h = plan.header();
    let record = |what: &str| EncodeError::Format(format!("internal: unreadable {what}"));
    let mut actions = Vec::new();
    for i in 0..plan.action_count() {
        actions.extend(plan.action(i).ok_or_else(|| record("action"))?.encode());
    }
    let mut sensors = Vec::new();
    for i in 0..plan.sensor_count() {
        sensors.extend(plan.sensor(i).ok_or_else(|| record("sensor"))?.encode());
    }
    let mut nodes = Vec::new();
    let mut edges = vec![0u8; h.edges as usize * 2];
    for i in 0..plan.node_count() {
        let node = match plan.node(i).ok_or_else(|| record("node"))? {
            Node::Done { goal } => Node::Done {
                goal: index(usize::from(goal_of(i, goal)), "goal")?,
            },
            Node::Sense { sensor, first_edge } => {
                let n = plan
                    .sensor(sensor)
                    .ok_or_else(|| record("sensor"))?
                    .branches();
                for b in 0..n {
                    let e = plan.child(first_edge, b).unwrap_or(NO_BRANCH);
                    let at = (usize::from(first_edge) + usize::from(b)) * 2;
                    edges
                        .get_mut(at..at + 2)
                        .ok_or_else(|| record("edge"))?
                        .copy_from_slice(&e.to_le_bytes());
                }
                Node::Sense { sensor, first_edge }
            }
            Node::Hopeful { goal, leaf } => Node::Hopeful {
                goal: index(usize::from(goal_of(i, goal)), "goal")?,
                leaf,
            },
            n @ (Node::Act { .. } | Node::GiveUp) => n,
        };
        nodes.extend(node.encode());
    }
    let parts = Parts {
        domain: plan.domain(),
        goals: u32::try_from(goals).unwrap_or(u32::MAX),
        root: h.root,
        max_depth: h.max_depth,
        sections: Sections {
            actions: &actions,
            sensors: &sensors,
            nodes: &nodes,
            edges: &edges,
            data: plan.data(),
            rig,
            promise: plan.promise_section(),
            identity: &identity,
        },
    };
    write(&parts)
}

/// The table of `parts`.
fn write(parts: &Parts<'_>) -> Result<Vec<u8>, EncodeError> {
    let mut out = vec![0u8; table::encoded_len_bound(parts)];
    let len = table::write(parts, &mut out)?;
    out.truncate(len);
    Ok(out)
}
