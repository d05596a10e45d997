//! Bounded resources: a search stops with [`SearchError::Limit`] when the
//! time or memory the caller allows is used up, instead of running for
//! hours or being killed by the system.

use crate::search::{Options, SearchError};
use std::time::{Duration, Instant};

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

/// An estimate of memory about to be allocated, checked against
/// [`Options::memory_limit`] before allocating it.
pub fn reserve(options: &Options, bytes: usize, what: &str) -> Result<(), SearchError> {
    match options.memory_limit {
        Some(limit) if bytes.saturating_add(resident_bytes().unwrap_or(0)) > limit => {
            Err(SearchError::Limit {
                what: format!(
                    "{what} would take {} MiB, beyond the memory limit of {} MiB (--memory-limit)",
                    bytes >> 20,
                    limit >> 20
                ),
            })
        }
        _ => Ok(()),
    }
}

/// Checks the limits of `options` now and then during a long computation.
pub struct Limiter<'o> {
    options: &'o Options,
    memory_at: Instant,
}

impl<'o> Limiter<'o> {
    pub fn new(options: &'o Options) -> Self {
        Limiter {
            options,
            memory_at: Instant::now(),
        }
    }

    /// `Err` once past the deadline or the memory limit; `nodes` says how
    /// far the work got.
    pub fn check(&mut self, nodes: usize) -> Result<(), SearchError> {
        let now = Instant::now();
        if let Some(limit) = self.options.time_limit {
            if now >= limit.at {
                return Err(SearchError::Limit {
                    what: format!(
                        "the time limit of {} s was reached after {nodes} belief nodes (--time-limit)",
                        limit.seconds
                    ),
                });
            }
        }
        if let Some(limit) = self.options.memory_limit {
            if now.duration_since(self.memory_at) >= MEMORY_EVERY {
                self.memory_at = now;
                if let Some(used) = resident_bytes().filter(|b| *b > limit) {
                    return Err(SearchError::Limit {
                        what: format!(
                            "the memory limit of {} MiB was reached ({} MiB in use) after {nodes} belief nodes (--memory-limit)",
                            limit >> 20,
                            used >> 20
                        ),
                    });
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
        let past = Options {
            time_limit: Some(Deadline::after(Instant::now(), 0.0)),
            ..Options::default()
        };
        let e = Limiter::new(&past).check(7).unwrap_err();
        assert!(e.to_string().contains("time limit of 0 s"), "{e}");
        let tiny = Options {
            memory_limit: Some(1),
            ..Options::default()
        };
        if resident_bytes().is_some() {
            let mut l = Limiter::new(&tiny);
            l.memory_at -= MEMORY_EVERY;
            assert!(l.check(0).is_err());
            assert!(reserve(&tiny, 1 << 20, "it").is_err());
        }
        assert!(Limiter::new(&Options::default()).check(0).is_ok());
        assert!(reserve(&Options::default(), usize::MAX, "it").is_ok());
    }
}
