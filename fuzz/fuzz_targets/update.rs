//! The controller's side of the update protocol, whole: `serve` on a
//! store holding a plan, fed the input as the host's frames (pieces
//! between 0xFF bytes, each the postcard bytes of a `Frame<Down>`, given
//! their CRC and COBS here so that the fuzzer reaches the update logic;
//! a piece that does not decode goes on the wire raw, as noise). The
//! first byte chooses a controller with a key or without. The promise
//! checked: nothing panics, serve ends (its clock runs on when it idles),
//! and the store still boots a plan afterwards, the first one or one that
//! was committed.
#![no_main]

use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{ErrorType, Read, Write};
use gwn_firmware::board::CoSim;
use gwn_firmware::link::{Clock, Link};
use gwn_firmware::protocol::{encode, Down, Frame, MAX_FRAME};
use gwn_firmware::store::ram::RamFlash;
use gwn_firmware::store::Store;
use gwn_firmware::Timeouts;
use libfuzzer_sys::fuzz_target;

const PLAN: &[u8] = include_bytes!("../../plans/cam-dial.gwn");

struct Host {
    wire: Vec<u8>,
    at: usize,
}

#[derive(Debug)]
struct Never;

impl embedded_hal_nb::serial::Error for Never {
    fn kind(&self) -> embedded_hal_nb::serial::ErrorKind {
        embedded_hal_nb::serial::ErrorKind::Other
    }
}

impl ErrorType for Host {
    type Error = Never;
}

impl Read<u8> for Host {
    fn read(&mut self) -> nb::Result<u8, Never> {
        let b = self
            .wire
            .get(self.at)
            .copied()
            .ok_or(nb::Error::WouldBlock)?;
        self.at += 1;
        Ok(b)
    }
}

impl Write<u8> for Host {
    fn write(&mut self, _: u8) -> nb::Result<(), Never> {
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Never> {
        Ok(())
    }
}

/// A clock that jumps while the controller waits: every wait times out.
struct Jumps(u32);

impl Clock for Jumps {
    fn now_ms(&self) -> u32 {
        self.0
    }
    fn idle(&mut self) {
        self.0 = self.0.wrapping_add(250);
    }
}

const ANY: CoSim = CoSim {
    name: "fuzz",
    signed_for: "mps2-an386",
};

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut wire = Vec::new();
    for piece in rest.split(|b| *b == 0xFF) {
        let mut out = [0u8; MAX_FRAME];
        match postcard::from_bytes::<Frame<Down>>(piece) {
            Ok(f) => match encode(&f, &mut out) {
                Ok(bytes) => wire.extend_from_slice(bytes),
                Err(_) => {}
            },
            Err(_) => {
                wire.extend_from_slice(piece);
                wire.push(0);
            }
        }
    }
    let keys: &[[u8; 32]] = if mode & 1 == 1 { &[[9u8; 32]] } else { &[] };
    let mut region = vec![0xFFu8; 64 * 1024];
    region[..PLAN.len()].copy_from_slice(PLAN);
    {
        let mut store = Store::new(RamFlash::new(&mut region), keys).expect("a store");
        let mut link = Link::new(Host { wire, at: 0 }, Jumps(0));
        let t = Timeouts {
            reply_ms: 1_000,
            idle_ms: 1_000,
        };
        gwn_firmware::serve(&mut store, &ANY, &mut link, &t);
    }
    let mut store = Store::new(RamFlash::new(&mut region), &[]).expect("a store");
    let booted = store.boot(&ANY);
    if mode & 1 == 0 {
        assert!(
            booted.is_ok(),
            "no plan boots after the session: {booted:?}"
        );
    }
});
