//! The key region: the public keys a controller trusts, written once
//! (`gwn emulate --key` loads one; a board may build its keys in instead).
//!
//! | offset | bytes | field |
//! |---|---|---|
//! | 0 | 4 | magic `GWNK` |
//! | 4 | 1 | key count `k`, 1 to [`MAX_KEYS`] |
//! | 5 | 3 | zero |
//! | 8 | 32 k | ed25519 public keys |
//! | 8 + 32 k | 4 | CRC-32 of the bytes before it, little-endian |
//!
//! A blank region (0xFF or 0x00 in its first 8 bytes) holds no keys: the
//! controller runs unsigned plans and says so. A region that is neither
//! blank nor a valid key list is [`Broken`]: the controller then trusts
//! nothing (it fails closed) rather than running unsigned plans.

use gwn_runtime::envelope::PublicKey;
use gwn_runtime::table::crc32;

pub const MAGIC: [u8; 4] = *b"GWNK";
pub const MAX_KEYS: usize = 4;

/// The key list does not decode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Broken;

pub type Keys = heapless::Vec<PublicKey, MAX_KEYS>;

/// The keys in `region`.
pub fn decode(region: &[u8]) -> Result<Keys, Broken> {
    let head = region.get(..8).ok_or(Broken)?;
    if head.iter().all(|b| *b == 0xFF) || head.iter().all(|b| *b == 0) {
        return Ok(Keys::new());
    }
    let k = usize::from(*head.get(4).ok_or(Broken)?);
    if head.get(..4) != Some(&MAGIC) || head.get(5..8) != Some(&[0, 0, 0]) || k == 0 || k > MAX_KEYS
    {
        return Err(Broken);
    }
    let end = 8 + 32 * k;
    let body = region.get(..end).ok_or(Broken)?;
    let stored = region.get(end..end + 4).ok_or(Broken)?;
    if crc32(body).to_le_bytes() != *stored {
        return Err(Broken);
    }
    let mut keys = Keys::new();
    for key in body.get(8..).ok_or(Broken)?.chunks_exact(32) {
        let key: PublicKey = key.try_into().map_err(|_| Broken)?;
        keys.push(key).map_err(|_| Broken)?;
    }
    Ok(keys)
}

/// Writes the key region for `keys` into `out`; its length, or `None` for
/// no keys, more than [`MAX_KEYS`], or too small an `out`.
pub fn encode(keys: &[PublicKey], out: &mut [u8]) -> Option<usize> {
    if keys.is_empty() || keys.len() > MAX_KEYS {
        return None;
    }
    let end = 8 + 32 * keys.len();
    out.get_mut(..4)?.copy_from_slice(&MAGIC);
    out.get_mut(4..8)?
        .copy_from_slice(&[keys.len() as u8, 0, 0, 0]);
    for (chunk, key) in out.get_mut(8..end)?.chunks_exact_mut(32).zip(keys) {
        chunk.copy_from_slice(key);
    }
    let crc = crc32(out.get(..end)?);
    out.get_mut(end..end + 4)?
        .copy_from_slice(&crc.to_le_bytes());
    Some(end + 4)
}
