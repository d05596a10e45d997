//! Boot: a plan opened from its bytes (signed or not, as the controller's
//! keys say), and checked against the board.

use crate::board::Board;
use gwn_runtime::envelope::{self, Opened, PublicKey, Trust};
use gwn_runtime::{Code, DomainKind, Plan};

/// The plan at the start of `region`, or the fault code that refuses it:
/// an envelope's refusal ([`envelope::open`]: unsigned with keys, an
/// unknown key, a bad signature, another board, a rollback), a load error
/// ([`Plan::from_region`]: no plan, corrupt, a future format, records of
/// another domain), or the board's ([`check`]).
pub fn boot<'a, B: Board>(
    region: &'a [u8],
    board: &B,
    keys: &[PublicKey],
) -> Result<Opened<'a>, Code> {
    let trust = Trust {
        keys,
        board: board.signed_for(),
        running: None,
    };
    let opened = envelope::open(region, &trust)?;
    check(&opened.plan, board)?;
    Ok(opened)
}

/// [`Code::WrongDomain`] for a domain this board does not run, or
/// [`Code::BadRigConfig`] for a rig section that is missing where the
/// domain needs one (squeeze: the gripper section, tray: the servo
/// calibration) or that does not suit the board.
pub fn check<B: Board>(plan: &Plan<'_>, board: &B) -> Result<(), Code> {
    if !board.runs(plan.domain()) {
        return Err(Code::WrongDomain);
    }
    // Checked here, not left to each board: without its section a plan
    // would run uncalibrated.
    let needs_rig = matches!(plan.domain(), DomainKind::Squeeze | DomainKind::Tray);
    if needs_rig && plan.rig_config().is_empty() {
        return Err(Code::BadRigConfig);
    }
    board.check_rig(plan.domain(), plan.rig_config())
}
