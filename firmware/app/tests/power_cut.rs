//! The store's promise: a power cut at any write or erase of an update
//! leaves the controller running the old plan or the new one, never none
//! and never a mix; and the new one exactly when the switching record was
//! written whole. Checked at every cut point, whole and torn, from three
//! starting states.
#![allow(
    clippy::unwrap_used,
    clippy::indexing_slicing,
    clippy::expect_used,
    clippy::panic
)]

mod common;

use common::{flashed, id, key, plan, public, sign, CutFlash, Tear, MPS2};
use embedded_storage::nor_flash::NorFlash;
use gwn_firmware::store::ram::RamFlash;
use gwn_firmware::store::{Mapped, Store};
use gwn_firmware::update::{Switched, Update, CHUNK};
use gwn_runtime::Code;

/// Uploads `image` as update `upload`: begin, every chunk, commit.
fn upload<F: NorFlash + Mapped>(
    store: &mut Store<'_, F>,
    image: &[u8],
    upload: u32,
) -> Result<Switched, Code> {
    let mut u = Update::begin(store, upload, image.len() as u32)?;
    for (k, chunk) in image.chunks(CHUNK).enumerate() {
        let next = u.chunk(store, (k * CHUNK) as u32, chunk)?;
        assert_eq!(next as usize, (k * CHUNK + chunk.len()).min(image.len()));
    }
    u.commit(store, &MPS2)
}

/// The id of the plan the controller boots from `memory`.
fn running(memory: &mut [u8], keys: &[[u8; 32]]) -> u32 {
    let mut store = Store::new(RamFlash::new(memory), keys).unwrap();
    let booted = store.boot(&MPS2).expect("a plan boots");
    store.open(booted.slot, &MPS2, None).unwrap().plan.id()
}

#[test]
fn a_power_cut_at_any_write_or_erase_leaves_the_old_plan_or_the_new() {
    let k = key(1);
    let keys = [public(&k)];
    let board = "mps2-an386";
    let old_table = plan("short-tall.gwn");
    let new_table = plan("tray-beam-calibrate.gwn");
    let after_table = plan("cam-dial.gwn");
    let old = sign(&old_table, &k, 10, board);
    let new = sign(&new_table, &k, 1_000, board);
    let after = sign(&after_table, &k, 2_000, board);

    // Three starting states, each running `old`: flashed by a probe (no
    // record), after an update (slot 1 in force), and with the journal's
    // unit full (the switching record erases the other unit first).
    let probe = flashed(&old);
    let mut updated = probe.clone();
    {
        let mut s = Store::new(RamFlash::new(&mut updated), &keys).unwrap();
        upload(&mut s, &sign(&plan("cam-dial.gwn"), &k, 10, board), 1).unwrap();
        assert_eq!(upload(&mut s, &old, 2).unwrap().slot, 0);
        upload(&mut s, &old, 3).unwrap();
        assert_eq!(s.active(), 1);
    }
    let mut full = probe.clone();
    {
        let mut s = Store::new(RamFlash::new(&mut full), &keys).unwrap();
        // 4096 / 32 = 128 records fill the first unit.
        for u in 0..128 {
            upload(&mut s, &old, u).unwrap();
        }
        assert_eq!(s.record().unwrap().counter, 127);
    }
    let mut cases = 0;
    for (name, base) in [("probe", &probe), ("updated", &updated), ("full", &full)] {
        assert_eq!(running(&mut base.clone(), &keys), id(&old_table), "{name}");
        let mut m = base.clone();
        let mut clean = Store::new(CutFlash::new(&mut m, usize::MAX, Tear::None), &keys).unwrap();
        upload(&mut clean, &new, 77).unwrap();
        let n = clean.flash.ops;
        for budget in 0..=n {
            let seed = budget as u64 + 1;
            for torn in [Tear::None, Tear::Half, Tear::Bits(seed)] {
                let mut m = base.clone();
                {
                    let f = CutFlash::new(&mut m, budget, torn);
                    let mut s = Store::new(f, &keys).unwrap();
                    let r = upload(&mut s, &new, 77);
                    assert_eq!(r.is_ok(), budget >= n, "{name}: cut after {budget} of {n}");
                }
                let now = running(&mut m, &keys);
                let want = if budget >= n { &new_table } else { &old_table };
                assert_eq!(
                    now,
                    id(want),
                    "{name}: cut after {budget} of {n} ({torn:?})"
                );
                // Nothing is wedged: the next update goes through.
                let mut s = Store::new(RamFlash::new(&mut m), &keys).unwrap();
                upload(&mut s, &after, 78).unwrap();
                assert_eq!(running(&mut m, &keys), id(&after_table));
                cases += 1;
            }
        }
        println!(
            "{name}: {n} writes and erases in the update, {} cut points",
            3 * (n + 1)
        );
    }
    println!("{cases} cut points in all");
    assert!(cases > 100, "{cases}");
}

