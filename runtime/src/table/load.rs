//! The loader: a table from untrusted bytes, validated without allocating.

use super::record::{Action, Node, Reading, Sensor, THRESHOLD_BYTES};
use super::*;

/// A validated table, borrowing the bytes it was parsed from.
#[derive(Clone, Copy, Debug)]
pub struct Plan<'a> {
    header: Header,
    /// The stored CRC-32: the plan's identity.
    crc: u32,
    domain: DomainKind,
    sections: Sections<'a>,
    /// Hopeful leaves' probabilities in the promise section (0 in version 1).
    leaves: u32,
    /// Parts the identity section names (0 without one).
    parts: u8,
}

#[inline]
fn record<const N: usize>(section: &[u8], index: usize) -> Option<[u8; N]> {
    let start = index.checked_mul(N)?;
    let bytes = section.get(start..start.checked_add(N)?)?;
    bytes.try_into().ok()
}

fn limit(section: Section, count: u32, max: u32) -> Result<(), LoadError> {
    if count > max {
        Err(LoadError::Oversize {
            section,
            count,
            max,
        })
    } else {
        Ok(())
    }
}

fn sized(section: Section, bytes: &[u8], count: u32, width: usize) -> Result<(), LoadError> {
    let expected = (count as usize).saturating_mul(width);
    if bytes.len() == expected {
        Ok(())
    } else {
        Err(LoadError::SectionSize {
            section,
            len: bytes.len(),
            expected,
        })
    }
}

/// Whether `action` is one a table of `domain` may hold.
fn action_of(domain: DomainKind, action: Action) -> bool {
    matches!(
        (domain, action),
        (DomainKind::Finite, Action::Finite { .. })
            | (DomainKind::Squeeze, Action::Squeeze { .. } | Action::Open)
            | (
                DomainKind::Tray,
                Action::Tilt { .. } | Action::MoveBeam { .. }
            )
    )
}

/// Whether `sensor` is one a table of `domain` may hold.
fn sensor_of(domain: DomainKind, sensor: Sensor) -> bool {
    matches!(
        (domain, sensor),
        (DomainKind::Finite, Sensor::Finite { .. })
            | (DomainKind::Squeeze, Sensor::Separation { .. })
            | (DomainKind::Tray, Sensor::Beam { .. })
    )
}

/// Bytes at the start of a region that must all be erased for it to count
/// as blank.
pub const BLANK_PREFIX: usize = 16;

/// Whether the stored CRC of `table` reads as erased flash (all 0xFF) or
/// an unloaded emulated region (all 0x00).
fn ends_erased(table: &[u8]) -> bool {
    let crc = table.get(table.len().saturating_sub(4)..).unwrap_or(&[]);
    crc.len() == 4 && (crc.iter().all(|b| *b == 0xFF) || crc.iter().all(|b| *b == 0))
}

/// The header at the start of `bytes`, checking magic and version first.
fn header_of(bytes: &[u8]) -> Result<Header, LoadError> {
    let truncated = LoadError::Truncated {
        expected: None,
        got: bytes.len(),
    };
    match bytes.get(..MAGIC.len()) {
        None => return Err(truncated),
        Some(m) if m != MAGIC => return Err(LoadError::BadMagic),
        Some(_) => {}
    }
    let prefix = postcard::take_from_bytes::<([u8; 4], u16)>(bytes);
    match prefix {
        Ok(((_, v), _)) if Sections::count(v).is_some() => {}
        Ok(((_, v), _)) => return Err(LoadError::UnsupportedVersion(v)),
        Err(_) => return Err(truncated),
    }
    match postcard::take_from_bytes::<Header>(bytes) {
        Ok((h, _)) => Ok(h),
        Err(postcard::Error::DeserializeUnexpectedEnd) => Err(truncated),
        Err(_) => Err(LoadError::Malformed),
    }
}

