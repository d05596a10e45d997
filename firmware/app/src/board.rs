//! What a board tells the application about itself.

use gwn_runtime::{Code, DomainKind};

pub trait Board {
    /// A short name, for logs.
    fn name(&self) -> &'static str;

    /// The board name signed plans must carry (`gwn sign --board`): this
    /// board's name, unless it stands in for another.
    fn signed_for(&self) -> &'static str {
        self.name()
    }

    /// Whether this controller runs plans of `kind`.
    fn runs(&self, kind: DomainKind) -> bool;

    /// Checks a plan's rig section (its calibration) against this
    /// controller's hardware; [`Code::BadRigConfig`] if it does not suit.
    fn check_rig(&self, kind: DomainKind, rig: &[u8]) -> Result<(), Code>;

    /// Bytes of stack used so far, where the board measures it.
    fn stack_used(&self) -> Option<u32> {
        None
    }
}

/// The domains this build of the application accepts (cargo features
/// `finite`, `squeeze`, `tray`): a co-simulation board runs every one its
/// build includes.
// The arms differ by build, though not in the default one.
#[allow(clippy::match_like_matches_macro)]
pub fn built_for(kind: DomainKind) -> bool {
    match kind {
        DomainKind::Finite => cfg!(feature = "finite"),
        DomainKind::Squeeze => cfg!(feature = "squeeze"),
        DomainKind::Tray => cfg!(feature = "tray"),
    }
}

/// The rig sections a plan of `kind` may carry on a board without its own
/// calibration needs: a tray plan's servo calibration and a squeeze plan's
/// gripper section must decode, finite plans carry none.
pub fn check_rig_section(kind: DomainKind, rig: &[u8]) -> Result<(), Code> {
    let ok = match kind {
        DomainKind::Tray => gwn_runtime::tray::TrayConfig::decode(rig).is_some(),
        DomainKind::Squeeze => gwn_runtime::gripper::GripperConfig::decode(rig).is_some(),
        DomainKind::Finite => rig.is_empty(),
    };
    if ok {
        Ok(())
    } else {
        Err(Code::BadRigConfig)
    }
}

/// A co-simulation board (the host build, tests, the fuzzer): it runs
/// every domain this build includes and takes any rig section that
/// decodes ([`check_rig_section`]). It stands in for board `signed_for`.
#[derive(Clone, Copy, Debug)]
pub struct CoSim {
    pub name: &'static str,
    pub signed_for: &'static str,
}

impl Board for CoSim {
    fn name(&self) -> &'static str {
        self.name
    }
    fn signed_for(&self) -> &'static str {
        self.signed_for
    }
    fn runs(&self, kind: DomainKind) -> bool {
        built_for(kind)
    }
    fn check_rig(&self, kind: DomainKind, rig: &[u8]) -> Result<(), Code> {
        check_rig_section(kind, rig)
    }
}

/// Where a board keeps its plan, for the host's flashing and emulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlanRegion {
    pub board: &'static str,
    /// Start address of the PLAN region.
    pub start: u32,
    /// Its length in bytes.
    pub len: u32,
    /// The erase unit of its flash, as the plan store uses it (its
    /// memory.x's `__plan_erase`).
    pub erase: u32,
    /// The key region (start, length), on a board that reads its keys
    /// from one ([`crate::keyring`]).
    pub keys: Option<(u32, u32)>,
}

impl PlanRegion {
    /// The largest plan (signed or not) the region's store holds: one slot.
    pub fn slot_len(&self) -> u32 {
        crate::layout::Layout::split(self.len, self.erase).map_or(0, |l| l.slot_len())
    }
}

// Each board's memory.x is the owner of its PLAN region: build.rs reads them.
include!(concat!(env!("OUT_DIR"), "/plan_regions.rs"));
