//! Bounded resources: a search stops with a [`Reached`] limit when the
//! time or memory the caller allows is used up, instead of running for
//! hours or being killed by the system.

use std::time::{Duration, Instant};

/// A limit reached, and which (with the flag that raises it).
#[derive(Debug)]
pub struct Reached(pub String);

/// Memory is read at most this often; time is read every check.
const MEMORY_EVERY: Duration = Duration::from_millis(100);

/// The process's resident memory in bytes (Linux: `VmRSS` of
/// `/proc/self/status`); `None` where it cannot be read.
pub fn resident_bytes() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// `bytes` for a message, rounded up: MiB, or KiB under one MiB (never
/// "0 MiB").
fn mib(bytes: usize) -> String {
    if bytes < 1 << 20 {
        format!("{} KiB", bytes.div_ceil(1 << 10))
    } else {
        format!("{} MiB", bytes.div_ceil(1 << 20))
    }
}

/// An estimate of memory about to be allocated, checked against a memory
/// limit (bytes resident) before allocating it.
pub fn reserve(limit: Option<usize>, bytes: usize, what: &str) -> Result<(), Reached> {
    let resident = resident_bytes().unwrap_or(0);
    match limit {
        Some(limit) if bytes.saturating_add(resident) > limit => Err(Reached(format!(
            "{what} would take {} more, with {} already resident, beyond the memory limit of {} (--memory-limit)",
            mib(bytes),
            mib(resident),
            mib(limit)
        ))),
        _ => Ok(()),
    }
}

/// Checks a deadline and a memory limit now and then during a long
/// computation.
pub struct Limiter {
    time: Option<Deadline>,
    memory: Option<usize>,
    memory_at: Instant,
    /// The clock is read every `stride` calls: fewer when calls are
    /// frequent, every call when they are slow.
    stride: u32,
    calls: u32,
    read_at: Instant,
}

/// How often, about, the clock is read.
const READ_EVERY: Duration = Duration::from_millis(2);

impl Limiter {
    pub fn new(time: Option<Deadline>, memory: Option<usize>) -> Self {
        let now = Instant::now();
        Limiter {
            time,
            memory,
            memory_at: now,
            stride: 1,
            calls: 0,
            read_at: now,
        }
    }

    /// `Err` once past the deadline or the memory limit; `nodes` says how
    /// far the work got. Cheap enough to call for every unit of work.
    pub fn check(&mut self, nodes: usize) -> Result<(), Reached> {
        if self.time.is_none() && self.memory.is_none() {
            return Ok(());
        }
        self.calls += 1;
        if self.calls < self.stride {
            return Ok(());
        }
        self.calls = 0;
        let now = Instant::now();
        let since = now.duration_since(self.read_at);
        self.read_at = now;
        if since < READ_EVERY / 2 {
            self.stride = (self.stride * 2).min(1 << 16);
        } else if since > READ_EVERY * 2 {
            self.stride = (self.stride / 2).max(1);
        }
        if let Some(limit) = self.time {
            if now >= limit.at {
                return Err(Reached(format!(
                    "the time limit of {} s was reached after {nodes} belief nodes (--time-limit)",
                    limit.seconds
                )));
            }
        }
        if let Some(limit) = self.memory {
            if now.duration_since(self.memory_at) >= MEMORY_EVERY {
                self.memory_at = now;
                if let Some(used) = resident_bytes().filter(|b| *b > limit) {
                    return Err(Reached(format!(
                        "the memory limit of {} MiB was reached ({} MiB in use) after {nodes} belief nodes (--memory-limit)",
                        limit >> 20,
                        used >> 20
                    )));
                }
            }
        }
        Ok(())
    }
}

/// A deadline with the limit it came from, for the message.
#[derive(Clone, Copy, Debug)]
pub struct Deadline {
    pub at: Instant,
    pub seconds: f64,
}

impl Deadline {
    /// `seconds` from `start`.
    pub fn after(start: Instant, seconds: f64) -> Deadline {
        Deadline {
            at: start + Duration::from_secs_f64(seconds),
            seconds,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_stop_a_search() {
        let past = Some(Deadline::after(Instant::now(), 0.0));
        let e = Limiter::new(past, None).check(7).unwrap_err();
        assert!(e.0.contains("time limit of 0 s"), "{}", e.0);
        if resident_bytes().is_some() {
            let mut l = Limiter::new(None, Some(1));
            l.memory_at -= MEMORY_EVERY;
            l.read_at -= READ_EVERY;
            assert!(l.check(0).is_err());
            assert!(reserve(Some(1), 1 << 20, "it").is_err());
        }
        // However often it is called, a deadline is seen soon after it
        // passes (the clock is read more rarely, not never).
        let start = Instant::now();
        let mut l = Limiter::new(Some(Deadline::after(start, 0.05)), None);
        let mut calls = 0u64;
        while l.check(0).is_ok() {
            calls += 1;
        }
        assert!(start.elapsed() < Duration::from_secs(2), "{calls} calls");
        assert!(Limiter::new(None, None).check(0).is_ok());
        assert!(reserve(None, usize::MAX, "it").is_ok());
    }

    /// A small estimate is not "0 MiB", and the message says what else
    /// holds the memory.
    #[test]
    fn a_small_reservation_reads_in_kib() {
        assert_eq!(mib(1), "1 KiB");
        assert_eq!(mib(3 << 19), "2 MiB");
        if resident_bytes().is_some() {
            let e = reserve(Some(1 << 20), 5000, "the table").unwrap_err().0;
            assert!(
                e.starts_with("the table would take 5 KiB more, with "),
                "{e}"
            );
            assert!(
                e.ends_with("beyond the memory limit of 1 MiB (--memory-limit)"),
                "{e}"
            );
        }
    }
}
