//! Alerts: what an operator away from the screen for a while must see at a glance. Three
//! conditions, judged on every row the session keeps (and the stream's rate on every
//! sample of a device):
//! - a tension above the profile's `max_tension_n` (none without the key);
//! - more than [`POOR_SHARE`] of the last [`POOR_WINDOW`] fits poor or failed (judged once
//!   [`POOR_MIN_ROWS`] fits are in);
//! - the samples of the last second fewer than [`RATE_SHARE`] of the most the stream had in a
//!   second (once it had [`RATE_MIN_HZ`] or more; a replay's pace is the operator's and is
//!   not judged).
//!
//! An alert raised or over is reported once as a [`Change`] (the app logs it in the message
//! log); while it lasts it is in [`Alerts::active`] (the banner above the help bar).

use std::collections::VecDeque;

/// Fits judged for the poor-fit share.
pub const POOR_WINDOW: usize = 20;
/// The share of poor or failed fits among the last [`POOR_WINDOW`] above which they alert.
pub const POOR_SHARE: f64 = 0.25;
/// Fits needed before the share is judged.
pub const POOR_MIN_ROWS: usize = 10;
/// The share of the stream's best rate below which the rate alerts.
pub const RATE_SHARE: f64 = 0.5;
/// The least best rate judged \[1/s\]: slower streams are not judged.
pub const RATE_MIN_HZ: usize = 4;

/// What an alert is about (one of each at most is active).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlertKind {
    /// A tension above the profile's `max_tension_n`.
    Tension,
    /// Too many poor fits lately.
    PoorFits,
    /// The stream's rate fell.
    Rate,
}

/// An active alert, with the numbers that raised it.
#[derive(Debug, Clone, PartialEq)]
pub enum Alert {
    /// Cable `cable` (1-based) at `tension_n` above `max_n` \[N\].
    Tension {
        /// The cable, 1-based.
        cable: usize,
        /// Its tension \[N\].
        tension_n: f64,
        /// The profile's `max_tension_n` \[N\].
        max_n: f64,
    },
    /// `poor` of the last `of` fits poor or failed.
    PoorFits {
        /// Poor or failed fits.
        poor: usize,
        /// Fits judged.
        of: usize,
    },
    /// `now_hz` samples in the last second where the stream had `had_hz`.
    Rate {
        /// Samples in the last second.
        now_hz: usize,
        /// The most the stream had in a second.
        had_hz: usize,
    },
}

impl Alert {
    /// What it is about.
    pub fn kind(&self) -> AlertKind {
        match self {
            Alert::Tension { .. } => AlertKind::Tension,
            Alert::PoorFits { .. } => AlertKind::PoorFits,
            Alert::Rate { .. } => AlertKind::Rate,
        }
    }

    /// In words: `T2 12.40 N above max_tension_n 10 N`, `8 of the last 20 fits poor`,
    /// `rate 3/s, was 50/s`.
    pub fn text(&self) -> String {
        match self {
            Alert::Tension {
                cable,
                tension_n,
                max_n,
            } => format!("T{cable} {tension_n:.2} N above max_tension_n {max_n} N"),
            Alert::PoorFits { poor, of } => format!("{poor} of the last {of} fits poor"),
            Alert::Rate { now_hz, had_hz } => format!("rate {now_hz}/s, was {had_hz}/s"),
        }
    }
}

/// An alert raised, or one over.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// Newly raised.
    Raised(Alert),
    /// Over: the condition no longer holds.
    Over(AlertKind),
}

impl Change {
    /// The message-log entry: `ALERT T2 12.40 N above ...`, `alert over: tension back at or
    /// below max_tension_n`.
    pub fn text(&self) -> String {
        match self {
            Change::Raised(a) => format!("ALERT {}", a.text()),
            Change::Over(AlertKind::Tension) => {
                "alert over: every tension at or below max_tension_n".into()
            }
            Change::Over(AlertKind::PoorFits) => "alert over: the fits are good again".into(),
            Change::Over(AlertKind::Rate) => "alert over: the stream's rate is back".into(),
        }
    }
}

/// The alerts of a session.
#[derive(Debug, Clone, Default)]
pub struct Alerts {
    active: Vec<Alert>,
    /// The last fits: whether each was poor or failed.
    fits: VecDeque<bool>,
    /// The most samples the stream had in a second.
    best_hz: usize,
}

impl Alerts {
    /// The alerts active, in the order they were raised.
    pub fn active(&self) -> &[Alert] {
        &self.active
    }

    /// Forgets the session's fits, its rate and its alerts (a new session or source).
    pub fn reset(&mut self) {
        *self = Alerts::default();
    }

    /// Forgets the stream's best rate (a new source).
    pub fn reset_rate(&mut self) {
        self.best_hz = 0;
        self.set(AlertKind::Rate, None);
    }

    /// Judges a row: its `status` (`converged`, `poor fit`, `failed`, ...) and tensions
    /// \[N\] against `max_n` \[N\].
    pub fn on_row(
        &mut self,
        status: &str,
        tensions_n: Option<&[f64]>,
        max_n: Option<f64>,
    ) -> Vec<Change> {
        let mut changes = Vec::new();
        let poor = match status {
            "converged" => Some(false),
            "poor fit" | "failed" => Some(true),
            _ => None,
        };
        if let Some(poor) = poor {
            if self.fits.len() == POOR_WINDOW {
                self.fits.pop_front();
            }
            self.fits.push_back(poor);
            let n_poor = self.fits.iter().filter(|p| **p).count();
            let of = self.fits.len();
            let alert = (of >= POOR_MIN_ROWS && n_poor as f64 > POOR_SHARE * of as f64)
                .then_some(Alert::PoorFits { poor: n_poor, of });
            changes.extend(self.set(AlertKind::PoorFits, alert));
        }
        if let (Some(t), Some(max_n)) = (tensions_n, max_n) {
            let over = t
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite() && **v > max_n)
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(j, v)| Alert::Tension {
                    cable: j + 1,
                    tension_n: *v,
                    max_n,
                });
            changes.extend(self.set(AlertKind::Tension, over));
        }
        changes
    }

    /// Judges the stream's rate: `now_hz` samples in the last second.
    pub fn on_rate(&mut self, now_hz: usize) -> Vec<Change> {
        self.best_hz = self.best_hz.max(now_hz);
        let had_hz = self.best_hz;
        let alert = (had_hz >= RATE_MIN_HZ && (now_hz as f64) < RATE_SHARE * had_hz as f64)
            .then_some(Alert::Rate { now_hz, had_hz });
        self.set(AlertKind::Rate, alert).into_iter().collect()
    }

    /// Sets the alert of `kind` to `alert`; the change, if it was raised or is over (an
    /// active one whose numbers change is updated silently).
    fn set(&mut self, kind: AlertKind, alert: Option<Alert>) -> Option<Change> {
        let at = self.active.iter().position(|a| a.kind() == kind);
        match (at, alert) {
            (Some(k), Some(a)) => {
                self.active[k] = a;
                None
            }
            (Some(k), None) => {
                self.active.remove(k);
                Some(Change::Over(kind))
            }
            (None, Some(a)) => {
                self.active.push(a.clone());
                Some(Change::Raised(a))
            }
            (None, None) => None,
        }
    }
}
