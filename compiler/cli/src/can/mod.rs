//! The gripper over Linux SocketCAN: `gwn run --can` (the controller, with
//! the runtime's `GripperRig`, the very code a firmware runs) and `gwn
//! gripper-sim` (the gripper and the part, with the squeeze model as
//! nature); plan updates over CAN (`gwn upload --can`, `gwn controller
//! --can`). Frames and timing: `docs/can-protocol.md`.

pub mod run;
pub mod sim;
pub mod update;

use crate::io::Failure;
use gwn_runtime::gripper::frame::NodeId;
use socketcan::{CanSocket, Socket};

/// The gripper's default node id.
pub const GRIPPER_NODE: u8 = 0x10;
/// The controller's default node id (its heartbeat is `0x700 + id`).
pub const CONTROLLER_NODE: u8 = 0x01;

pub fn node(id: u8, what: &str) -> Result<NodeId, Failure> {
    NodeId::new(id).ok_or_else(|| Failure::input(format!("{what} {id}: a CAN node id is 1 to 127")))
}

/// A non-blocking socket on `iface`.
pub fn open(iface: &str) -> Result<CanSocket, Failure> {
    let s = CanSocket::open(iface).map_err(|e| {
        // ENODEV, or no CAN in the kernel at all.
        let hint = match e.raw_os_error() {
            Some(19) => format!(
                "; is it up? (sudo modprobe vcan; sudo ip link add dev {iface} type vcan; sudo ip link set up {iface}; a kernel without CAN: tests/vcan/run.sh)"
            ),
            Some(97) => "; this kernel has no SocketCAN (tests/vcan/run.sh runs one in a VM)".into(),
            _ => String::new(),
        };
        Failure::input(format!("--can {iface}: cannot open the CAN interface: {e}{hint}"))
    })?;
    s.set_nonblocking(true)
        .map_err(|e| Failure::input(format!("--can {iface}: {e}")))?;
    Ok(s)
}
