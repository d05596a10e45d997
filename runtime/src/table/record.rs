//! The fixed-width records of the `actions`, `sensors`, `nodes` and `data`
//! sections.

use super::{ACTION_BYTES, NODE_BYTES, SENSOR_BYTES};

/// Something the robot does.
/// Exhaustive on purpose: the workspace matches it without `_` arms, so a
/// new variant makes the compiler list every place it touches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// The task's action `index` (finite domain).
    Finite { index: u16 },
    /// Open the jaws if closed, turn the gripper to `angle` (radians, in
    /// `[0, π)`, gripper frame), and close until the part stops turning.
    Squeeze { angle: f32 },
    /// Tilt the tray so that gravity pulls toward `azimuth` (radians, in
    /// `[0, 2π)`, tray frame: 0 is east, π/2 north), and wait until the
    /// part rests.
    Tilt { azimuth: f32 },
    /// Open the gripper's jaws, releasing the part where it lies.
    Open,
    /// Move the tray's beam `beam` to `distance_mm` from its wall (mm,
    /// finite and above 0): a configurable sensor placed by the plan.
    MoveBeam { beam: u16, distance_mm: f32 },
}

impl Action {
    pub fn encode(self) -> [u8; ACTION_BYTES] {
        match self {
            Action::Finite { index } => {
                let i = index.to_le_bytes();
                [0, 0, i[0], i[1], 0, 0, 0, 0]
            }
            Action::Squeeze { angle } => {
                let a = angle.to_le_bytes();
                [1, 0, 0, 0, a[0], a[1], a[2], a[3]]
            }
            Action::Tilt { azimuth } => {
                let a = azimuth.to_le_bytes();
                [2, 0, 0, 0, a[0], a[1], a[2], a[3]]
            }
            Action::Open => [3, 0, 0, 0, 0, 0, 0, 0],
            Action::MoveBeam { beam, distance_mm } => {
                let (b, d) = (beam.to_le_bytes(), distance_mm.to_le_bytes());
                [4, 0, b[0], b[1], d[0], d[1], d[2], d[3]]
            }
        }
    }

    #[inline]
    pub fn decode(b: [u8; ACTION_BYTES]) -> Option<Self> {
        let [tag, reserved, i0, i1, p0, p1, p2, p3] = b;
        let param = [p0, p1, p2, p3];
        match (tag, reserved, [i0, i1]) {
            (0, 0, i) if param == [0; 4] => Some(Action::Finite {
                index: u16::from_le_bytes(i),
            }),
            (1, 0, [0, 0]) => {
                let angle = f32::from_le_bytes(param);
                (angle.is_finite() && (0.0..core::f32::consts::PI).contains(&angle))
                    .then_some(Action::Squeeze { angle })
            }
            (2, 0, [0, 0]) => {
                let azimuth = f32::from_le_bytes(param);
                (azimuth.is_finite() && (0.0..core::f32::consts::TAU).contains(&azimuth))
                    .then_some(Action::Tilt { azimuth })
            }
            (3, 0, [0, 0]) if param == [0; 4] => Some(Action::Open),
            (4, 0, b) => {
                let distance_mm = f32::from_le_bytes(param);
                (distance_mm.is_finite() && distance_mm > 0.0).then_some(Action::MoveBeam {
                    beam: u16::from_le_bytes(b),
                    distance_mm,
                })
            }
            _ => None,
        }
    }
}

/// A raw sensor value: a reading's index for finite sensors, encoder counts
/// for the finger-separation sensor.
pub type Reading = i32;

/// Bytes of one threshold in the data section: `i32` counts, `f32` mm.
pub const THRESHOLD_BYTES: usize = 8;

/// How a sensor's raw reading maps to one of a sense node's branches.
/// Exhaustive on purpose: the workspace matches it without `_` arms, so a
/// new variant makes the compiler list every place it touches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sensor {
    /// The task's sensor `index`; raw reading `r` in `0..readings` is branch `r`.
    Finite { index: u16, readings: u8 },
    /// Finger separation in encoder counts, cut into `bins` branches by
    /// `bins - 1` increasing thresholds stored in the data section from
    /// threshold index `first`: branch = number of thresholds `<=` reading.
    Separation { bins: u8, first: u16 },
    /// The tray's optical-interrupt beam `index`: raw 1 (high) is unbroken,
    /// branch 1; raw 0 is broken, branch 0.
    Beam { index: u16 },
}

