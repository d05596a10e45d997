//! The gripper protocol's frames: fixed little-endian layouts on classic
//! CAN 2.0A identifiers from CANopen's predefined connection set (see
//! `docs/can-protocol.md`). [`decode`] is total: any identifier and data
//! give a [`Message`] or a typed [`DecodeError`], never a panic.

/// Identifier bases, after CiA 301: emergency, transmit PDO 1, receive
/// PDO 1, heartbeat. A node's identifiers are base + node id.
pub const FAULT_BASE: u16 = 0x080;
pub const REPLY_BASE: u16 = 0x180;
pub const COMMAND_BASE: u16 = 0x200;
pub const HEARTBEAT_BASE: u16 = 0x700;

/// Heartbeat states, as CANopen's NMT states.
pub const BOOT_UP: u8 = 0x00;
pub const STOPPED: u8 = 0x04;
pub const OPERATIONAL: u8 = 0x05;
pub const PRE_OPERATIONAL: u8 = 0x7F;

/// Command opcodes (byte 0 of a command and of its replies).
pub const SQUEEZE: u8 = 0x01;
pub const OPEN: u8 = 0x02;
pub const READ: u8 = 0x03;
pub const STOP: u8 = 0x04;
pub const CLEAR: u8 = 0x05;

/// Reply kinds (byte 2 of a reply).
pub const ACCEPTED: u8 = 0x01;
pub const DONE: u8 = 0x02;
pub const REJECTED: u8 = 0x03;

/// Emergency error codes are CANopen's manufacturer-specific range,
/// 0xFF00 + the runtime's fault code.
pub const EMCY_BASE: u16 = 0xFF00;

/// A node's identifiers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeId(u8);

impl NodeId {
    /// Node ids 1 to 127, as in CANopen.
    pub fn new(id: u8) -> Option<NodeId> {
        (1..=127).contains(&id).then_some(NodeId(id))
    }
    pub fn id(self) -> u8 {
        self.0
    }
    pub fn command(self) -> u16 {
        COMMAND_BASE + u16::from(self.0)
    }
    pub fn reply(self) -> u16 {
        REPLY_BASE + u16::from(self.0)
    }
    pub fn fault(self) -> u16 {
        FAULT_BASE + u16::from(self.0)
    }
    pub fn heartbeat(self) -> u16 {
        HEARTBEAT_BASE + u16::from(self.0)
    }
}

/// Controller to gripper, on `0x200 + node`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Turn the wrist to `angle_mdeg` (thousandths of a degree, 0 to
    /// 179,999) and close until the part stops turning. DLC 6.
    Squeeze { seq: u8, angle_mdeg: u32 },
    /// Open the jaws. DLC 2.
    Open { seq: u8 },
    /// Read the finger separation. DLC 2.
    Read { seq: u8 },
    /// Stop moving and hold where the jaws are. DLC 2.
    Stop { seq: u8 },
    /// Clear a latched fault. DLC 2.
    Clear { seq: u8 },
}

/// Gripper to controller, on `0x180 + node`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reply {
    /// A motion (squeeze, open) was accepted and has begun. DLC 3.
    Accepted { op: u8, seq: u8 },
    /// A command finished; for a squeeze, whether the jaws hold the part
    /// (contact). DLC 4.
    Done { op: u8, seq: u8, contact: bool },
    /// The finger separation in encoder counts; `valid` is false when the
    /// encoder cannot say (jaws open). DLC 8.
    Separation { seq: u8, valid: bool, counts: i32 },
    /// The command was refused, with a fault code (the gripper is in a
    /// fault until cleared, say). DLC 4.
    Rejected { op: u8, seq: u8, code: u8 },
}

impl Command {
    pub fn seq(self) -> u8 {
        match self {
            Command::Squeeze { seq, .. }
            | Command::Open { seq }
            | Command::Read { seq }
            | Command::Stop { seq }
            | Command::Clear { seq } => seq,
        }
    }

    pub fn op(self) -> u8 {
        match self {
            Command::Squeeze { .. } => SQUEEZE,
            Command::Open { .. } => OPEN,
            Command::Read { .. } => READ,
            Command::Stop { .. } => STOP,
            Command::Clear { .. } => CLEAR,
        }
    }
}

impl Reply {
    pub fn seq(self) -> u8 {
        match self {
            Reply::Accepted { seq, .. }
            | Reply::Done { seq, .. }
            | Reply::Separation { seq, .. }
            | Reply::Rejected { seq, .. } => seq,
        }
    }

    pub fn op(self) -> u8 {
        match self {
            Reply::Accepted { op, .. } | Reply::Done { op, .. } | Reply::Rejected { op, .. } => op,
            Reply::Separation { .. } => READ,
        }
    }
}

/// Any frame of the protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Message {
    Command(Command),
    Reply(Reply),
    /// An emergency from the gripper: its fault code.
    Fault {
        code: u8,
    },
    /// A heartbeat of node `node` in NMT state `state`.
    Heartbeat {
        node: u8,
        state: u8,
    },
}

/// Why a frame is not one of this node's messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// Not one of the node's identifiers (another node's traffic).
    Unrelated,
    /// The node's identifier with the wrong data length.
    BadDlc { id: u16, dlc: usize },
    /// An opcode, reply kind or field the protocol does not define.
    BadField { id: u16 },
}

