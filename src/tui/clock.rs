//! Time for the app, injectable so that tests and snapshots are deterministic.

use std::cell::Cell;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// Wall-clock time for timestamps and a monotonic time for durations.
pub trait Clock {
    /// Now, for the log's timestamps and file names.
    fn now_utc(&self) -> OffsetDateTime;
    /// Time since an arbitrary fixed origin, for elapsed and solve times.
    fn monotonic(&self) -> Duration;
}

/// The real clock.
#[derive(Debug)]
pub struct SystemClock {
    origin: Instant,
}

impl SystemClock {
    /// The clock, its monotonic time from now.
    pub fn new() -> SystemClock {
        SystemClock {
            origin: Instant::now(),
        }
    }
}

impl Default for SystemClock {
    fn default() -> Self {
        SystemClock::new()
    }
}

impl Clock for SystemClock {
    fn now_utc(&self) -> OffsetDateTime {
        OffsetDateTime::now_utc()
    }

    fn monotonic(&self) -> Duration {
        self.origin.elapsed()
    }
}

/// A clock for tests: every `monotonic()` reading advances it by `step`, and the wall clock
/// is `start` plus the time elapsed so far. A solve between two readings takes one `step`.
#[derive(Debug)]
pub struct SteppingClock {
    start: OffsetDateTime,
    step: Duration,
    now: Cell<Duration>,
}

impl SteppingClock {
    /// A clock at `start` that advances by `step` at every monotonic reading.
    pub fn new(start: OffsetDateTime, step: Duration) -> SteppingClock {
        SteppingClock {
            start,
            step,
            now: Cell::new(Duration::ZERO),
        }
    }
}

impl Clock for SteppingClock {
    fn now_utc(&self) -> OffsetDateTime {
        self.start + self.now.get()
    }

    fn monotonic(&self) -> Duration {
        let now = self.now.get();
        self.now.set(now + self.step);
        now
    }
}
