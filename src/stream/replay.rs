//! Replay of a recorded session log as a live source for the app: which recorded row is due
//! at the chosen speed, pause, step and seek, and which rows go to the new log. No thread
//! and no clock of its own: the caller says what time it is (a monotonic [`Duration`]) and
//! feeds the rows it is given. (`replay --headless` re-estimates a log as a batch instead.)
//!
//! The new log only moves forward: a row is logged the first time the replay reaches it
//! beyond every row logged or skipped before, so no recorded row is ever written twice.
//! Seeking forward skips the rows in between (they are not in the new log; [`Jump::skipped`]
//! names them for the operator); seeking or stepping back shows old rows again without
//! logging them again, until the replay passes the furthest row it reached.

use crate::session::{RecordedRow, Recording};
use std::ops::RangeInclusive;
use std::time::Duration;

/// A recorded log being replayed.
#[derive(Debug)]
pub struct Replay {
    rows: Recording,
    speed: f64,
    /// The index of the next row to feed.
    next: usize,
    /// Rows before this index are in the new log or were skipped by a seek.
    reached: usize,
    logged: usize,
    skipped: usize,
    paused: bool,
    /// When the next row was due: (monotonic time, its recorded elapsed seconds).
    anchor: Option<(Duration, f64)>,
}

/// A row to feed: its index and whether it goes to the new log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fed {
    /// The row's index in the recording, 0-based.
    pub index: usize,
    /// False when the row is in the new log already (shown again after seeking back).
    pub log: bool,
}

/// Where a seek or step went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Jump {
    /// The row now shown, 1-based.
    pub to: usize,
    /// Rows skipped by a forward seek (1-based, inclusive): never in the new log.
    pub skipped: Option<RangeInclusive<usize>>,
}

impl Replay {
    /// The rows of `recording`, paced at `speed` times the recorded pace (1 when `speed` is
    /// not a positive number).
    pub fn new(recording: Recording, speed: f64) -> Replay {
        Replay {
            rows: recording,
            speed: if speed.is_finite() && speed > 0.0 {
                speed
            } else {
                1.0
            },
            next: 0,
            reached: 0,
            logged: 0,
            skipped: 0,
            paused: false,
            anchor: None,
        }
    }

    /// Rows in the recording (N of `row k of N`).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the recording has no row.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The row shown last, 1-based (k of `row k of N`; 0 before the first).
    pub fn position(&self) -> usize {
        self.next
    }

    /// Row `index` as recorded (None past the end; an error when the file cannot give it
    /// again, see [`Recording::row`]).
    pub fn row(
        &mut self,
        index: usize,
    ) -> Option<Result<RecordedRow, crate::session::input::FileError>> {
        self.rows.row(index)
    }

    /// Rows written to the new log so far.
    pub fn logged(&self) -> usize {
        self.logged
    }

    /// Rows skipped by forward seeks (never in the new log).
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// Whether the replay is paused (`space`).
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Whether every row has been fed (the last one shown).
    pub fn finished(&self) -> bool {
        self.next >= self.rows.len()
    }

    /// The next row when it is due at `now` (never while paused). The first call starts the
    /// pace: the first row is due at once.
    pub fn due(&mut self, now: Duration) -> Option<usize> {
        if self.paused || self.finished() {
            return None;
        }
        let t = self.rows.elapsed(self.next);
        let (at, t0) = *self.anchor.get_or_insert((now, t));
        let wait = Duration::from_secs_f64(((t - t0) / self.speed).clamp(0.0, 1e9));
        (now >= at + wait).then_some(self.next)
    }

    /// Time until the next row is due at `now` (None while paused or at the end).
    pub fn until_due(&self, now: Duration) -> Option<Duration> {
        if self.paused || self.finished() {
            return None;
        }
        let Some((at, t0)) = self.anchor else {
            return Some(Duration::ZERO);
        };
        let t = self.rows.elapsed(self.next);
        let wait = Duration::from_secs_f64(((t - t0) / self.speed).clamp(0.0, 1e9));
        Some((at + wait).saturating_sub(now))
    }

    /// Takes the next row: the caller estimates it and logs it when [`Fed::log`] says so.
    pub fn advance(&mut self) -> Option<Fed> {
        if self.finished() {
            return None;
        }
        let index = self.next;
        let log = index >= self.reached;
        if log {
            self.reached = index + 1;
            self.logged += 1;
        }
        self.next += 1;
        Some(Fed { index, log })
    }

    /// `space`: pauses (no row is due), or resumes with the next row due at `now`.
    pub fn toggle_pause(&mut self, now: Duration) -> bool {
        self.paused = !self.paused;
        if !self.paused {
            self.reanchor(now);
        }
        self.paused
    }

    /// Pauses (as `space` does), e.g. when the next row cannot be read.
    pub fn pause(&mut self) {
        self.paused = true;
    }

    /// Moves so that the row at `index` (clamped to the recording) is the next to feed, due
    /// at `now`; says what a forward move skipped.
    pub fn jump_to(&mut self, index: usize, now: Duration) -> Jump {
        let index = index.min(self.rows.len().saturating_sub(1));
        let from = self.next.max(self.reached);
        let skipped = (index > from).then(|| {
            self.skipped += index - from;
            self.reached = index;
            from + 1..=index
        });
        self.next = index;
        self.reanchor(now);
        Jump {
            to: index + 1,
            skipped,
        }
    }

    /// The index `tenths` tenths of the recording away from the row shown (`[` is -1, `]`
    /// is +1), at least one row, within the recording.
    pub fn seek_target(&self, tenths: i64) -> usize {
        let n = self.rows.len() as i64;
        let step = ((n + 5) / 10).max(1);
        let shown = self.next as i64 - 1;
        (shown + tenths * step).clamp(0, (n - 1).max(0)) as usize
    }

    /// The row shown last's index, moved by `rows` (a step), within the recording.
    pub fn step_target(&self, rows: i64) -> usize {
        let n = self.rows.len() as i64;
        (self.next as i64 - 1 + rows).clamp(0, (n - 1).max(0)) as usize
    }

    fn reanchor(&mut self, now: Duration) {
        self.anchor = (self.next < self.rows.len()).then(|| (now, self.rows.elapsed(self.next)));
    }
}
