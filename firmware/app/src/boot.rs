//! Boot: the plan in its flash region, validated and checked against the
//! board.

use crate::board::Board;
use gwn_runtime::{Code, Plan};

/// The plan in `region`, or the fault code that refuses it: a load error
/// ([`Plan::from_region`]: no plan, corrupt, a future format),
/// [`Code::WrongDomain`] for a domain this board does not run, or
/// [`Code::BadRigConfig`] for a rig section that does not suit it.
pub fn boot<'a, B: Board>(region: &'a [u8], board: &B) -> Result<Plan<'a>, Code> {
    let plan = Plan::from_region(region).map_err(|e| e.code())?;
    if !board.runs(plan.domain()) {
        return Err(Code::WrongDomain);
    }
    board.check_rig(plan.domain(), plan.rig_config())?;
    Ok(plan)
}
