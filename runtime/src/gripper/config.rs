//! The rig section of a squeeze plan: the gripper calibration the plan
//! was made for, the wrist's range, and how the part is held at each goal.
//!
//! Layout (little-endian): `b"GRP1"`, `counts_per_mm: f32`,
//! `wrist_min_deg: f32`, `wrist_max_deg: f32`, `goals: u16`, then per goal
//! `grasp: f32`: the jaws' angle in the part's frame (radians, `[0, π)`),
//! which says how the part lies between the jaws.

pub const MAGIC: [u8; 4] = crate::table::GRIPPER_MAGIC;
/// Bytes before the grasps.
pub const HEAD_BYTES: usize = 4 + 4 * 3 + 2;

/// A squeeze plan's gripper section, borrowed from the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GripperConfig<'a> {
    /// Encoder counts per millimetre of finger separation.
    pub counts_per_mm: f32,
    /// The squeeze angles the plan uses lie from `wrist_min_deg` to
    /// `wrist_max_deg` (of the gripper's frame, `0 <= min <= max <= 180`):
    /// the wrist must reach them.
    pub wrist_min_deg: f32,
    pub wrist_max_deg: f32,
    grasps: &'a [u8],
}

fn f32_at(b: &[u8], at: usize) -> Option<f32> {
    let w: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
    Some(f32::from_le_bytes(w))
}

impl<'a> GripperConfig<'a> {
    /// Reads a section back; `None` unless it is well formed: a positive
    /// calibration, a wrist range inside `[0, 180]`, finite grasps in
    /// `[0, π)`, and nothing after them.
    pub fn decode(bytes: &'a [u8]) -> Option<GripperConfig<'a>> {
        if bytes.get(..4)? != MAGIC {
            return None;
        }
        let counts_per_mm = f32_at(bytes, 4)?;
        let wrist_min_deg = f32_at(bytes, 8)?;
        let wrist_max_deg = f32_at(bytes, 12)?;
        let goals = u16::from_le_bytes(bytes.get(16..18)?.try_into().ok()?);
        let grasps = bytes.get(HEAD_BYTES..)?;
        let ok = counts_per_mm.is_finite()
            && counts_per_mm > 0.0
            && (0.0..180.0).contains(&wrist_min_deg)
            && wrist_min_deg <= wrist_max_deg
            && wrist_max_deg <= 180.0
            && grasps.len() == 4 * usize::from(goals);
        let c = GripperConfig {
            counts_per_mm,
            wrist_min_deg,
            wrist_max_deg,
            grasps,
        };
        let grasps_ok = (0..goals).all(|g| {
            c.grasp(g)
                .is_some_and(|a| (0.0..core::f32::consts::PI).contains(&a))
        });
        (ok && grasps_ok).then_some(c)
    }

    pub fn goals(&self) -> u16 {
        (self.grasps.len() / 4) as u16
    }

    /// How the part is held at goal `g`: the jaws' angle in its frame.
    pub fn grasp(&self, g: u16) -> Option<f32> {
        f32_at(self.grasps, 4 * usize::from(g))
    }

    /// Whether the wrist can turn to `radians`.
    pub fn reaches(&self, radians: f32) -> bool {
        let deg = radians * (180.0 / core::f32::consts::PI);
        deg >= self.wrist_min_deg && deg <= self.wrist_max_deg
    }
}

/// Writes a section into `out`, returning its length; `None` if `out` is
/// too small or there are more than 65,535 grasps.
pub fn write(
    counts_per_mm: f32,
    wrist_deg: (f32, f32),
    grasps: &[f32],
    out: &mut [u8],
) -> Option<usize> {
    let goals = u16::try_from(grasps.len()).ok()?;
    let len = HEAD_BYTES + 4 * grasps.len();
    let o = out.get_mut(..len)?;
    let (head, tail) = o.split_at_mut(HEAD_BYTES);
    let words = [counts_per_mm, wrist_deg.0, wrist_deg.1];
    head.get_mut(..4)?.copy_from_slice(&MAGIC);
    for (k, w) in words.iter().enumerate() {
        head.get_mut(4 + 4 * k..8 + 4 * k)?
            .copy_from_slice(&w.to_le_bytes());
    }
    head.get_mut(16..18)?.copy_from_slice(&goals.to_le_bytes());
    for (chunk, g) in tail.chunks_exact_mut(4).zip(grasps) {
        chunk.copy_from_slice(&g.to_le_bytes());
    }
    Some(len)
}
