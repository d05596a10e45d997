//! The `promise` section of a version-2 table: what a stochastic plan
//! claims, and the probability behind each of its hopeful leaves.
//!
//! | bytes | field |
//! |-------|-------|
//! | 0     | objective code: 0 worst, 1 expected, 2 within, 3 chance |
//! | 1..4  | reserved, zero |
//! | 4..8  | `u32` steps: K of `within:K`, else 0 |
//! | 8..16 | `f64` at least: P of `chance:P`, else 0 |
//! | 16..24| `f64` success probability |
//! | 24..32| `f64` expected steps |
//! | 32..  | one `f64` per hopeful leaf: the probability that its goal holds once it is reached |
//!
//! Little-endian. A field an objective does not use must be zero, like the
//! reserved bytes, so that one promise has one encoding.

use super::WriteError;

/// Bytes of the promise before its leaves.
pub const PROMISE_BYTES: usize = 32;
/// Bytes of one leaf's probability.
pub const LEAF_BYTES: usize = 8;
/// Most leaves a promise may list: a leaf index is a node's `u16` link, and
/// 0xFFFF is the give-up node's.
pub const MAX_LEAVES: u32 = 0xFFFE;

/// What the planner optimised (the paper's §7 objectives).
/// Exhaustive on purpose: the workspace matches it without `_` arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// The worst case over nature's choices (the classic game).
    Worst,
    /// The expected number of steps.
    Expected,
    /// The probability of reaching the goal within `steps` steps.
    Within { steps: u32 },
    /// The fewest expected steps among plans that succeed with probability
    /// at least `at_least`.
    Chance { at_least: f64 },
}

impl Objective {
    pub fn code(self) -> u8 {
        match self {
            Objective::Worst => 0,
            Objective::Expected => 1,
            Objective::Within { .. } => 2,
            Objective::Chance { .. } => 3,
        }
    }
}

/// The plan's claim as a whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Promise {
    pub objective: Objective,
    /// Probability that a run ends with its goal holding.
    pub success: f64,
    /// Expected number of steps of a run.
    pub expected_steps: f64,
}

// The checks and conversions below work on an `f64`'s bits: a Cortex-M4F
// has no double-precision unit, and soft-float comparisons and products
// would cost the controller about 4 KiB of flash. For non-negative
// doubles the bits order as the numbers do.
const NEG_ZERO: u64 = 0x8000_0000_0000_0000;
const ONE: u64 = 0x3FF0_0000_0000_0000;
const INFINITY: u64 = 0x7FF0_0000_0000_0000;

/// Whether `p` is a probability: in `[0, 1]` (NaN is not).
fn probability(p: f64) -> bool {
    let b = p.to_bits();
    b <= ONE || b == NEG_ZERO
}

/// Whether `x` is finite and not negative.
fn non_negative(x: f64) -> bool {
    let b = x.to_bits();
    b < INFINITY || b == NEG_ZERO
}

/// `p × scale` rounded to the nearest integer, for `p` in `[0, 1]` (0
/// for anything else), in integer arithmetic: a probability printed as
/// ten-thousandths (`scale` 10,000) or sent as parts per million.
pub fn scaled(p: f64, scale: u32) -> u32 {
    if !probability(p) {
        return 0;
    }
    let b = p.to_bits();
    let exp = (b >> 52) & 0x7FF;
    if exp == 0 {
        // Zero, and subnormals far below any scale's resolution.
        return 0;
    }
    // p = mant × 2^-shift exactly, mant < 2^53, shift >= 52 (p <= 1):
    // round half up on the exact product, in u128.
    let mant = u128::from((b & ((1 << 52) - 1)) | (1 << 52));
    let shift = 1075u64.saturating_sub(exp);
    if shift >= 120 {
        return 0;
    }
    let product = mant * u128::from(scale) + (1u128 << (shift - 1));
    u32::try_from(product >> shift).unwrap_or(u32::MAX)
}

