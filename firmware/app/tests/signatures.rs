//! The controller's verifier (salty, in `gwn_runtime::envelope`) against
//! the host's (ed25519-dalek's strict verification), on envelopes signed
//! by the host and then changed: they must agree on every one.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use common::{key, plan, public, sign};
use ed25519_dalek::{Signature, VerifyingKey};
use gwn_runtime::envelope::{Envelope, HEADER_BYTES, SIGNATURE_BYTES};

/// What the host's verifier says of an envelope under `key`.
fn dalek(bytes: &[u8], key: &[u8; 32]) -> bool {
    let n = bytes.len() - SIGNATURE_BYTES;
    let sig = Signature::from_bytes(bytes[n..].try_into().unwrap());
    VerifyingKey::from_bytes(key)
        .unwrap()
        .verify_strict(&bytes[..n], &sig)
        .is_ok()
}

fn ours(bytes: &[u8], key: &[u8; 32]) -> bool {
    Envelope::parse(bytes).is_ok_and(|e| e.len() == bytes.len() && e.verify(key))
}

#[test]
fn both_verifiers_agree_on_changed_envelopes() {
    let table = plan("tray-beam-calibrate.gwn");
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut rand = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let (mut accepted, mut refused) = (0, 0);
    for k in 0..40u8 {
        let signer = key(k + 10);
        let pk = public(&signer);
        let good = sign(
            &table[..table.len() - (k as usize % 7)],
            &signer,
            u32::from(k),
            "mps2-an386",
        );
        assert!(ours(&good, &pk) && dalek(&good, &pk), "key {k}");
        accepted += 1;
        for _ in 0..25 {
            let mut bad = good.clone();
            let i = rand() as usize % bad.len();
            bad[i] ^= 1 << (rand() % 8);
            // The length field changes what parses: compare where both read.
            if Envelope::parse(&bad).is_ok_and(|e| e.len() == bad.len()) {
                assert_eq!(ours(&bad, &pk), dalek(&bad, &pk), "key {k} byte {i}");
            }
            assert!(
                !ours(&bad, &pk),
                "key {k}: byte {i} changed, still accepted"
            );
            refused += 1;
        }
        // Another key's check of a good envelope.
        assert!(!ours(&good, &public(&key(k + 100))));
    }
    assert_eq!((accepted, refused), (40, 1000));
}

/// s + L is the same signature for a lax verifier; RFC 8032 refuses it.
#[test]
fn a_second_encoding_of_the_signature_is_refused() {
    const ORDER: [u8; 32] = [
        0xed, 0xd3, 0xf5, 0x5c, 0x1a, 0x63, 0x12, 0x58, 0xd6, 0x9c, 0xf7, 0xa2, 0xde, 0xf9, 0xde,
        0x14, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x10,
    ];
    let signer = key(7);
    let pk = public(&signer);
    let good = sign(&plan("cam-dial.gwn"), &signer, 1, "mps2-an386");
    let s_at = good.len() - 32;
    let mut bad = good.clone();
    let mut carry = 0u16;
    for i in 0..32 {
        let v = u16::from(bad[s_at + i]) + u16::from(ORDER[i]) + carry;
        bad[s_at + i] = v as u8;
        carry = v >> 8;
    }
    // s < 2^253 and L < 2^253, so s + L fits 32 bytes.
    assert_eq!(carry, 0);
    assert!(ours(&good, &pk));
    assert!(!dalek(&bad, &pk));
    assert!(!ours(&bad, &pk));
    assert!(good.len() > HEADER_BYTES + SIGNATURE_BYTES);
}