/// The bytes of a message: its identifier for `node` (the gripper's) and
/// its data. Heartbeats carry their own node.
pub fn encode(node: NodeId, m: &Message) -> (u16, heapless::Vec<u8, 8>) {
    let mut d = heapless::Vec::<u8, 8>::new();
    // The layouts are at most 8 bytes, so no push can fail.
    let mut put = |bytes: &[u8]| {
        let _ = d.extend_from_slice(bytes);
    };
    let id = match *m {
        Message::Command(c) => {
            put(&[c.op(), c.seq()]);
            if let Command::Squeeze { angle_mdeg, .. } = c {
                put(&angle_mdeg.to_le_bytes());
            }
            node.command()
        }
        Message::Reply(r) => {
            match r {
                Reply::Accepted { op, seq } => put(&[op, seq, ACCEPTED]),
                Reply::Done { op, seq, contact } => put(&[op, seq, DONE, u8::from(contact)]),
                Reply::Separation { seq, valid, counts } => {
                    put(&[READ, seq, DONE, u8::from(valid)]);
                    put(&counts.to_le_bytes());
                }
                Reply::Rejected { op, seq, code } => put(&[op, seq, REJECTED, code]),
            }
            node.reply()
        }
        Message::Fault { code } => {
            let err = (EMCY_BASE | u16::from(code)).to_le_bytes();
            // Error code, error register (generic), our code, zeros.
            put(&[err[0], err[1], 0x01, code, 0, 0, 0, 0]);
            node.fault()
        }
        Message::Heartbeat { node: n, state } => {
            put(&[state]);
            HEARTBEAT_BASE + u16::from(n)
        }
    };
    (id, d)
}

fn bool_byte(b: u8, id: u16) -> Result<bool, DecodeError> {
    match b {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(DecodeError::BadField { id }),
    }
}

/// The message of standard identifier `id` with `data`, seen by a party of
/// gripper `node`'s exchanges; heartbeats of any node decode.
pub fn decode(node: NodeId, id: u16, data: &[u8]) -> Result<Message, DecodeError> {
    let dlc = data.len();
    let bad_dlc = DecodeError::BadDlc { id, dlc };
    let bad = DecodeError::BadField { id };
    if (HEARTBEAT_BASE + 1..=HEARTBEAT_BASE + 127).contains(&id) {
        let [state] = data else { return Err(bad_dlc) };
        return match *state {
            BOOT_UP | STOPPED | OPERATIONAL | PRE_OPERATIONAL => Ok(Message::Heartbeat {
                node: (id - HEARTBEAT_BASE) as u8,
                state: *state,
            }),
            _ => Err(bad),
        };
    }
    if id == node.command() {
        let (op, seq, rest) = match data {
            [op, seq, rest @ ..] => (*op, *seq, rest),
            _ => return Err(bad_dlc),
        };
        let c = match (op, rest) {
            (SQUEEZE, [a, b, c, d]) => {
                let angle_mdeg = u32::from_le_bytes([*a, *b, *c, *d]);
                if angle_mdeg >= 180_000 {
                    return Err(bad);
                }
                Command::Squeeze { seq, angle_mdeg }
            }
            (OPEN, []) => Command::Open { seq },
            (READ, []) => Command::Read { seq },
            (STOP, []) => Command::Stop { seq },
            (CLEAR, []) => Command::Clear { seq },
            (SQUEEZE | OPEN | READ | STOP | CLEAR, _) => return Err(bad_dlc),
            _ => return Err(bad),
        };
        return Ok(Message::Command(c));
    }
    if id == node.reply() {
        let r = match *data {
            [op, seq, ACCEPTED] if op == SQUEEZE || op == OPEN => Reply::Accepted { op, seq },
            [op, seq, DONE, contact] if op != READ && (SQUEEZE..=CLEAR).contains(&op) => {
                Reply::Done {
                    op,
                    seq,
                    contact: bool_byte(contact, id)?,
                }
            }
            [READ, seq, DONE, valid, a, b, c, d] => Reply::Separation {
                seq,
                valid: bool_byte(valid, id)?,
                counts: i32::from_le_bytes([a, b, c, d]),
            },
            [op, seq, REJECTED, code] if (SQUEEZE..=CLEAR).contains(&op) => {
                Reply::Rejected { op, seq, code }
            }
            _ if matches!(dlc, 3 | 4 | 8) => return Err(bad),
            _ => return Err(bad_dlc),
        };
        return Ok(Message::Reply(r));
    }
    if id == node.fault() {
        let [e0, e1, _register, code, ..] = *data else {
            return Err(bad_dlc);
        };
        if dlc != 8 || u16::from_le_bytes([e0, e1]) & 0xFF00 != EMCY_BASE {
            return Err(if dlc != 8 { bad_dlc } else { bad });
        }
        return Ok(Message::Fault { code });
    }
    Err(DecodeError::Unrelated)
}

/// Angles of the table's squeezes (radians in `[0, π)`) as the protocol
/// carries them; `None` outside that.
pub fn angle_mdeg(radians: f32) -> Option<u32> {
    let md = radians * (180_000.0 / core::f32::consts::PI);
    (md.is_finite() && (0.0..180_000.0).contains(&md)).then_some(md as u32)
}
