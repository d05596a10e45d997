//! Checks the envelope at PLAN (layout: gwn_runtime::envelope) as many
//! times as the word at BENCH says, against the key at KEYS (after its
//! 8-byte keyring header), with the verifier its feature names; prints how
//! many checked out and exits through semihosting.
#![no_std]
#![no_main]
#![allow(unsafe_code)]

use core::hint::black_box;
use cortex_m_rt::entry;

extern "C" {
    static __plan_start: u8;
    static __bench_config: u32;
    static __keys_start: u8;
}

fn exit(status: u32) -> ! {
    let block = [0x20026u32, status];
    // SAFETY: semihosting SYS_EXIT_EXTENDED, as the board's firmware does.
    unsafe { cortex_m_semihosting::syscall(0x20, &block) };
    loop {}
}

#[cfg(feature = "compact")]
fn verify(pk: &[u8; 32], msg: &[u8], sig: &[u8; 64]) -> bool {
    let Ok(pk) = ed25519_compact::PublicKey::from_slice(pk) else {
        return false;
    };
    let Ok(sig) = ed25519_compact::Signature::from_slice(sig) else {
        return false;
    };
    pk.verify(msg, &sig).is_ok()
}

#[cfg(feature = "dalek")]
fn verify(pk: &[u8; 32], msg: &[u8], sig: &[u8; 64]) -> bool {
    let Ok(pk) = ed25519_dalek::VerifyingKey::from_bytes(pk) else {
        return false;
    };
    pk.verify_strict(msg, &ed25519_dalek::Signature::from_bytes(sig))
        .is_ok()
}

#[cfg(feature = "salty")]
fn verify(pk: &[u8; 32], msg: &[u8], sig: &[u8; 64]) -> bool {
    let Ok(pk) = salty::PublicKey::try_from(pk) else {
        return false;
    };
    pk.verify(msg, &salty::Signature::from(sig)).is_ok()
}

#[entry]
fn main() -> ! {
    // SAFETY: QEMU's loader put the envelope, run count and key region
    // there before the core started; nothing writes them.
    let (plan, runs, key) = unsafe {
        let plan = core::slice::from_raw_parts(core::ptr::addr_of!(__plan_start), 64 * 1024);
        let runs = core::ptr::read_volatile(core::ptr::addr_of!(__bench_config));
        let keys = core::slice::from_raw_parts(core::ptr::addr_of!(__keys_start), 40);
        (plan, runs, keys)
    };
    let n = u32::from_le_bytes([plan[36], plan[37], plan[38], plan[39]]) as usize;
    let signed = &plan[..40 + n];
    let sig: &[u8; 64] = plan[40 + n..104 + n].try_into().unwrap_or(&[0; 64]);
    let pk: &[u8; 32] = key[8..40].try_into().unwrap_or(&[0; 32]);
    let mut ok = 0u32;
    for _ in 0..runs {
        if verify(black_box(pk), black_box(signed), black_box(sig)) {
            ok += 1;
        }
    }
    cortex_m_semihosting::hprintln!("verified {} of {} bytes", ok, signed.len() + 64);
    exit(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(255)
}
