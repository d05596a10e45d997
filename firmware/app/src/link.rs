//! The framed serial link to the host, and the rig that forwards each act
//! and sense over it (co-simulation: the host plays nature).

use crate::protocol::{encode, Down, Frame, Reader, Up, MAX_FRAME};
use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{Read, Write};
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, Code, Rig, RigError, Sensor};

pub use gwn_runtime::Clock;

/// Frames over a serial port (embedded-hal-nb's `Read` and `Write`).
pub struct Link<S, C> {
    serial: S,
    clock: C,
    reader: Reader,
    seq: u16,
}

impl<S: Read<u8> + Write<u8>, C: Clock> Link<S, C> {
    pub fn new(serial: S, clock: C) -> Self {
        Link {
            serial,
            clock,
            reader: Reader::default(),
            seq: 0,
        }
    }

    /// Sends `body` with the next sequence number, returning it.
    pub fn send(&mut self, body: Up) -> Result<u16, Code> {
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        self.reply(seq, body)?;
        Ok(seq)
    }

    /// Sends `body` as the answer to request `seq`.
    pub fn reply(&mut self, seq: u16, body: Up) -> Result<(), Code> {
        let mut out = [0u8; MAX_FRAME];
        for b in encode(&Frame { seq, body }, &mut out)? {
            nb::block!(self.serial.write(*b)).map_err(|_| Code::IoError)?;
        }
        nb::block!(self.serial.flush()).map_err(|_| Code::IoError)
    }

    /// The next frame from the host; `Ok(None)` if none is complete within
    /// `timeout_ms`.
    pub fn receive(&mut self, timeout_ms: u32) -> Result<Option<Frame<Down>>, Code> {
        let start = self.clock.now_ms();
        loop {
            match self.serial.read() {
                Ok(byte) => {
                    if let Some(frame) = self.reader.push(byte) {
                        return frame.map(Some);
                    }
                }
                Err(nb::Error::WouldBlock) => {
                    if self.clock.now_ms().wrapping_sub(start) >= timeout_ms {
                        return Ok(None);
                    }
                    self.clock.idle();
                }
                Err(nb::Error::Other(_)) => return Err(Code::IoError),
            }
        }
    }

    /// Waits up to `timeout_ms` for the answer to request `seq`, passing
    /// over frames that answer something else.
    pub fn answer(&mut self, seq: u16, timeout_ms: u32) -> Result<Down, Code> {
        let start = self.clock.now_ms();
        loop {
            let left = timeout_ms.saturating_sub(self.clock.now_ms().wrapping_sub(start));
            match self.receive(left)? {
                Some(f) if f.seq == seq => return Ok(f.body),
                Some(_) => {}
                None => return Err(Code::Timeout),
            }
        }
    }
}

/// A link failure, as the executor sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinkError(pub Code);

impl RigError for LinkError {
    fn code(&self) -> Code {
        self.0
    }
}

/// The co-simulation rig: each act and sense is a request to the host,
/// which answers as nature; an answer that does not fit the request is a
/// [`Code::BadFrame`], none within `reply_ms` a [`Code::Timeout`].
pub struct LinkRig<'l, S, C> {
    pub link: &'l mut Link<S, C>,
    pub run: u16,
    /// The plan node the next command belongs to (set before each step).
    pub node: u16,
    pub reply_ms: u32,
}

impl<S: Read<u8> + Write<u8>, C: Clock> LinkRig<'_, S, C> {
    /// Sends a request and waits for its answer.
    fn request(&mut self, body: Up) -> Result<Down, LinkError> {
        let seq = self.link.send(body).map_err(LinkError)?;
        self.link.answer(seq, self.reply_ms).map_err(LinkError)
    }
}

impl<S: Read<u8> + Write<u8>, C: Clock> Rig for LinkRig<'_, S, C> {
    type Error = LinkError;

    fn act(&mut self, action: Action) -> Result<(), LinkError> {
        let (run, node) = (self.run, self.node);
        let body = Up::Act {
            run,
            node,
            action: action.encode(),
        };
        match self.request(body)? {
            Down::Acted => Ok(()),
            _ => Err(LinkError(Code::BadFrame)),
        }
    }

    fn sense(&mut self, sensor: Sensor) -> Result<Reading, LinkError> {
        let (run, node) = (self.run, self.node);
        let body = Up::Sense {
            run,
            node,
            sensor: sensor.encode(),
        };
        match self.request(body)? {
            Down::Reading { value } => Ok(value),
            _ => Err(LinkError(Code::BadFrame)),
        }
    }

    /// Tells the host; the co-simulated rig has nothing to move.
    fn safe_state(&mut self) -> Result<(), LinkError> {
        let run = self.run;
        self.link
            .send(Up::Safe { run })
            .map(|_| ())
            .map_err(LinkError)
    }
}