#[test]
fn a_slot_refused_at_boot_falls_back_and_says_so() {
    let k = key(2);
    let keys = [public(&k)];
    let old = sign(&plan("short-tall.gwn"), &k, 1, "mps2-an386");
    let new = sign(&plan("cam-dial.gwn"), &k, 2, "mps2-an386");
    let mut m = flashed(&old);
    let slot = {
        let mut s = Store::new(RamFlash::new(&mut m), &keys).unwrap();
        upload(&mut s, &new, 1).unwrap().slot
    };
    // The new slot's table loses a bit (its flash wore out, say).
    let (at, _) = Store::new(RamFlash::new(&mut m), &keys)
        .unwrap()
        .layout
        .slots[usize::from(slot)];
    m[at as usize + 60] ^= 0x10;
    let mut s = Store::new(RamFlash::new(&mut m), &keys).unwrap();
    let booted = s.boot(&MPS2).unwrap();
    assert_eq!(booted.slot, 1 - slot);
    assert_eq!(booted.fell_back, Some(Code::BadSignature));
    // The journal remembers, and the next boot goes straight there.
    let again = s.boot(&MPS2).unwrap();
    assert_eq!(
        (again.slot, again.fell_back),
        (1 - slot, Some(Code::BadSignature))
    );
    assert_eq!(running(&mut m, &keys), id(&plan("short-tall.gwn")));
}

#[test]
fn updates_refuse_bad_chunks_and_bad_plans_and_leave_the_old_plan() {
    let k = key(3);
    let stranger = key(4);
    let keys = [public(&k)];
    let board = "mps2-an386";
    let table = plan("tray-beam-calibrate.gwn");
    let old = sign(&plan("short-tall.gwn"), &k, 50, board);
    let good = sign(&table, &k, 60, board);
    let mut m = flashed(&old);
    let old_id = id(&plan("short-tall.gwn"));
    let mut s = Store::new(RamFlash::new(&mut m), &keys).unwrap();
    let slot_len = s.layout.slot_len();
    // A size beyond the slot, or none.
    assert_eq!(
        Update::begin(&mut s, 1, slot_len + 1).unwrap_err(),
        Code::Oversize
    );
    assert_eq!(Update::begin(&mut s, 1, 0).unwrap_err(), Code::Oversize);
    // A chunk past the size begun, and one that breaks the write granule.
    let mut u = Update::begin(&mut s, 2, good.len() as u32).unwrap();
    assert_eq!(u.chunk(&mut s, 0, &good[..CHUNK]).unwrap(), CHUNK as u32);
    // A repeat is passed over; a chunk after a lost one says where to resume.
    assert_eq!(u.chunk(&mut s, 0, &good[..CHUNK]).unwrap(), CHUNK as u32);
    assert_eq!(
        u.chunk(&mut s, 2 * CHUNK as u32, &good[..CHUNK]).unwrap(),
        CHUNK as u32
    );
    assert_eq!(
        u.chunk(&mut s, CHUNK as u32, &good[..3]).unwrap_err(),
        Code::BadChunk
    );
    assert_eq!(
        u.chunk(&mut s, good.len() as u32 - 4, &good[..8])
            .unwrap_err(),
        Code::BadChunk
    );
    // A commit without every chunk.
    assert_eq!(u.commit(&mut s, &MPS2).unwrap_err(), Code::Incomplete);
    // Whole uploads the controller refuses, each with its code.
    let mut forged = sign(&table, &stranger, 70, board);
    forged[8..16].copy_from_slice(&public(&k)[..8]);
    let mut truncated_claim = good.clone();
    truncated_claim[36..40].copy_from_slice(&u32::MAX.to_le_bytes());
    let cases: Vec<(Vec<u8>, Code)> = vec![
        (table.clone(), Code::Unsigned),
        (sign(&table, &stranger, 70, board), Code::UnknownKey),
        (forged, Code::BadSignature),
        (sign(&table, &k, 70, "stm32f407"), Code::WrongBoard),
        (sign(&table, &k, 49, board), Code::Rollback),
        (good[..good.len() - 1].to_vec(), Code::BadEnvelope),
        (truncated_claim, Code::BadEnvelope),
        ([good.clone(), vec![0; 8]].concat(), Code::TrailingBytes),
    ];
    for (n, (image, code)) in cases.iter().enumerate() {
        assert_eq!(
            upload(&mut s, image, 10 + n as u32).unwrap_err(),
            *code,
            "case {n}"
        );
        assert_eq!(s.boot(&MPS2).unwrap().slot, 0);
    }
    assert_eq!(running(&mut m, &keys), old_id);
    // And the good one goes through.
    let mut s = Store::new(RamFlash::new(&mut m), &keys).unwrap();
    upload(&mut s, &good, 99).unwrap();
    assert_eq!(running(&mut m, &keys), id(&table));
}

#[test]
fn a_byte_changed_anywhere_in_an_envelope_is_refused() {
    let k = key(5);
    let keys = [public(&k)];
    let good = sign(&plan("cam-dial.gwn"), &k, 1, "mps2-an386");
    let trust = gwn_runtime::envelope::Trust {
        keys: &keys,
        board: "mps2-an386",
        running: None,
    };
    assert!(gwn_runtime::envelope::open(&good, &trust).is_ok());
    let mut region = vec![0xFF; good.len() + 64];
    for i in 0..good.len() {
        for bit in [0x01, 0x80] {
            region[..good.len()].copy_from_slice(&good);
            region[i] ^= bit;
            let r = gwn_runtime::envelope::open(&region, &trust);
            assert!(r.is_err(), "byte {i} bit {bit:#x} accepted");
        }
    }
}
