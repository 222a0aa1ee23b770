//! A replay in the app: the recorded rows fed as they fall due (`crate::stream::replay`),
//! each re-estimated into the new session log with the recording's timestamp, note and applied
//! tensions kept (as `replay --headless` keeps them); `space` pauses the feeding, `.`/`,`
//! step one row, `[`/`]` seek by a tenth of the recording. A row reached again after seeking
//! back is shown, not logged again; rows a forward seek jumps over are not in the new log, and
//! the message log says which.

use super::super::live::Link;
use super::super::message::Level;
use super::App;
use crate::tui::message::count;
use std::time::{Duration, Instant};

impl App {
    /// Whether a replay runs (its keys work).
    pub fn replaying(&self) -> bool {
        self.live.as_ref().is_some_and(|l| l.replay().is_some())
    }

    /// How long until the replay's next row is due (None: no replay, paused or at its end).
    pub fn replay_wait(&self) -> Option<Duration> {
        let now = self.clock_now();
        self.live.as_ref()?.replay()?.until_due(now)
    }

    /// Feeds the replay's rows that are due, until `until` passes (None: every row due now).
    /// Returns how many were fed.
    pub fn feed_replay(&mut self, until: Option<Instant>) -> usize {
        let mut n = 0;
        while until.is_none_or(|t| Instant::now() < t) {
            let now = self.clock_now();
            let due = self
                .live
                .as_mut()
                .and_then(|l| l.replay.as_mut())
                .and_then(|r| r.due(now));
            if due.is_none() || !self.feed_next_row() {
                break;
            }
            n += 1;
        }
        n
    }

    /// `space` in a replay: no more rows are fed until it is pressed again.
    pub(super) fn toggle_replay_pause(&mut self) {
        let now = self.clock_now();
        let Some(replay) = self.live.as_mut().and_then(|l| l.replay.as_mut()) else {
            return;
        };
        let paused = replay.toggle_pause(now);
        let (k, n) = (replay.position(), replay.len());
        self.say(
            Level::Info,
            if paused {
                format!("replay paused at row {k} of {n}: . steps, [ ] seek, space resumes")
            } else {
                format!("replay resumed at row {k} of {n}")
            },
        );
    }

    /// `.` (one row on) and `,` (one row back): the replay pauses and shows that row.
    pub(super) fn step_replay(&mut self, rows: i64) {
        let now = self.clock_now();
        let Some(replay) = self.live.as_mut().and_then(|l| l.replay.as_mut()) else {
            self.say(
                Level::Info,
                "stepping needs a replay (cablescope replay LOG)",
            );
            return;
        };
        if !replay.paused() {
            replay.toggle_pause(now);
        }
        let target = replay.step_target(rows);
        if rows > 0 && replay.finished() {
            let n = replay.len();
            self.say(Level::Info, format!("the replay is at its last row ({n})"));
            return;
        }
        if rows < 0 && replay.position() <= 1 {
            self.say(Level::Info, "the replay is at its first row");
            return;
        }
        let jump = replay.jump_to(target, now);
        let n = replay.len();
        self.feed_next_row();
        // A row stepped back to is never logged: the new log only moves forward.
        let again = if rows < 0 {
            ", not logged (the new log only moves forward)"
        } else {
            ""
        };
        self.say(
            Level::Info,
            format!(
                "paused at row {} of {n}{again}: . , step, space resumes",
                jump.to
            ),
        );
    }

    /// `[` / `]`: seeks a tenth of the recording back or on and shows that row. Rows jumped
    /// over forward are never logged (said in the message log); rows shown again after a seek
    /// back are not logged again.
    pub(super) fn seek_replay(&mut self, tenths: i64) {
        let now = self.clock_now();
        let Some(replay) = self.live.as_mut().and_then(|l| l.replay.as_mut()) else {
            self.say(
                Level::Info,
                "seeking needs a replay (cablescope replay LOG)",
            );
            return;
        };
        let target = replay.seek_target(tenths);
        if target + 1 == replay.position() {
            let end = if tenths > 0 { "last" } else { "first" };
            self.say(Level::Info, format!("the replay is at its {end} row"));
            return;
        }
        let jump = replay.jump_to(target, now);
        let n = replay.len();
        let text = match &jump.skipped {
            Some(skipped) if skipped.start() == skipped.end() => format!(
                "seek to row {} of {n}: row {} skipped, not in the new log",
                jump.to,
                skipped.start()
            ),
            Some(skipped) => format!(
                "seek to row {} of {n}: rows {}-{} skipped, not in the new log",
                jump.to,
                skipped.start(),
                skipped.end()
            ),
            None if tenths < 0 => format!(
                "seek back to row {} of {n}: rows already logged are shown, not logged again",
                jump.to
            ),
            None => format!("seek to row {} of {n}", jump.to),
        };
        self.say(Level::Info, text);
        self.feed_next_row();
    }

    /// Estimates the replay's next row, logs it when the new log does not have it yet, shows
    /// it, and says so when it was the last. False when there is none.
    fn feed_next_row(&mut self) -> bool {
        let received = self.clock.now_utc();
        // The row is read (again, from the file) before the replay moves on to it.
        let recorded = {
            let Some(replay) = self.live.as_mut().and_then(|l| l.replay.as_mut()) else {
                return false;
            };
            let index = replay.position();
            match replay.row(index) {
                Some(Ok(row)) => row,
                Some(Err(why)) => {
                    // The file changed or went away under the replay: it pauses there, the
                    // new log keeps every row fed before.
                    replay.pause();
                    self.say(
                        Level::Error,
                        format!("replay paused before row {}: {why}", index + 1),
                    );
                    return false;
                }
                None => return false,
            }
        };
        let Some(live) = self.live.as_mut() else {
            return false;
        };
        let Some(replay) = live.replay.as_mut() else {
            return false;
        };
        let Some(fed) = replay.advance() else {
            return false;
        };
        let finished = replay.finished();
        let summary = (replay.len(), replay.logged(), replay.skipped());
        live.count_sample(received);
        if finished {
            live.set_link(Link::Ended);
        } else if *live.link() == Link::Ended {
            live.set_link(Link::Connected);
        }
        let row = live.pipeline.recorded_row(received, &recorded, fed.log);
        if fed.log {
            self.take_streamed_row(row, received);
        } else if let Some(estimate) = live.pipeline.estimate_of_last_row().cloned() {
            // In the new log already: shown again, not written again.
            self.show_streamed(estimate, received, true, &row);
        }
        if finished {
            let (n, logged, skipped) = summary;
            let text = match skipped {
                0 => format!(
                    "replay finished: {}, {logged} in the new log",
                    count(n, "row")
                ),
                s => format!(
                    "replay finished: {}, {logged} in the new log, {s} skipped by seeking",
                    count(n, "row")
                ),
            };
            self.say(Level::Info, text);
        }
        true
    }

    /// The app's monotonic time (the replay's pace).
    fn clock_now(&self) -> Duration {
        self.clock.monotonic()
    }
}
