//! Time for deadlines, which embedded-hal leaves to each platform.

/// Milliseconds since some start (wrapping), and a way to wait.
pub trait Clock {
    fn now_ms(&self) -> u32;
    /// Waits a little: until the next interrupt on a controller, briefly
    /// on a host.
    fn idle(&mut self) {}
}
