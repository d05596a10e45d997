//! A cell's controller (`gwn_firmware::cell`, the STM32F407's loop): it
//! runs the plan in force, takes an update over CAN on the bus it lent the
//! rig, and runs the new plan; a refused update leaves the old one in
//! force and runs nothing; an initiate sent again before any segment does
//! not erase the slot again; between runs the node's heartbeat goes on.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use common::{flashed, id, key, plan, public, sign, CutFlash, Tear, MPS2};
use core::cell::{Cell, RefCell};
use embedded_can::{Frame, StandardId};
use embedded_hal_nb::nb;
use gwn_firmware::cell::{cell, Lent};
use gwn_firmware::store::Store;
use gwn_firmware::update::can::CanServer;
use gwn_firmware::update::sdo::{self, Request, Response, BLOCK, SEGMENT};
use gwn_runtime::table::crc32;
use gwn_runtime::Clock;
use std::collections::VecDeque;

const NODE: u8 = 5;

// The runtime's in-memory CAN frame, shared with its gripper tests.
#[path = "../../../runtime/tests/common/can.rs"]
#[allow(dead_code, clippy::unwrap_used)]
mod can;
use can::TestFrame;

/// A bus whose frames to the controller are queued beforehand; what it
/// sends is kept.
#[derive(Default)]
struct Bus {
    incoming: VecDeque<TestFrame>,
    sent: Vec<TestFrame>,
    /// Receives before an overrun is reported (the frame at it is lost).
    overrun_in: Option<usize>,
}

impl embedded_can::nb::Can for Bus {
    type Frame = TestFrame;
    type Error = embedded_can::ErrorKind;
    fn transmit(&mut self, f: &TestFrame) -> nb::Result<Option<TestFrame>, Self::Error> {
        self.sent.push(f.clone());
        Ok(None)
    }
    fn receive(&mut self) -> nb::Result<TestFrame, Self::Error> {
        match self.overrun_in {
            Some(0) => {
                self.overrun_in = None;
                self.incoming.pop_front();
                return Err(nb::Error::Other(embedded_can::ErrorKind::Overrun));
            }
            Some(n) => self.overrun_in = Some(n - 1),
            None => {}
        }
        self.incoming.pop_front().ok_or(nb::Error::WouldBlock)
    }
}

impl Bus {
    fn request(&mut self, r: Request) {
        let id = StandardId::new(sdo::request_id(NODE)).unwrap();
        self.incoming
            .push_back(TestFrame::new(id, &r.encode()).unwrap());
    }

    /// A whole upload of `image` as token `token`, with nothing lost.
    fn upload(&mut self, image: &[u8], token: u8) {
        let size = image.len() as u32;
        self.request(Request::Initiate { size, token });
        for (k, block) in image.chunks(SEGMENT * usize::from(BLOCK)).enumerate() {
            let _ = k;
            for (s, seg) in block.chunks(SEGMENT).enumerate() {
                let mut data = [0u8; SEGMENT];
                data[..seg.len()].copy_from_slice(seg);
                let seq = s as u8 + 1;
                self.request(Request::Segment { seq, data });
            }
        }
        let crc = crc32(image);
        self.request(Request::End { crc, token });
    }

    /// The controller's answers, in order.
    fn answers(&self) -> Vec<Response> {
        let want = sdo::response_id(NODE);
        self.sent
            .iter()
            .filter(|f| f.id == want)
            .map(|f| Response::decode(&f.data).unwrap())
            .collect()
    }
}

/// Milliseconds that move on as the controller idles.
struct Ticks(Cell<u32>);

impl Clock for Ticks {
    fn now_ms(&self) -> u32 {
        self.0.get()
    }
    fn idle(&mut self) {
        self.0.set(self.0.get() + 1);
    }
}

/// Runs the cell over `memory` with `bus` until it has run `runs` plans
/// and the bus is quiet; the plans it ran (id, or the refusal's code),
/// and its log.
fn run_cell(
    memory: &mut [u8],
    keys: &[[u8; 32]],
    bus: &mut Bus,
    runs: usize,
) -> (Vec<u32>, String) {
    let ran = RefCell::new(Vec::new());
    let mut log = String::new();
    let mut store = Store::new(CutFlash::new(memory, usize::MAX, Tear::None), keys).unwrap();
    let mut server = CanServer::new(NODE);
    server.heartbeat_ms = Some(100);
    let mut clock = Ticks(Cell::new(0));
    let mut quiet = 0;
    let run = |region: &[u8], can: &mut Bus, _: &Ticks, log: &mut String| {
        // The rig's traffic goes out on the lent bus.
        let hb = TestFrame::new(StandardId::new(0x701).unwrap(), &[5]).unwrap();
        embedded_can::nb::Can::transmit(&mut Lent(can), &hb).unwrap();
        let got = gwn_firmware::boot(region, &MPS2, keys);
        log.push_str("ran\r\n");
        ran.borrow_mut().push(
            got.as_ref()
                .map_or_else(|c| u32::from(c.number()), |o| o.plan.id()),
        );
        0
    };
    cell(
        &mut store,
        &MPS2,
        (bus, &mut server),
        &mut clock,
        &mut log,
        run,
        |_, answer| {
            quiet = if answer.is_some() { 0 } else { quiet + 1 };
            // Past any block's segments (answered only at its end): quiet.
            ran.borrow().len() >= runs && quiet > 100
        },
    )
    .unwrap();
    (ran.into_inner(), log)
}

