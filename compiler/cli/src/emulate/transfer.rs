//! The host's side of an update over the serial link (`gwn upload`, `gwn
//! emulate --upload`): begin, chunks each acknowledged, commit, then the
//! controller's state. Stop-and-wait: a chunk whose answer does not come
//! in time is sent again; an answer that names another offset moves the
//! next chunk there.

pub use super::report::{refusal, Faults, UploadReport};
use super::session::{Session, SessionError, Stream};
use gwn_firmware::protocol::{Down, Up, CHUNK};
use gwn_runtime::Code;
use std::time::{Duration, Instant};

/// Bits per byte on an 8N1 serial line.
const BITS_PER_BYTE: f64 = 10.0;
/// The serial link's rate, bits per second.
const BAUD: f64 = 115_200.0;

/// Tries per message before the update is given up.
const TRIES: u32 = 8;

impl<S: Stream> Session<'_, S> {
    /// The answer to request `seq` within `wait`, passing over the
    /// controller's boot messages (it boots again after every update);
    /// `None` if none came.
    fn answer_to(&mut self, seq: u16, wait: Duration) -> Result<Option<Up>, SessionError> {
        let start = Instant::now();
        loop {
            let left = wait.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Ok(None);
            }
            self.patience = left;
            match self.next() {
                // The controller's own messages, never answers.
                Ok(f) if matches!(f.body, Up::Boot { .. } | Up::Refused { .. }) => {
                    self.booted = Some(f.body);
                }
                Ok(f) if f.seq == seq => return Ok(Some(f.body)),
                Ok(_) => {}
                Err(SessionError::Quiet(_)) => return Ok(None),
                Err(e) => return Err(e),
            }
        }
    }

    /// Sends `body` until it is answered, at most [`TRIES`] times.
    fn ask(
        &mut self,
        body: &Down,
        wait: Duration,
        report: &mut UploadReport,
    ) -> Result<Up, SessionError> {
        for k in 0..TRIES {
            if k > 0 {
                report.retries += 1;
            }
            let seq = self.request(body.clone())?;
            if let Some(up) = self.answer_to(seq, wait)? {
                return Ok(up);
            }
        }
        Err(SessionError::Protocol(format!(
            "no answer to {} after {TRIES} tries",
            name(body)
        )))
    }

    /// Uploads `image` as update `upload`; fills `report` (`refused` if
    /// the controller refused it) and then asks what runs.
    pub fn upload(
        &mut self,
        image: &[u8],
        upload: u32,
        faults: &Faults,
        ack_wait: Duration,
        report: &mut UploadReport,
    ) -> Result<(), SessionError> {
        let start = Instant::now();
        report.bytes = image.len();
        let size = u32::try_from(image.len())
            .map_err(|_| SessionError::Protocol("the plan is beyond 4 GiB".into()))?;
        // First a status request, until one is answered: a controller just
        // started may not hear the first bytes sent to it.
        self.ask(&Down::Status, ack_wait, report)?;
        // Erasing a slot takes a while on real flash.
        let begun = self.ask(&Down::Begin { upload, size }, ack_wait * 4, report)?;
        let mut offset = match read(begun, upload, report)? {
            Answer::Ended => return self.state(report, start),
            Answer::Next(n) => n,
        };
        let mut faults = faults.clone();
        let bound = TRIES as usize * (image.len() / CHUNK + 2);
        while offset < image.len() {
            let chunk = |at: usize| -> Result<Down, SessionError> {
                let end = (at + CHUNK).min(image.len());
                let data = heapless::Vec::from_slice(&image[at..end])
                    .map_err(|_| SessionError::Protocol("a chunk too long".into()))?;
                Ok(Down::Chunk {
                    upload,
                    offset: at as u32,
                    data,
                })
            };
            self.inject(
                &mut faults,
                offset,
                upload,
                size,
                &chunk,
                (ack_wait, report),
            )?;
            report.chunks += 1;
            if report.chunks > bound {
                return Err(SessionError::Protocol(format!(
                    "the controller keeps asking for offset {offset}: no progress"
                )));
            }
            let up = self.ask(&chunk(offset)?, ack_wait, report)?;
            if faults.cut == Some(offset / CHUNK) {
                report.seconds = start.elapsed().as_secs_f64();
                self.count_wire(report);
                return Ok(());
            }
            match read(up, upload, report)? {
                Answer::Ended => return self.state(report, start),
                Answer::Next(n) => {
                    if n != (offset + CHUNK).min(image.len()) {
                        report.retries += 1;
                    }
                    offset = n.min(image.len());
                }
            }
        }
        let committed = self.ask(&Down::Commit { upload }, ack_wait * 40, report)?;
        if let Answer::Next(n) = read(committed, upload, report)? {
            return Err(SessionError::Protocol(format!(
                "the commit was answered with an ack for offset {n}"
            )));
        }
        self.state(report, start)
    }

    /// Acts on a fault asked for before the chunk at `at`.
    fn inject(
        &mut self,
        faults: &mut Faults,
        at: usize,
        upload: u32,
        size: u32,
        chunk: &dyn Fn(usize) -> Result<Down, SessionError>,
        (ack_wait, report): (Duration, &mut UploadReport),
    ) -> Result<(), SessionError> {
        let k = at / CHUNK;
        if faults.interleave.take_if(|f| *f == k).is_some() {
            let other = upload.wrapping_add(1);
            match self.ask(
                &Down::Begin {
                    upload: other,
                    size,
                },
                Duration::from_secs(5),
                report,
            )? {
                Up::Abandoned { upload: u, code }
                    if u == other && code == Code::UpdateBusy.number() => {}
                up => {
                    return Err(SessionError::Protocol(format!(
                        "a second host's begin was answered {up:?}, not update-busy"
                    )))
                }
            }
        }
        if faults.lose.take_if(|f| *f == k).is_some() {
            // Lost on the wire: no answer can come, so the host waits its
            // time out and sends it again.
            std::thread::sleep(ack_wait);
            report.retries += 1;
        }
        if faults.repeat.take_if(|f| *f == k).is_some() {
            let seq = self.request(chunk(at)?)?;
            self.answer_to(seq, Duration::from_secs(5))?;
        }
        if faults.corrupt.take_if(|f| *f == k).is_some() {
            self.send_corrupt(chunk(at)?)?;
            report.retries += 1;
        }
        if faults.reorder.take_if(|f| *f == k).is_some() && at + CHUNK < size as usize {
            let seq = self.request(chunk(at + CHUNK)?)?;
            self.answer_to(seq, Duration::from_secs(5))?;
        }
        Ok(())
    }

    /// Asks what runs, after the update.
    fn state(&mut self, report: &mut UploadReport, start: Instant) -> Result<(), SessionError> {
        let up = self.ask(&Down::Status, Duration::from_secs(5), report)?;
        match up {
            Up::State {
                plan_id, fell_back, ..
            } => {
                report.running = plan_id.map(|p| format!("{p:08x}"));
                report.fell_back = fell_back.map(refusal);
            }
            other => {
                return Err(SessionError::Protocol(format!(
                    "a status answered with {other:?}"
                )))
            }
        }
        report.seconds = start.elapsed().as_secs_f64();
        self.count_wire(report);
        Ok(())
    }

    fn count_wire(&self, report: &mut UploadReport) {
        report.wire_bytes = self.wire_sent + self.wire_received;
        report.link_seconds = report.wire_bytes as f64 * BITS_PER_BYTE / BAUD;
    }
}

fn name(body: &Down) -> &'static str {
    match body {
        Down::Begin { .. } => "the begin",
        Down::Chunk { .. } => "a chunk",
        Down::Commit { .. } => "the commit",
        Down::Status => "the status request",
        _ => "a request",
    }
}

/// What an answer to an update's message says.
enum Answer {
    /// Send the chunk at this offset next.
    Next(usize),
    /// The update ended: committed (`report.slot` set) or refused
    /// (`report.refused`).
    Ended,
}

fn read(up: Up, upload: u32, report: &mut UploadReport) -> Result<Answer, SessionError> {
    match up {
        Up::Ack { upload: u, next } if u == upload => Ok(Answer::Next(next as usize)),
        Up::Abandoned { upload: u, code } if u == upload => {
            report.refused = Some(refusal(code));
            Ok(Answer::Ended)
        }
        Up::Committed {
            upload: u,
            slot,
            sequence,
            ..
        } if u == upload => {
            report.slot = Some(slot);
            report.sequence = Some(sequence);
            Ok(Answer::Ended)
        }
        other => Err(SessionError::Protocol(format!(
            "an answer to update {upload:08x} that does not fit: {other:?}"
        ))),
    }
}