impl Sensor {
    #[inline]
    pub fn branches(self) -> u8 {
        match self {
            Sensor::Finite { readings, .. } => readings,
            Sensor::Separation { bins, .. } => bins,
            Sensor::Beam { .. } => 2,
        }
    }

    pub fn encode(self) -> [u8; SENSOR_BYTES] {
        match self {
            Sensor::Finite { index, readings } => {
                let i = index.to_le_bytes();
                [0, readings, i[0], i[1], 0, 0, 0, 0]
            }
            Sensor::Separation { bins, first } => {
                let f = first.to_le_bytes();
                [1, bins, f[0], f[1], 0, 0, 0, 0]
            }
            Sensor::Beam { index } => {
                let i = index.to_le_bytes();
                [2, 2, i[0], i[1], 0, 0, 0, 0]
            }
        }
    }

    #[inline]
    pub fn decode(b: [u8; SENSOR_BYTES]) -> Option<Self> {
        let [tag, branches, i0, i1, d0, d1, d2, d3] = b;
        let index = u16::from_le_bytes([i0, i1]);
        match (tag, [d0, d1, d2, d3]) {
            (0, [0, 0, 0, 0]) if branches > 0 => Some(Sensor::Finite {
                index,
                readings: branches,
            }),
            (1, [0, 0, 0, 0]) if branches > 0 => Some(Sensor::Separation {
                bins: branches,
                first: index,
            }),
            (2, [0, 0, 0, 0]) if branches == 2 => Some(Sensor::Beam { index }),
            _ => None,
        }
    }
}

/// Encodes one separation threshold for the data section.
pub fn encode_threshold(counts: i32, mm: f32) -> [u8; THRESHOLD_BYTES] {
    let (c, m) = (counts.to_le_bytes(), mm.to_le_bytes());
    [c[0], c[1], c[2], c[3], m[0], m[1], m[2], m[3]]
}

/// One node of the strategy DAG.
/// Exhaustive on purpose: the workspace matches it without `_` arms, so a
/// new variant makes the compiler list every place it touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    Done {
        goal: u16,
    },
    Act {
        action: u16,
        next: u16,
    },
    Sense {
        sensor: u16,
        first_edge: u16,
    },
    /// The plan ends claiming `goal` (below 0x3FFF), which holds with the
    /// probability number `leaf` of the promise section (version 2 only).
    Hopeful {
        goal: u16,
        leaf: u16,
    },
    /// The plan ends knowing its goal is out of reach (version 2 only).
    GiveUp,
}

impl Node {
    const ARG: u16 = 0x3FFF;
    /// The link of a give-up node, which has none.
    const NO_LINK: u16 = 0xFFFF;

    /// Whether the node ends a run.
    pub fn is_leaf(self) -> bool {
        match self {
            Node::Done { .. } | Node::Hopeful { .. } | Node::GiveUp => true,
            Node::Act { .. } | Node::Sense { .. } => false,
        }
    }

    pub fn encode(self) -> [u8; NODE_BYTES] {
        let (kind, arg, link) = match self {
            Node::Done { goal } => (0u16, goal, 0u16),
            Node::Act { action, next } => (1, action, next),
            Node::Sense { sensor, first_edge } => (2, sensor, first_edge),
            Node::Hopeful { goal, leaf } => (3, goal, leaf),
            Node::GiveUp => (3, Self::ARG, Self::NO_LINK),
        };
        let w = ((kind << 14) | (arg & Self::ARG)).to_le_bytes();
        let l = link.to_le_bytes();
        [w[0], w[1], l[0], l[1]]
    }

    /// Decodes any kind; whether the table's version allows it is the
    /// loader's check.
    #[inline]
    pub fn decode(b: [u8; NODE_BYTES]) -> Option<Self> {
        let [w0, w1, l0, l1] = b;
        let word = u16::from_le_bytes([w0, w1]);
        let link = u16::from_le_bytes([l0, l1]);
        let arg = word & Self::ARG;
        match word >> 14 {
            0 if link == 0 => Some(Node::Done { goal: arg }),
            1 => Some(Node::Act {
                action: arg,
                next: link,
            }),
            2 => Some(Node::Sense {
                sensor: arg,
                first_edge: link,
            }),
            3 if arg == Self::ARG => (link == Self::NO_LINK).then_some(Node::GiveUp),
            3 => Some(Node::Hopeful {
                goal: arg,
                leaf: link,
            }),
            _ => None,
        }
    }
}
