//! The message line above the help bar: what the last action did, at a level.

/// How much a message matters: its colour on the message line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// What an action did.
    Info,
    /// Something the operator should look at.
    Warning,
    /// Something failed.
    Error,
}

/// The line above the help bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// How much it matters.
    pub level: Level,
    /// The message, one line.
    pub text: String,
}

/// `n` and `word`, plural but for one: `1 row`, `2 rows`, `0 rows`.
pub fn count(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// Messages kept for `m`.
pub const MESSAGES_KEPT: usize = 200;

/// The last [`MESSAGES_KEPT`] messages with the time each was said, oldest first.
#[derive(Debug, Clone, Default)]
pub struct MessageLog {
    entries: std::collections::VecDeque<(time::OffsetDateTime, Message)>,
}

impl MessageLog {
    /// Keeps `message`, said at `at` (the oldest goes past [`MESSAGES_KEPT`]).
    pub fn push(&mut self, at: time::OffsetDateTime, message: Message) {
        if self.entries.len() == MESSAGES_KEPT {
            self.entries.pop_front();
        }
        self.entries.push_back((at, message));
    }

    /// Messages kept.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is no message.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The messages, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &(time::OffsetDateTime, Message)> {
        self.entries.iter()
    }
}
