//! Boot: the plan in its flash region, validated and checked against the
//! board.

use crate::board::Board;
use gwn_runtime::{Code, DomainKind, Plan};

/// The plan in `region`, or the fault code that refuses it: a load error
/// ([`Plan::from_region`]: no plan, corrupt, a future format, records of
/// another domain), [`Code::WrongDomain`] for a domain this board does not
/// run, or [`Code::BadRigConfig`] for a rig section that is missing where
/// the domain needs one (squeeze: the gripper section, tray: the servo
/// calibration) or that does not suit the board.
pub fn boot<'a, B: Board>(region: &'a [u8], board: &B) -> Result<Plan<'a>, Code> {
    let plan = Plan::from_region(region).map_err(|e| e.code())?;
    if !board.runs(plan.domain()) {
        return Err(Code::WrongDomain);
    }
    // Checked here, not left to each board: without its section a plan
    // would run uncalibrated.
    let needs_rig = matches!(plan.domain(), DomainKind::Squeeze | DomainKind::Tray);
    if needs_rig && plan.rig_config().is_empty() {
        return Err(Code::BadRigConfig);
    }
    board.check_rig(plan.domain(), plan.rig_config())?;
    Ok(plan)
}
