//! The state of each port of a gauge per channel (docs/streams.md, "A gauge per cable"), as
//! the source that assembles their readings keeps it: for the header of the app and the
//! status line of `stream`, which say which gauge is out.

use std::sync::{Arc, Mutex};
use time::OffsetDateTime;

/// What one gauge's port is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Link {
    /// Not heard from yet: samples wait for its first reading.
    Opening,
    /// Delivering readings: every sample has one of them.
    Live,
    /// Open, not polled, and nothing heard from it for longer than the silence timeout
    /// (`gauges::silence_after`): samples still wait for its next reading (none of its old
    /// ones is mixed with newer ones of the others).
    Silent {
        /// When it was last heard from.
        since: OffsetDateTime,
    },
    /// Unplugged, not openable, or reconnected without a reading yet: samples are made
    /// without it (and not estimated) until its next reading.
    Out {
        /// When it went out.
        since: OffsetDateTime,
        /// Whether the port is open again, its first reading not in yet.
        reconnected: bool,
    },
}

impl Link {
    /// Whether a sample waits for this port's reading (it is not out).
    pub fn waited_for(&self) -> bool {
        matches!(self, Link::Opening | Link::Live | Link::Silent { .. })
    }
}

/// One gauge's port and what it is doing.
#[derive(Debug, Clone, PartialEq)]
pub struct PortState {
    /// The channel it reads (`d2`).
    pub channel: String,
    /// The port's path.
    pub path: String,
    /// What it is doing.
    pub link: Link,
}

impl PortState {
    /// `d2 live`, `d2 opening`, `d2 silent since 14:05:09 UTC`, `d2 OUT since 14:05:09 UTC`
    /// (`, reconnected` once the port is open again before its first reading).
    pub fn describe(&self) -> String {
        match &self.link {
            Link::Opening => format!("{} opening", self.channel),
            Link::Live => format!("{} live", self.channel),
            Link::Silent { since } => format!("{} silent since {} UTC", self.channel, hms(*since)),
            Link::Out { since, reconnected } => format!(
                "{} OUT since {} UTC{}",
                self.channel,
                hms(*since),
                if *reconnected { ", reconnected" } else { "" }
            ),
        }
    }
}

/// `14:05:09` of `t` in UTC.
pub fn hms(t: OffsetDateTime) -> String {
    let t = t.to_offset(time::UtcOffset::UTC);
    format!("{:02}:{:02}:{:02}", t.hour(), t.minute(), t.second())
}

/// Every port's state, in the order of the profile's channels: `d1 live, d2 OUT since ...`.
pub fn describe_all(states: &[PortState]) -> String {
    states
        .iter()
        .map(PortState::describe)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The states of a source's ports, shared between the thread that keeps them and whoever
/// shows them.
#[derive(Debug, Clone, Default)]
pub struct PortBoard(Arc<Mutex<Vec<PortState>>>);

impl PortBoard {
    /// A board of `states`.
    pub fn new(states: Vec<PortState>) -> PortBoard {
        PortBoard(Arc::new(Mutex::new(states)))
    }

    /// The states now.
    pub fn states(&self) -> Vec<PortState> {
        self.0.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Sets port `k`'s link.
    pub fn set(&self, k: usize, link: Link) {
        if let Ok(mut states) = self.0.lock()
            && let Some(s) = states.get_mut(k)
        {
            s.link = link;
        }
    }
}
