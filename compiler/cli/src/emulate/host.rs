//! `gwn emulate --host`: the controller application itself, compiled for
//! the host, in a thread; its serial port is one end of a socket pair.

use crate::io::{Failure, Input};
use gwn_firmware::board::{CoSim, PLAN_REGIONS};
use gwn_firmware::link::Link;
use gwn_firmware::store::ram::RamFlash;
use gwn_firmware::store::Store;
use gwn_firmware::Timeouts;
use gwn_runtime::clock::HostClock;
use gwn_runtime::envelope::PublicKey;
use gwn_runtime::Code;
use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::Path;

/// The host as a board: it runs what this build of the application
/// accepts and checks rig sections as the co-simulation board does; it
/// stands in for the board whose memory map it emulates, so that a plan
/// signed for that board runs here first.
pub const HOST_BOARD: CoSim = CoSim {
    name: "host",
    signed_for: PLAN_REGIONS[0].board,
};

struct Port(UnixStream);

#[derive(Debug)]
struct PortError;

impl embedded_hal_nb::serial::Error for PortError {
    fn kind(&self) -> embedded_hal_nb::serial::ErrorKind {
        embedded_hal_nb::serial::ErrorKind::Other
    }
}

impl embedded_hal_nb::serial::ErrorType for Port {
    type Error = PortError;
}

fn nb<T>(r: std::io::Result<T>) -> embedded_hal_nb::nb::Result<T, PortError> {
    r.map_err(|e| match e.kind() {
        ErrorKind::WouldBlock => embedded_hal_nb::nb::Error::WouldBlock,
        _ => embedded_hal_nb::nb::Error::Other(PortError),
    })
}

impl embedded_hal_nb::serial::Read<u8> for Port {
    fn read(&mut self) -> embedded_hal_nb::nb::Result<u8, PortError> {
        let mut b = [0u8];
        match nb(self.0.read(&mut b))? {
            0 => Err(embedded_hal_nb::nb::Error::Other(PortError)),
            _ => Ok(b[0]),
        }
    }
}

impl embedded_hal_nb::serial::Write<u8> for Port {
    fn write(&mut self, byte: u8) -> embedded_hal_nb::nb::Result<(), PortError> {
        match nb(self.0.write(&[byte]))? {
            0 => Err(embedded_hal_nb::nb::Error::WouldBlock),
            _ => Ok(()),
        }
    }
    fn flush(&mut self) -> embedded_hal_nb::nb::Result<(), PortError> {
        nb(self.0.flush())
    }
}

/// The controller's thread: its exit status and its PLAN region at the end.
pub type Controller = std::thread::JoinHandle<(u8, Vec<u8>)>;

/// The emulated board's PLAN region holding `plan` (the file's bytes),
/// erased to 0xFF beyond them as real flash is.
pub fn region_with(plan: &[u8]) -> Vec<u8> {
    let len = PLAN_REGIONS[0].len as usize;
    let mut region = vec![0xFFu8; len];
    let n = plan.len().min(len);
    region[..n].copy_from_slice(&plan[..n]);
    region
}

/// Starts the controller on `region` (its PLAN region: two slots and the
/// journal, [`gwn_firmware::store`]) trusting `keys`; returns the host's
/// end of its link and the thread, whose result is the controller's exit
/// status and the region as it left it.
pub fn start(
    mut region: Vec<u8>,
    keys: Vec<PublicKey>,
) -> std::io::Result<(UnixStream, Controller)> {
    let (host, controller) = UnixStream::pair()?;
    controller.set_nonblocking(true)?;
    let thread = std::thread::spawn(move || {
        let mut link = Link::new(Port(controller), HostClock::start());
        let status = match Store::new(RamFlash::new(&mut region), &keys) {
            Some(mut store) => {
                gwn_firmware::serve(&mut store, &HOST_BOARD, &mut link, &Timeouts::default())
            }
            None => Code::Oversize.number(),
        };
        (status, region)
    });
    Ok((host, thread))
}

/// The PLAN region in `path`, or a blank one where there is no file.
pub fn read_flash(path: Option<&Path>, input: Input) -> Result<Vec<u8>, Failure> {
    let len = PLAN_REGIONS[0].len as usize;
    let Some(path) = path.filter(|p| p.exists()) else {
        return Ok(vec![0xFF; len]);
    };
    let bytes = input.read(path)?;
    if bytes.len() != len {
        return Err(Failure::input(format!(
            "{}: {} bytes, not a {} PLAN region ({len} bytes, from gwn upload --flash)",
            path.display(),
            bytes.len(),
            PLAN_REGIONS[0].board
        ))
        .in_file(path));
    }
    Ok(bytes)
}
