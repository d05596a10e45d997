//! A controller in a cell, with its own actuators and sensors: it runs the
//! plan in force once ([`crate::run_local`], in the board's `run`), then
//! takes plan updates over the CAN bus it already has ([`serve_can`]),
//! and after each update put in force boots again and runs the new plan.
//! An update never interrupts a run: the bus serves updates only between
//! runs, and the gripper's frames and the update's share it (the update
//! server passes over every identifier but its own).

use crate::board::Board;
use crate::store::{Mapped, Store};
use crate::update::can::{serve_can, CanServer};
use crate::update::sdo::Response;
use core::fmt::Write;
use embedded_can::nb::Can;
use embedded_hal_nb::nb;
use embedded_storage::nor_flash::NorFlash;
use gwn_runtime::{Clock, Code};

/// How long a silent host keeps a transfer open (ms).
pub const IDLE_MS: u32 = 5_000;

/// A bus lent to a rig for one run, so that the update server has it back
/// afterwards.
pub struct Lent<'a, C>(pub &'a mut C);

impl<C: Can> Can for Lent<'_, C> {
    type Frame = C::Frame;
    type Error = C::Error;

    fn transmit(&mut self, frame: &C::Frame) -> nb::Result<Option<C::Frame>, C::Error> {
        self.0.transmit(frame)
    }

    fn receive(&mut self) -> nb::Result<C::Frame, C::Error> {
        self.0.receive()
    }
}

/// Boots the plan in force in `store` (falling back to the other slot if
/// it is refused), has `run` run it (the slot's bytes, the bus, the clock
/// and the log; it returns an exit status), logs the status, then serves
/// updates on `can` as node `server.node` until one is put in force, and
/// again. Returns when `stop` says so (it sees every answer the server
/// sends, as [`serve_can`]'s does; a board's firmware never stops), or
/// with [`Code::IoError`] when the bus fails.
pub fn cell<B, C, F, K, W>(
    store: &mut Store<'_, F>,
    board: &B,
    (can, server): (&mut C, &mut CanServer),
    clock: &mut K,
    log: &mut W,
    mut run: impl FnMut(&[u8], &mut C, &K, &mut W) -> u8,
    mut stop: impl FnMut(&Store<'_, F>, Option<Response>) -> bool,
) -> Result<(), Code>
where
    B: Board,
    C: Can,
    F: NorFlash + Mapped,
    K: Clock,
    W: Write,
{
    let name = board.name();
    if store.keys_broken {
        let _ = write!(
            log,
            "{name}: the key region does not decode: no plan runs\r\n"
        );
    } else if store.keys.is_empty() {
        let _ = write!(log, "{name}: no keys: unsigned plans run\r\n");
    }
    loop {
        let slot = match store.boot(board) {
            Ok(b) => {
                if let Some(code) = b.fell_back {
                    let _ = write!(
                        log,
                        "{name}: the other slot's plan was refused: {code}; slot {} runs\r\n",
                        b.slot
                    );
                }
                b.slot
            }
            // `run` opens it again and logs the refusal.
            Err(_) => store.active(),
        };
        let status = run(store.slot(slot), can, clock, log);
        let _ = write!(
            log,
            "exit status {status}\r\n{name}: updates on CAN as node {}\r\n",
            server.node
        );
        let mut done = false;
        serve_can(can, server, store, (board, clock), IDLE_MS, |s, answer| {
            match answer {
                Some(Response::Done { plan_id, .. }) => {
                    let _ = write!(log, "{name}: plan {plan_id:08x} in force\r\n");
                    done = true;
                }
                Some(Response::Aborted { code, .. }) if code != Code::UpdateBusy.number() => {
                    let why = Code::from_number(code).map_or("unknown", Code::name);
                    let _ = write!(log, "{name}: update refused: {why} ({code})\r\n");
                }
                _ => {}
            }
            // A stop asked for mid-serve ends the cell; a plan put in
            // force ends this serve only.
            let stopping = stop(s, answer);
            if stopping {
                done = false;
            }
            stopping || done
        })?;
        if !done {
            return Ok(());
        }
    }
}