fn f64_at(bytes: &[u8], at: usize) -> Option<f64> {
    let b: [u8; 8] = bytes.get(at..at.checked_add(8)?)?.try_into().ok()?;
    Some(f64::from_le_bytes(b))
}

impl Promise {
    /// Bytes of a promise section with `leaves` leaves.
    pub fn encoded_len(leaves: usize) -> usize {
        PROMISE_BYTES.saturating_add(leaves.saturating_mul(LEAF_BYTES))
    }

    /// Whether the loader would take this promise (with these leaves).
    pub fn is_valid(&self, leaves: &[f64]) -> bool {
        let objective = match self.objective {
            Objective::Worst | Objective::Expected | Objective::Within { .. } => true,
            Objective::Chance { at_least } => probability(at_least),
        };
        objective
            && probability(self.success)
            && non_negative(self.expected_steps)
            && leaves.len() <= MAX_LEAVES as usize
            && leaves.iter().all(|p| probability(*p))
    }

    /// Writes the section into `out`, returning its length. Refuses a
    /// promise the loader would refuse ([`WriteError::BadPromise`]).
    pub fn encode_into(&self, leaves: &[f64], out: &mut [u8]) -> Result<usize, WriteError> {
        if !self.is_valid(leaves) {
            return Err(WriteError::BadPromise);
        }
        let len = Promise::encoded_len(leaves.len());
        let out = out.get_mut(..len).ok_or(WriteError::BufferTooSmall)?;
        let (steps, at_least) = match self.objective {
            Objective::Worst | Objective::Expected => (0, 0.0),
            Objective::Within { steps } => (steps, 0.0),
            Objective::Chance { at_least } => (0, at_least),
        };
        let bytes = [self.objective.code(), 0, 0, 0]
            .into_iter()
            .chain(steps.to_le_bytes())
            .chain(f64::to_le_bytes(at_least))
            .chain(self.success.to_le_bytes())
            .chain(self.expected_steps.to_le_bytes())
            .chain(leaves.iter().flat_map(|p| p.to_le_bytes()));
        for (o, b) in out.iter_mut().zip(bytes) {
            *o = b;
        }
        Ok(len)
    }

    /// The promise of a section, and its number of leaves; `None` for a
    /// section the loader refuses (every rule of the module doc).
    pub fn decode(section: &[u8]) -> Option<(Promise, u32)> {
        let rest = section.len().checked_sub(PROMISE_BYTES)?;
        if rest % LEAF_BYTES != 0 {
            return None;
        }
        let leaves = u32::try_from(rest / LEAF_BYTES).ok()?;
        let head: [u8; PROMISE_BYTES] = section.get(..PROMISE_BYTES)?.try_into().ok()?;
        let [code, r1, r2, r3, s0, s1, s2, s3, ..] = head;
        let steps = u32::from_le_bytes([s0, s1, s2, s3]);
        let at_least = f64_at(&head, 8)?;
        // Bit-level zero: -0.0 is not the encoding of "unused".
        let unused_p = at_least.to_bits() == 0;
        let objective = match (code, steps, unused_p) {
            (0, 0, true) => Objective::Worst,
            (1, 0, true) => Objective::Expected,
            (2, steps, true) => Objective::Within { steps },
            (3, 0, _) => Objective::Chance { at_least },
            _ => return None,
        };
        if [r1, r2, r3] != [0; 3] {
            return None;
        }
        let promise = Promise {
            objective,
            success: f64_at(&head, 16)?,
            expected_steps: f64_at(&head, 24)?,
        };
        let leaves_ok = (0..leaves).all(|i| leaf(section, i).is_some_and(probability));
        (leaves <= MAX_LEAVES && leaves_ok && promise.is_valid(&[])).then_some((promise, leaves))
    }
}

/// Leaf `i`'s probability as stored (unchecked; the loader checked it).
pub fn leaf(section: &[u8], i: u32) -> Option<f64> {
    let at = (i as usize)
        .checked_mul(LEAF_BYTES)?
        .checked_add(PROMISE_BYTES)?;
    f64_at(section, at)
}
