//! The controller's side of the update protocol over CAN, whole: the
//! input, cut into 8-byte frames, given to the update server
//! (`CanServer::request`) of a store holding a plan, the clock moving on
//! by the first byte of each frame so that transfers also time out. A
//! frame whose first byte is 0xFE is sent as a complete INITIATE of the
//! size in its next bytes instead, so that the fuzzer gets past the begin.
//! The promise checked: nothing panics, and the store still boots a plan
//! afterwards, the first one or one that was committed.
#![no_main]

use gwn_firmware::board::CoSim;
use gwn_firmware::store::ram::RamFlash;
use gwn_firmware::store::Store;
use gwn_firmware::update::can::CanServer;
use gwn_firmware::update::sdo::Request;
use libfuzzer_sys::fuzz_target;

const PLAN: &[u8] = include_bytes!("../../plans/cam-dial.gwn");

const ANY: CoSim = CoSim {
    name: "fuzz",
    signed_for: "mps2-an386",
};

fuzz_target!(|data: &[u8]| {
    let mut region = vec![0xFFu8; 64 * 1024];
    region[..PLAN.len()].copy_from_slice(PLAN);
    {
        let mut store = Store::new(RamFlash::new(&mut region), &[]).expect("a store");
        let mut server = CanServer::new(1);
        let mut now = 0u32;
        for frame in data.chunks(8) {
            let mut f = [0u8; 8];
            f[..frame.len()].copy_from_slice(frame);
            now = now.wrapping_add(u32::from(f[0]) * 20);
            let mut len = frame.len();
            if f[0] == 0xFE {
                let size = u32::from(u16::from_le_bytes([f[1], f[2]]));
                f = Request::Initiate { size, token: f[3] }.encode();
                len = 8;
            }
            let _ = server.request(&mut store, &ANY, &f[..len], now);
            let _ = server.tick(now, 5_000);
        }
    }
    let mut store = Store::new(RamFlash::new(&mut region), &[]).expect("a store");
    assert!(store.boot(&ANY).is_ok(), "no plan boots after the session");
});
