//! Inspecting the history while the display is paused (or no stream runs): a cursor on one
//! row (`←`/`→`) whose time, every cable's tension with its sd (or slack, pinned) and note are
//! read out below the chart, and a time window zoomed in about the cursor (`+`/`-`, halving
//! or doubling it); moving the cursor past the window's edge scrolls it. The state is the
//! history's own; the app keeps one and clears it when the display resumes.

use super::super::app::commands::Command;
use super::super::keys::{KeyRow, LEFT, RIGHT, char};
use crate::session::LogRow;

/// `←`/`→` move the history's cursor one estimate back or on, `+`/`-` halve or double its
/// time window (among the command keys, while paused; one row of the help).
pub const INSPECT_KEY: KeyRow<Command> = KeyRow::new(
    "←→ +-",
    "history cursor, zoom",
    &[
        (LEFT, Command::HistoryCursor(-1)),
        (RIGHT, Command::HistoryCursor(1)),
        (char('+'), Command::HistoryZoom(1)),
        (char('='), Command::HistoryZoom(1)),
        (char('-'), Command::HistoryZoom(-1)),
    ],
);

/// The most halvings of the time window.
pub const MAX_ZOOM: u32 = 12;

/// The cursor and the zoom.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Inspect {
    /// The row (an index into the session's rows, one with an estimate) under the cursor.
    pub cursor: Option<usize>,
    /// Halvings of the window: 0 shows the whole session.
    pub zoom: u32,
}

impl Inspect {
    /// Moves the cursor `by` estimates (rows with tensions) back or on; the first move puts
    /// it on the newest.
    pub fn step(&mut self, rows: &[LogRow], by: i64) {
        let estimated: Vec<usize> = (0..rows.len())
            .filter(|&i| rows[i].values.is_some())
            .collect();
        let Some(&newest) = estimated.last() else {
            self.cursor = None;
            return;
        };
        let Some(now) = self
            .cursor
            .and_then(|c| estimated.iter().position(|&i| i >= c))
        else {
            self.cursor = Some(newest);
            return;
        };
        let k = (now as i64 + by).clamp(0, estimated.len() as i64 - 1) as usize;
        self.cursor = Some(estimated[k]);
    }

    /// Zooms in (`by` > 0) or out; the cursor is put on the newest estimate if none is set.
    pub fn zoom(&mut self, rows: &[LogRow], by: i32) {
        if self.cursor.is_none() {
            self.step(rows, 0);
        }
        self.zoom = self.zoom.saturating_add_signed(by).min(MAX_ZOOM);
    }

    /// The row under the cursor, when it is one of `rows`.
    pub fn row<'a>(&self, rows: &'a [LogRow]) -> Option<&'a LogRow> {
        rows.get(self.cursor?).filter(|r| r.values.is_some())
    }

    /// The time window shown of a session from `t0` to `t1` \[s\]: the whole, or a part of
    /// it `1/2^zoom` as long, centred on the cursor's time and kept within the session.
    pub fn window(&self, rows: &[LogRow], (t0, t1): (f64, f64)) -> (f64, f64) {
        let span = (t1 - t0) / f64::from(1u32 << self.zoom.min(MAX_ZOOM));
        if self.zoom == 0 || span <= 0.0 {
            return (t0, t1);
        }
        let centre = self.row(rows).map_or(t1, |r| r.meta.elapsed_s);
        let start = (centre - span / 2.0).clamp(t0, t1 - span);
        (start, start + span)
    }
}

/// The readout of `row`: `t 12.500 s · T1 2.588 +- 0.438 · T2 pinned · T3 slack · note
/// 'weights on'` (`poor fit` before the note when the fit was poor).
pub fn readout(row: &LogRow) -> String {
    let mut parts = vec![format!("t {:.3} s", row.meta.elapsed_s)];
    if let Some(v) = &row.values {
        for (j, t) in v.tensions_n.iter().enumerate() {
            let n = j + 1;
            let text = if v.slack.contains(&n) {
                format!("T{n} slack")
            } else if v.pinned.contains(&n) {
                format!("T{n} pinned")
            } else {
                match v.tensions_sd_n.get(j).copied().flatten() {
                    Some(sd) => format!("T{n} {t:.3} +- {sd:.3}"),
                    None => format!("T{n} {t:.3}"),
                }
            };
            parts.push(text);
        }
    }
    if row.status != "converged" {
        parts.push(row.status.clone());
    }
    if !row.meta.note.is_empty() {
        parts.push(format!("note '{}'", row.meta.note));
    }
    parts.join(" · ")
}