impl<'a> Plan<'a> {
    /// Validates the plan at the start of a flash region: the table reads
    /// its own length from its header and what follows is ignored. A region
    /// whose first [`BLANK_PREFIX`] bytes are all 0xFF (erased flash) or
    /// all 0x00 (an emulated region nothing was loaded into) holds
    /// [`LoadError::NoPlan`]; a table whose CRC is wrong and still erased
    /// was cut short ([`LoadError::Truncated`]). Never panics and never
    /// allocates.
    pub fn from_region(region: &'a [u8]) -> Result<Plan<'a>, LoadError> {
        let start = region.get(..BLANK_PREFIX).unwrap_or(region);
        if start.iter().all(|b| *b == 0xFF) || start.iter().all(|b| *b == 0) {
            return Err(LoadError::NoPlan);
        }
        let total = header_of(region)?.total_len;
        let bytes = region.get(..total as usize).ok_or(LoadError::Truncated {
            expected: Some(total),
            got: region.len(),
        })?;
        match Plan::parse(bytes) {
            // A table whose end is still erased was cut short in flashing.
            Err(LoadError::CrcMismatch { .. }) if ends_erased(bytes) => {
                let erased = bytes.last().copied().unwrap_or(0xFF);
                let got = bytes
                    .iter()
                    .rposition(|b| *b != erased)
                    .map_or(0, |i| i + 1);
                Err(LoadError::Truncated {
                    expected: Some(total),
                    got,
                })
            }
            other => other,
        }
    }

    /// Validates `bytes`, exactly one table, as a table. Never panics and
    /// never allocates.
    pub fn parse(bytes: &'a [u8]) -> Result<Plan<'a>, LoadError> {
        let truncated = |expected| LoadError::Truncated {
            expected,
            got: bytes.len(),
        };
        let header = header_of(bytes)?;
        let total = header.total_len as usize;
        if bytes.len() < total {
            return Err(truncated(Some(header.total_len)));
        }
        if bytes.len() > total {
            return Err(LoadError::TrailingBytes {
                expected: header.total_len,
                got: bytes.len(),
            });
        }
        let body_len = total.checked_sub(4).ok_or(LoadError::Malformed)?;
        let (body, stored) = bytes
            .split_at_checked(body_len)
            .ok_or(LoadError::Malformed)?;
        let stored = u32::from_le_bytes(stored.try_into().map_err(|_| LoadError::Malformed)?);
        let computed = crc32(body);
        if stored != computed {
            return Err(LoadError::CrcMismatch { stored, computed });
        }
        limit(Section::Actions, header.actions, MAX_ACTIONS)?;
        limit(Section::Sensors, header.sensors, MAX_SENSORS)?;
        limit(Section::Nodes, header.nodes, MAX_NODES)?;
        limit(Section::Edges, header.edges, MAX_EDGES)?;
        limit(Section::Goals, header.goals, MAX_GOALS)?;
        let domain =
            DomainKind::from_code(header.domain).ok_or(LoadError::UnknownDomain(header.domain))?;
        let wire = match postcard::take_from_bytes::<Wire<'a>>(body) {
            Ok((w, [])) => w,
            _ => return Err(LoadError::Malformed),
        };
        if wire.header != header {
            return Err(LoadError::Malformed);
        }
        let s = wire.sections;
        sized(Section::Actions, s.actions, header.actions, ACTION_BYTES)?;
        sized(Section::Sensors, s.sensors, header.sensors, SENSOR_BYTES)?;
        sized(Section::Nodes, s.nodes, header.nodes, NODE_BYTES)?;
        sized(Section::Edges, s.edges, header.edges, EDGE_BYTES)?;
        limit(Section::Data, s.data.len() as u32, MAX_DATA)?;
        limit(Section::Rig, s.rig.len() as u32, MAX_RIG)?;
        let leaves = match header.version {
            VERSION_1 => 0,
            VERSION_3 if s.promise.is_empty() => 0,
            _ => Promise::decode(s.promise).ok_or(LoadError::BadPromise)?.1,
        };
        let parts = match header.version {
            VERSION_3 => identity::check(s.identity, header.goals).ok_or(LoadError::BadIdentity)?,
            _ => 0,
        };
        let plan = Plan {
            header,
            crc: stored,
            domain,
            sections: wire.sections,
            leaves,
            parts,
        };
        plan.check_records()?;
        Ok(plan)
    }

    fn check_records(&self) -> Result<(), LoadError> {
        let h = &self.header;
        self.check_sections()?;
        for i in 0..h.actions {
            let action = self.action(i as u16).ok_or(LoadError::BadRecord {
                section: Section::Actions,
                index: i,
            })?;
            if !action_of(self.domain, action) {
                return Err(LoadError::ForeignRecord {
                    section: Section::Actions,
                    index: i,
                });
            }
        }
        for i in 0..h.sensors {
            let bad = LoadError::BadRecord {
                section: Section::Sensors,
                index: i,
            };
            let sensor = self.sensor(i as u16).ok_or(bad)?;
            if !sensor_of(self.domain, sensor) {
                return Err(LoadError::ForeignRecord {
                    section: Section::Sensors,
                    index: i,
                });
            }
            match sensor {
                Sensor::Finite { .. } | Sensor::Beam { .. } => {}
                Sensor::Separation { bins, first } => {
                    let mut last = i32::MIN;
                    for k in 0..u16::from(bins) - 1 {
                        let (counts, mm) = self.threshold(first.saturating_add(k)).ok_or(bad)?;
                        if counts <= last && k > 0 || !mm.is_finite() {
                            return Err(bad);
                        }
                        last = counts;
                    }
                }
            }
        }
        if h.root >= h.nodes {
            return Err(LoadError::IndexOutOfRange {
                node: h.root,
                what: Section::Nodes,
                index: h.root,
                count: h.nodes,
            });
        }
        for i in 0..h.nodes {
            self.check_node(i)?;
        }
        Ok(())
    }

    /// Only squeeze tables have thresholds; finite tables have no rig
    /// section; a gripper section (its magic) belongs to squeeze tables
    /// alone. Whether a rig section decodes is the controller's check.
    fn check_sections(&self) -> Result<(), LoadError> {
        let gripper = self.sections.rig.starts_with(&super::GRIPPER_MAGIC);
        let foreign = |section| Err(LoadError::ForeignSection { section });
        match self.domain {
            DomainKind::Squeeze if !self.sections.rig.is_empty() && !gripper => {
                foreign(Section::Rig)
            }
            DomainKind::Squeeze => Ok(()),
            DomainKind::Tray | DomainKind::Finite if !self.sections.data.is_empty() => {
                foreign(Section::Data)
            }
            DomainKind::Tray if gripper => foreign(Section::Rig),
            DomainKind::Finite if !self.sections.rig.is_empty() => foreign(Section::Rig),
            DomainKind::Tray | DomainKind::Finite => Ok(()),
        }
    }

    fn check_node(&self, i: u32) -> Result<(), LoadError> {
        let h = &self.header;
        let out_of_range = |what, index: u32, count| LoadError::IndexOutOfRange {
            node: i,
            what,
            index,
            count,
        };
        let child = |to: u16| {
            let to = u32::from(to);
            if to >= h.nodes {
                Err(out_of_range(Section::Nodes, to, h.nodes))
            } else if to <= i {
                Err(LoadError::NonForwardEdge { from: i, to })
            } else {
                Ok(())
            }
        };
        let node = self.node(i as u16).ok_or(LoadError::BadRecord {
            section: Section::Nodes,
            index: i,
        })?;
        match node {
            Node::Done { goal } => {
                if u32::from(goal) >= h.goals {
                    return Err(out_of_range(Section::Goals, goal.into(), h.goals));
                }
            }
            Node::Act { action, next } => {
                if u32::from(action) >= h.actions {
                    return Err(out_of_range(Section::Actions, action.into(), h.actions));
                }
                child(next)?;
            }
            Node::Sense { sensor, first_edge } => {
                let s = self.sensor(sensor).ok_or(out_of_range(
                    Section::Sensors,
                    sensor.into(),
                    h.sensors,
                ))?;
                let end = u32::from(first_edge) + u32::from(s.branches());
                if end > h.edges {
                    return Err(out_of_range(Section::Edges, end - 1, h.edges));
                }
                for b in 0..s.branches() {
                    match self.edge(first_edge, b) {
                        Some(NO_BRANCH) => {}
                        Some(to) => child(to)?,
                        None => return Err(out_of_range(Section::Edges, end - 1, h.edges)),
                    }
                }
            }
            Node::Hopeful { goal, leaf } => {
                self.stochastic_leaf(i)?;
                if u32::from(goal) >= h.goals {
                    return Err(out_of_range(Section::Goals, goal.into(), h.goals));
                }
                if u32::from(leaf) >= self.leaves {
                    return Err(out_of_range(Section::Promise, leaf.into(), self.leaves));
                }
            }
            Node::GiveUp => self.stochastic_leaf(i)?,
        }
        Ok(())
    }

    /// Hopeful and give-up nodes exist from version 2 on, and only in a
    /// controller built to run them (feature `hopeful`).
    fn stochastic_leaf(&self, i: u32) -> Result<(), LoadError> {
        // Stochastic leaves need a promise: version 3 may have none.
        if self.header.version == VERSION_1 || self.sections.promise.is_empty() {
            Err(LoadError::BadRecord {
                section: Section::Nodes,
                index: i,
            })
        } else if cfg!(feature = "hopeful") {
            Ok(())
        } else {
            Err(LoadError::UnsupportedLeaf { node: i })
        }
    }

    #[inline]
    fn edge(&self, first_edge: u16, branch: u8) -> Option<u16> {
        let i = usize::from(first_edge) + usize::from(branch);
        record::<EDGE_BYTES>(self.sections.edges, i).map(u16::from_le_bytes)
    }

    pub fn header(&self) -> &Header {
        &self.header
    }
    /// The table format's version: [`VERSION_1`] or [`VERSION_2`].
    pub fn version(&self) -> u16 {
        self.header.version
    }
    /// What a stochastic plan claims; `None` for a version-1 table.
    pub fn promise(&self) -> Option<Promise> {
        match self.header.version {
            VERSION_1 => None,
            _ if self.sections.promise.is_empty() => None,
            _ => Promise::decode(self.sections.promise).map(|(p, _)| p),
        }
    }
    /// Hopeful leaves in the promise section (0 in a version-1 table).
    pub fn leaf_count(&self) -> u32 {
        self.leaves
    }
    /// The probability that leaf `leaf`'s claimed goal holds once a run
    /// reaches it.
    pub fn leaf_probability(&self, leaf: u16) -> Option<f64> {
        if u32::from(leaf) < self.leaves {
            promise::leaf(self.sections.promise, leaf.into())
        } else {
            None
        }
    }
    /// The plan's identity: its stored CRC-32, as `gwn plan`, `gwn explain`
    /// and the firmware print it (`{:08x}`).
    pub fn id(&self) -> u32 {
        self.crc
    }
    pub fn domain(&self) -> DomainKind {
        self.domain
    }
    #[inline]
    pub fn root(&self) -> u16 {
        self.header.root as u16
    }
    #[inline]
    pub fn max_depth(&self) -> u32 {
        self.header.max_depth
    }
    pub fn node_count(&self) -> u16 {
        self.header.nodes as u16
    }
    pub fn action_count(&self) -> u16 {
        self.header.actions as u16
    }
    pub fn sensor_count(&self) -> u16 {
        self.header.sensors as u16
    }
    pub fn goal_count(&self) -> u16 {
        self.header.goals as u16
    }
    /// Sensor parameters (thresholds); empty in finite plans.
    pub fn data(&self) -> &'a [u8] {
        self.sections.data
    }
    /// Rig configuration (calibration); empty in finite plans.
    pub fn rig_config(&self) -> &'a [u8] {
        self.sections.rig
    }
    /// The promise section as stored (version 2); empty in version 1.
    pub fn promise_section(&self) -> &'a [u8] {
        self.sections.promise
    }

    /// The identity section (empty before version 3).
    pub fn identity_section(&self) -> &'a [u8] {
        self.sections.identity
    }

    /// How many parts the plan tells apart (0: the table names none).
    pub fn part_count(&self) -> u8 {
        self.parts
    }

    /// Part `part`'s name, as the task file gives it.
    pub fn part_name(&self, part: u8) -> Option<&'a str> {
        if part < self.parts {
            identity::name(self.sections.identity, part)
        } else {
            None
        }
    }

    /// What holds at goal `goal` beyond the goal itself: the part and
    /// calibration; `None` when the table has no identity section.
    pub fn goal_info(&self, goal: u16) -> Option<GoalInfo> {
        if self.parts == 0 || u32::from(goal) >= self.header.goals {
            return None;
        }
        identity::goal(self.sections.identity, self.parts, goal.into())
    }

    #[inline]
    pub fn node(&self, i: u16) -> Option<Node> {
        record(self.sections.nodes, i.into()).and_then(Node::decode)
    }
    #[inline]
    pub fn action(&self, i: u16) -> Option<Action> {
        record(self.sections.actions, i.into()).and_then(Action::decode)
    }
    #[inline]
    pub fn sensor(&self, i: u16) -> Option<Sensor> {
        record(self.sections.sensors, i.into()).and_then(Sensor::decode)
    }
    /// Threshold `k` of the data section: (encoder counts, millimetres).
    #[inline]
    pub fn threshold(&self, k: u16) -> Option<(i32, f32)> {
        let [c0, c1, c2, c3, m0, m1, m2, m3] =
            record::<THRESHOLD_BYTES>(self.sections.data, k.into())?;
        Some((
            i32::from_le_bytes([c0, c1, c2, c3]),
            f32::from_le_bytes([m0, m1, m2, m3]),
        ))
    }

    /// The branch a raw reading selects, or `None` if no branch can match it.
    #[inline]
    pub fn branch(&self, sensor: Sensor, raw: Reading) -> Option<u8> {
        match sensor {
            Sensor::Finite { readings, .. } => u8::try_from(raw).ok().filter(|b| *b < readings),
            Sensor::Beam { .. } => u8::try_from(raw).ok().filter(|b| *b < 2),
            Sensor::Separation { bins, first } => {
                let mut b = 0u8;
                while b + 1 < bins {
                    let (t, _) = self.threshold(first.saturating_add(b.into()))?;
                    if raw < t {
                        break;
                    }
                    b += 1;
                }
                Some(b)
            }
        }
    }

    /// The node a sense node's branch leads to; `None` where the model says
    /// the reading cannot occur.
    #[inline]
    pub fn child(&self, first_edge: u16, branch: u8) -> Option<u16> {
        self.edge(first_edge, branch).filter(|e| *e != NO_BRANCH)
    }
}
