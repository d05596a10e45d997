//! The `identity` section of a version-3 table: the parts a plan tells
//! apart and, per goal, the part it holds and what it calibrated (the
//! paper's §8).
//!
//! | bytes | field |
//! |-------|-------|
//! | 0     | number of parts `P`, 1 to [`MAX_PARTS`] |
//! | 1..4  | reserved, zero |
//! | 4..   | `P` names, [`NAME_BYTES`] each: UTF-8, not empty, zero-padded |
//! | then  | one [`GOAL_BYTES`] record per goal of the header |
//!
//! A goal record: `u8` part (below `P`, or [`NO_PART`]: the goal does not
//! say), `u8` calibration kind (0 none, 1 beam, 2 encoder offset), `u16`
//! beam index (kind 1; else 0), `f32` low and `f32` high (mm; both zero
//! for kind 0, else finite with low <= high, and a beam's not negative).
//! Little-endian; a field a kind does not use is zero, so one identity has
//! one encoding.

use super::WriteError;

/// Bytes of one part's name.
pub const NAME_BYTES: usize = 32;
/// Bytes of one goal record.
pub const GOAL_BYTES: usize = 12;
/// Bytes before the names.
pub const IDENTITY_HEAD: usize = 4;
/// The part byte of a goal that names no part.
pub const NO_PART: u8 = 0xFF;
/// Most parts a table may name.
pub const MAX_PARTS: usize = 64;

/// What a plan's end tells the controller it has calibrated.
/// Exhaustive on purpose: the workspace matches it without `_` arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Calibration {
    /// Beam `beam` lies between `lo_mm` and `hi_mm` from its wall.
    Beam { beam: u16, lo_mm: f32, hi_mm: f32 },
    /// The encoder's zero offset lies between `lo_mm` and `hi_mm`.
    Offset { lo_mm: f32, hi_mm: f32 },
}

/// What holds once a run ends at a goal, beyond the goal itself.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GoalInfo {
    /// The part present (an index into the table's part names).
    pub part: Option<u8>,
    pub calibration: Option<Calibration>,
}

impl GoalInfo {
    fn encode(&self) -> [u8; GOAL_BYTES] {
        let (kind, beam, lo, hi) = match self.calibration {
            None => (0u8, 0u16, 0f32, 0f32),
            Some(Calibration::Beam { beam, lo_mm, hi_mm }) => (1, beam, lo_mm, hi_mm),
            Some(Calibration::Offset { lo_mm, hi_mm }) => (2, 0, lo_mm, hi_mm),
        };
        let (b, l, h) = (beam.to_le_bytes(), lo.to_le_bytes(), hi.to_le_bytes());
        [
            self.part.unwrap_or(NO_PART),
            kind,
            b[0],
            b[1],
            l[0],
            l[1],
            l[2],
            l[3],
            h[0],
            h[1],
            h[2],
            h[3],
        ]
    }

    fn decode(b: [u8; GOAL_BYTES], parts: u8) -> Option<GoalInfo> {
        let [part, kind, b0, b1, l0, l1, l2, l3, h0, h1, h2, h3] = b;
        let beam = u16::from_le_bytes([b0, b1]);
        let lo = f32::from_le_bytes([l0, l1, l2, l3]);
        let hi = f32::from_le_bytes([h0, h1, h2, h3]);
        let part = match part {
            NO_PART => None,
            p if p < parts => Some(p),
            _ => return None,
        };
        let range = lo.is_finite() && hi.is_finite() && lo <= hi;
        let calibration = match kind {
            0 if beam == 0 && lo.to_bits() == 0 && hi.to_bits() == 0 => None,
            1 if range && lo >= 0.0 => Some(Calibration::Beam {
                beam,
                lo_mm: lo,
                hi_mm: hi,
            }),
            2 if range && beam == 0 => Some(Calibration::Offset {
                lo_mm: lo,
                hi_mm: hi,
            }),
            _ => return None,
        };
        Some(GoalInfo { part, calibration })
    }
}

/// Bytes of a section naming `parts` parts for `goals` goals.
pub fn encoded_len(parts: usize, goals: usize) -> usize {
    IDENTITY_HEAD
        .saturating_add(parts.saturating_mul(NAME_BYTES))
        .saturating_add(goals.saturating_mul(GOAL_BYTES))
}

