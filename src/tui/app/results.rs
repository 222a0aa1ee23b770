//! The results list (`r`): an old row of the session brought back into every pane.

use super::super::message::Level;
use super::{App, Shown};
use crate::estimate::SlackChoice;

impl App {
    /// The number of the session row at `newest_first` (0: the newest) in the list, counted
    /// from the session's first row.
    pub fn row_number(&self, newest_first: usize) -> Option<usize> {
        let k = self.rows.len().checked_sub(newest_first + 1)?;
        Some(self.rows_dropped + k + 1)
    }

    /// Shows the row at `newest_first` in the panes: its reading estimated again with the
    /// slack cables it had (the estimate is the logged one), marked as an old row. A stream
    /// is paused so that it stays on screen.
    pub(super) fn show_old_row(&mut self, newest_first: usize) {
        let (Some(number), Some(k)) = (
            self.row_number(newest_first),
            self.rows.len().checked_sub(newest_first + 1),
        ) else {
            return;
        };
        let row = &self.rows[k];
        let Some(values) = &row.values else {
            self.say(
                Level::Warning,
                format!("row {number} has no estimate ({})", row.status),
            );
            return;
        };
        let slack = SlackChoice::Fixed(values.slack.iter().map(|j| j - 1).collect());
        let at = row.meta.timestamp;
        let applied_n = row.meta.applied_n.clone();
        match self.estimator.estimate(&row.meta.measured_mm, &slack, None) {
            Ok(estimate) => {
                if self.live.is_some() && !self.paused {
                    self.paused = true;
                    self.held = self.last.take();
                }
                self.last = Some(Shown {
                    solve: estimate.elapsed,
                    estimate,
                    at,
                    logged: true,
                    streamed: false,
                    applied_n,
                    old_row: Some(number),
                    filtered: None,
                    filtered_shape: None,
                });
                let resume = if self.live.is_some() {
                    "; space resumes the stream"
                } else {
                    ""
                };
                self.say(
                    Level::Info,
                    format!("showing row {number}, an old row of this session{resume}"),
                );
            }
            Err(e) => self.say(Level::Error, format!("row {number}: {e}")),
        }
    }
}
