//! The emulated controller: the mps2-an386 firmware in QEMU, the plan
//! loaded at the PLAN address by QEMU's loader device (never linked into
//! the firmware), UART0 on a Unix socket.

use gwn_firmware::board::PLAN_REGIONS;
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Why the emulated controller could not be found, started or stopped.
#[derive(Debug, thiserror::Error)]
pub enum QemuError {
    #[error("no mps2-an386 firmware: build it with `scripts/firmware mps2-an386`, or give --firmware ELF")]
    NoFirmware,
    #[error("no qemu-system-arm: run `scripts/qemu-setup` and put target/tools/bin on the PATH, or give --qemu PATH")]
    NoQemu,
    #[error("cannot make a temporary folder: {0}")]
    TempDir(std::io::Error),
    #[error("{}: cannot start: {error}", qemu.display())]
    Start {
        qemu: PathBuf,
        error: std::io::Error,
    },
    /// `stderr` is what QEMU printed, trimmed.
    #[error("QEMU exited ({status}) before the firmware ran: {stderr}")]
    Exited { status: ExitStatus, stderr: String },
    #[error("QEMU did not open the UART socket within 10 s")]
    NoUart,
    #[error("QEMU did not exit within {seconds:.0} s; killed")]
    Hung { seconds: f64 },
}

/// QEMU running the firmware, and the host's end of its UART.
pub struct Qemu {
    child: Child,
    _dir: tempfile::TempDir,
}

/// The first of `candidates` that exists.
fn first_existing(candidates: impl IntoIterator<Item = PathBuf>) -> Option<PathBuf> {
    candidates.into_iter().find(|p| p.is_file())
}

fn beside_exe(rel: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    Some(exe.parent()?.join(rel))
}

/// `explicit`, else `$GWN_FIRMWARE`, else the ELF `scripts/firmware
/// mps2-an386` leaves in the same target folder as `gwn`.
pub fn firmware(explicit: Option<&Path>) -> Result<PathBuf, QemuError> {
    let found = match explicit {
        Some(p) => Some(p.to_path_buf()).filter(|p| p.is_file()),
        None => first_existing(
            std::env::var_os("GWN_FIRMWARE")
                .map(PathBuf::from)
                .into_iter()
                .chain(beside_exe("../firmware/gwn-mps2-an386.elf")),
        ),
    };
    found.ok_or(QemuError::NoFirmware)
}

/// `explicit`, else `$GWN_QEMU`, else `qemu-system-arm` on the PATH, else
/// the one `scripts/qemu-setup` unpacks.
pub fn qemu(explicit: Option<&Path>) -> Result<PathBuf, QemuError> {
    if let Some(p) = explicit {
        return Ok(p.to_path_buf());
    }
    let on_path = std::env::var_os("PATH")
        .map(|p| {
            std::env::split_paths(&p)
                .map(|d| d.join("qemu-system-arm"))
                .collect::<Vec<_>>()
        })
        .unwrap_or_default();
    first_existing(
        std::env::var_os("GWN_QEMU")
            .map(PathBuf::from)
            .into_iter()
            .chain(on_path)
            .chain(beside_exe("../tools/bin/qemu-system-arm")),
    )
    .ok_or(QemuError::NoQemu)
}

impl Qemu {
    /// Boots `elf` with `plan` at the PLAN address (nothing there if the
    /// file is empty, as in a blank region); returns once the UART is
    /// connected (QEMU holds the CPU until then).
    pub fn start(
        qemu: &Path,
        elf: &Path,
        plan: &Path,
        keys: Option<&Path>,
    ) -> Result<(Qemu, UnixStream), QemuError> {
        let dir = tempfile::tempdir().map_err(QemuError::TempDir)?;
        let sock = dir.path().join("uart0");
        let mut cmd = Command::new(qemu);
        cmd.args([
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-nographic",
            "-monitor",
            "none",
            "-semihosting-config",
            "enable=on,target=native",
            "-chardev",
        ])
        .arg(format!(
            "socket,id=u0,path={},server=on,wait=on",
            sock.display()
        ))
        .args(["-serial", "chardev:u0", "-kernel"])
        .arg(elf);
        let empty = std::fs::metadata(plan)
            .map(|m| m.len() == 0)
            .unwrap_or(false);
        if !empty {
            cmd.arg("-device").arg(format!(
                "loader,file={},addr={:#010x},force-raw=on",
                plan.display(),
                PLAN_REGIONS[0].start
            ));
        }
        if let Some(keys) = keys {
            cmd.arg("-device").arg(format!(
                "loader,file={},addr={:#010x},force-raw=on",
                keys.display(),
                PLAN_REGIONS[0].keys.map_or(0, |k| k.0)
            ));
        }
        let mut child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|error| QemuError::Start {
                qemu: qemu.to_path_buf(),
                error,
            })?;
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            if let Ok(s) = UnixStream::connect(&sock) {
                return Ok((Qemu { child, _dir: dir }, s));
            }
            if let Ok(Some(status)) = child.try_wait() {
                let mut err = String::new();
                if let Some(mut e) = child.stderr.take() {
                    let _ = std::io::Read::read_to_string(&mut e, &mut err);
                }
                return Err(QemuError::Exited {
                    status,
                    stderr: err.trim().to_string(),
                });
            }
            if Instant::now() > deadline {
                let _ = child.kill();
                return Err(QemuError::NoUart);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Waits (at most `limit`) for QEMU to exit; its status, or it is
    /// killed.
    pub fn wait(mut self, limit: Duration) -> Result<i32, QemuError> {
        let deadline = Instant::now() + limit;
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) => return Ok(status.code().unwrap_or(-1)),
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                _ => {
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    return Err(QemuError::Hung {
                        seconds: limit.as_secs_f64(),
                    });
                }
            }
        }
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        // An error path that never waited must not leave QEMU behind.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
