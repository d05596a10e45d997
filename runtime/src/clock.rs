//! Time for deadlines, which embedded-hal leaves to each platform.

/// Milliseconds since some start (wrapping), and a way to wait.
pub trait Clock {
    fn now_ms(&self) -> u32;
    /// Waits a little: until the next interrupt on a controller, briefly
    /// on a host.
    fn idle(&mut self) {}
}

/// A clock shared by reference (a rig lent the controller's clock for one
/// run); idling through a shared reference does not wait.
impl<K: Clock + ?Sized> Clock for &K {
    fn now_ms(&self) -> u32 {
        (**self).now_ms()
    }
}

/// A host's clock (feature `std`): milliseconds since it was started;
/// idling sleeps 200 µs.
#[cfg(feature = "std")]
#[derive(Clone, Copy, Debug)]
pub struct HostClock(std::time::Instant);

#[cfg(feature = "std")]
impl HostClock {
    pub fn start() -> Self {
        HostClock(std::time::Instant::now())
    }
}

#[cfg(feature = "std")]
impl Clock for HostClock {
    fn now_ms(&self) -> u32 {
        self.0.elapsed().as_millis() as u32
    }
    fn idle(&mut self) {
        std::thread::sleep(core::time::Duration::from_micros(200));
    }
}
