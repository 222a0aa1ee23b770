//! The message line above the help bar: what the last action did, at a level.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warning,
    Error,
}

/// The line above the help bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub level: Level,
    pub text: String,
}

/// Messages kept for `m`.
pub const MESSAGES_KEPT: usize = 200;

/// The last [`MESSAGES_KEPT`] messages with the time each was said, oldest first.
#[derive(Debug, Clone, Default)]
pub struct MessageLog {
    entries: std::collections::VecDeque<(time::OffsetDateTime, Message)>,
}

impl MessageLog {
    pub fn push(&mut self, at: time::OffsetDateTime, message: Message) {
        if self.entries.len() == MESSAGES_KEPT {
            self.entries.pop_front();
        }
        self.entries.push_back((at, message));
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &(time::OffsetDateTime, Message)> {
        self.entries.iter()
    }
}