/// Writes the section into `out`, returning its length; refuses what the
/// loader would refuse ([`WriteError::BadIdentity`]).
pub fn encode_into(
    names: &[&str],
    goals: &[GoalInfo],
    out: &mut [u8],
) -> Result<usize, WriteError> {
    let len = encoded_len(names.len(), goals.len());
    let out = out.get_mut(..len).ok_or(WriteError::BufferTooSmall)?;
    let parts = u8::try_from(names.len()).map_err(|_| WriteError::BadIdentity)?;
    if names.is_empty() || names.len() > MAX_PARTS {
        return Err(WriteError::BadIdentity);
    }
    out.fill(0);
    let (head, rest) = out
        .split_at_mut_checked(IDENTITY_HEAD)
        .ok_or(WriteError::BufferTooSmall)?;
    if let Some(h) = head.first_mut() {
        *h = parts;
    }
    let (name_bytes, goal_bytes) = rest
        .split_at_mut_checked(names.len() * NAME_BYTES)
        .ok_or(WriteError::BufferTooSmall)?;
    for (name, field) in names.iter().zip(name_bytes.chunks_exact_mut(NAME_BYTES)) {
        let b = name.as_bytes();
        let slot = field.get_mut(..b.len()).ok_or(WriteError::BadIdentity)?;
        if b.is_empty() || b.contains(&0) {
            return Err(WriteError::BadIdentity);
        }
        slot.copy_from_slice(b);
    }
    for (g, field) in goals.iter().zip(goal_bytes.chunks_exact_mut(GOAL_BYTES)) {
        let rec = g.encode();
        if GoalInfo::decode(rec, parts) != Some(*g) {
            return Err(WriteError::BadIdentity);
        }
        field.copy_from_slice(&rec);
    }
    Ok(len)
}

/// The number of parts of a section with `goals` goals; `None` for a
/// section the loader refuses (every rule of the module doc).
pub fn check(section: &[u8], goals: u32) -> Option<u8> {
    let [parts, r1, r2, r3] = *section.get(..IDENTITY_HEAD)?.first_chunk::<4>()?;
    if parts == 0 || usize::from(parts) > MAX_PARTS || [r1, r2, r3] != [0; 3] {
        return None;
    }
    if section.len() != encoded_len(usize::from(parts), goals as usize) {
        return None;
    }
    let names_ok = (0..parts).all(|k| name(section, k).is_some());
    let goals_ok = (0..goals).all(|g| goal(section, parts, g).is_some());
    (names_ok && goals_ok).then_some(parts)
}

/// Part `k`'s name, if the section holds a valid one.
pub fn name(section: &[u8], k: u8) -> Option<&str> {
    let at = IDENTITY_HEAD + usize::from(k) * NAME_BYTES;
    let field = section.get(at..at + NAME_BYTES)?;
    let len = field.iter().position(|b| *b == 0).unwrap_or(NAME_BYTES);
    let (text, pad) = field.split_at(len);
    if len == 0 || pad.iter().any(|b| *b != 0) {
        return None;
    }
    core::str::from_utf8(text).ok()
}

/// Goal `g`'s record, decoded.
pub fn goal(section: &[u8], parts: u8, g: u32) -> Option<GoalInfo> {
    let at = (g as usize)
        .checked_mul(GOAL_BYTES)?
        .checked_add(IDENTITY_HEAD + usize::from(parts) * NAME_BYTES)?;
    let rec: [u8; GOAL_BYTES] = section
        .get(at..at.checked_add(GOAL_BYTES)?)?
        .try_into()
        .ok()?;
    GoalInfo::decode(rec, parts)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn a_section_round_trips_and_every_corrupted_field_is_refused() {
        let goals = [
            GoalInfo {
                part: Some(1),
                calibration: None,
            },
            GoalInfo {
                part: Some(0),
                calibration: Some(Calibration::Beam {
                    beam: 2,
                    lo_mm: 18.0,
                    hi_mm: 22.5,
                }),
            },
            GoalInfo {
                part: None,
                calibration: Some(Calibration::Offset {
                    lo_mm: -2.0,
                    hi_mm: -0.5,
                }),
            },
        ];
        let mut buf = [0u8; 256];
        let n = encode_into(&["J", "L-mirror"], &goals, &mut buf).unwrap();
        let s = &buf[..n];
        assert_eq!(n, encoded_len(2, 3));
        assert_eq!(check(s, 3), Some(2));
        assert_eq!(name(s, 1), Some("L-mirror"));
        for (g, want) in goals.iter().enumerate() {
            assert_eq!(goal(s, 2, g as u32), Some(*want));
        }
        // Wrong goal count, a part out of range, a bad kind, a reversed range.
        assert_eq!(check(s, 2), None);
        let first = IDENTITY_HEAD + 2 * NAME_BYTES;
        for (at, byte) in [(first, 2u8), (first + 1, 3), (1, 1), (IDENTITY_HEAD, 0)] {
            let mut bad = s.to_vec();
            bad[at] = byte;
            assert_eq!(check(&bad, 3), None, "byte {at} = {byte}");
        }
        let reversed = GoalInfo {
            part: None,
            calibration: Some(Calibration::Offset {
                lo_mm: 1.0,
                hi_mm: 0.0,
            }),
        };
        assert_eq!(
            encode_into(&["J"], &[reversed], &mut buf),
            Err(WriteError::BadIdentity)
        );
        assert_eq!(
            encode_into(&[], &[], &mut buf),
            Err(WriteError::BadIdentity)
        );
        let long = "x".repeat(NAME_BYTES + 1);
        assert_eq!(
            encode_into(&[long.as_str()], &[], &mut buf),
            Err(WriteError::BadIdentity)
        );
    }
}