#[test]
fn the_cell_runs_its_plan_takes_an_update_and_runs_that() {
    let k = key(1);
    let keys = [public(&k)];
    let (a, b) = (plan("short-tall.gwn"), plan("cam-dial.gwn"));
    let mut memory = flashed(&sign(&a, &k, 1, "mps2-an386"));
    let mut bus = Bus::default();
    bus.upload(&sign(&b, &k, 2, "mps2-an386"), 7);
    let (ran, log) = run_cell(&mut memory, &keys, &mut bus, 2);
    assert_eq!(ran, [id(&a), id(&b)], "{log}");
    assert!(
        log.contains(&format!("plan {:08x} in force", id(&b))),
        "{log}"
    );
    // The rig's frame went out before the server answered on the bus.
    assert_eq!(bus.sent[0].id, 0x701);
    let answers = bus.answers();
    assert!(
        matches!(answers[0], Response::Ready { token: 7, .. }),
        "{answers:?}"
    );
    assert!(
        matches!(answers.last(), Some(Response::Done { token: 7, plan_id }) if *plan_id == id(&b)),
        "{answers:?}"
    );
    // Between runs the node beats, pre-operational, every 100 ms.
    let beats = bus.sent.iter().filter(|f| f.id == 0x705).count();
    assert!(beats >= 2, "{beats} heartbeats");
    assert!(bus
        .sent
        .iter()
        .filter(|f| f.id == 0x705)
        .all(|f| f.data[..] == [0x7F]));
    // A restart runs the new plan.
    let mut again = Bus::default();
    let (ran, _) = run_cell(&mut memory, &keys, &mut again, 1);
    assert_eq!(ran, [id(&b)]);
}

#[test]
fn a_refused_update_runs_nothing_and_the_old_plan_stays() {
    let (k, other) = (key(1), key(2));
    let keys = [public(&k)];
    let a = plan("short-tall.gwn");
    let mut memory = flashed(&sign(&a, &k, 1, "mps2-an386"));
    let mut bus = Bus::default();
    bus.upload(&sign(&plan("cam-dial.gwn"), &other, 2, "mps2-an386"), 9);
    let (ran, log) = run_cell(&mut memory, &keys, &mut bus, 1);
    assert_eq!(ran, [id(&a)], "{log}");
    assert!(
        log.contains("update refused: unknown-key"),
        "{log}{:?}",
        bus.answers()
    );
    assert!(matches!(
        bus.answers().last(),
        Some(Response::Aborted { token: 9, .. })
    ));
    let (ran, _) = run_cell(&mut memory, &keys, &mut Bus::default(), 1);
    assert_eq!(ran, [id(&a)]);
}

#[test]
fn an_initiate_sent_again_before_any_segment_erases_nothing_more() {
    let k = key(1);
    let keys = [public(&k)];
    let b = sign(&plan("tray-beam-calibrate.gwn"), &k, 2, "mps2-an386");
    let mut memory = flashed(&sign(&plan("short-tall.gwn"), &k, 1, "mps2-an386"));
    let mut store = Store::new(CutFlash::new(&mut memory, usize::MAX, Tear::None), &keys).unwrap();
    let mut server = CanServer::new(NODE);
    let size = b.len() as u32;
    let init = Request::Initiate { size, token: 3 }.encode();
    server.request(&mut store, &MPS2, &init, 0).unwrap();
    let ops = store.flash.ops;
    assert!(ops > 0, "the first initiate erases the slot");
    let again = server.request(&mut store, &MPS2, &init, 1);
    assert!(
        matches!(again, Some(Response::Ready { token: 3, .. })),
        "{again:?}"
    );
    assert_eq!(store.flash.ops, ops, "no second erase");
    // Once a block is in, the same initiate begins again.
    let seg = Request::Segment {
        seq: 1,
        data: b[..SEGMENT].try_into().unwrap(),
    };
    let mut n = 1;
    let mut r = server.request(&mut store, &MPS2, &seg.encode(), 2);
    while r.is_none() {
        n += 1;
        let at = (n - 1) * SEGMENT;
        let seg = Request::Segment {
            seq: n as u8,
            data: b[at..at + SEGMENT].try_into().unwrap(),
        };
        r = server.request(&mut store, &MPS2, &seg.encode(), 2);
    }
    assert!(matches!(r, Some(Response::BlockAck { .. })), "{r:?}");
    let ops = store.flash.ops;
    server.request(&mut store, &MPS2, &init, 3).unwrap();
    assert!(store.flash.ops > ops, "erased again");
}

#[test]
fn a_receive_overrun_loses_frames_not_the_server() {
    let k = key(1);
    let keys = [public(&k)];
    let (a, b) = (plan("short-tall.gwn"), plan("cam-dial.gwn"));
    let mut memory = flashed(&sign(&a, &k, 1, "mps2-an386"));
    let mut bus = Bus::default();
    let image = sign(&b, &k, 2, "mps2-an386");
    // The initiate lost to the overrun; the host sends it again.
    bus.request(Request::Initiate {
        size: image.len() as u32,
        token: 4,
    });
    bus.upload(&image, 4);
    bus.overrun_in = Some(0);
    let (ran, log) = run_cell(&mut memory, &keys, &mut bus, 2);
    assert_eq!(ran, [id(&a), id(&b)], "{log}");
}
