//! The question before a tare far from rest (`z` or `Z` while the estimate on screen has a
//! cable clearly pulling): tare anyway, or keep the zero in force. Far from rest is the
//! model's judgement, not a threshold of the readings: see [`far_from_rest`].

use super::super::keys::{ESC, KeyRow, KeyTable, char};
use super::widgets::title;
use super::window::centered;
use crate::estimate::Estimate;
use crate::session::TareKind;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph, Wrap};

/// A tension this many sd above zero is clearly nonzero (two-sided 95 %).
pub const CLEARLY_PULLING_SD: f64 = 1.96;

/// What a key answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TareAnswer {
    /// No answer: the question stays.
    Open,
    /// Tare anyway.
    Tare,
    /// Keep the zero in force.
    Keep,
}

/// The question's keys.
pub const KEYS: KeyTable<TareAnswer> = KeyTable {
    shown: &[
        KeyRow::new("y", "tare anyway", &[(char('y'), TareAnswer::Tare)]),
        KeyRow::new(
            "n/Esc",
            "keep the zero",
            &[(char('n'), TareAnswer::Keep), (ESC, TareAnswer::Keep)],
        ),
    ],
    unlisted: &[],
};

/// The answer `key` gives.
pub fn key(key: KeyEvent) -> TareAnswer {
    KEYS.command(key).unwrap_or(TareAnswer::Open)
}

/// Why `estimate` is far from rest, when it is: each cable that pulls (neither slack nor
/// pinned) with a tension more than [`CLEARLY_PULLING_SD`] sd above zero, `T1 is 2.61 +-
/// 0.26 N`. A cable without an sd is not judged.
pub fn far_from_rest(estimate: &Estimate) -> Option<String> {
    let pulling: Vec<String> = (0..estimate.tensions_n.len())
        .filter(|j| !estimate.slack.contains(j) && !estimate.pinned.contains(j))
        .filter_map(|j| {
            let t = estimate.tensions_n[j];
            let sd = estimate.tensions_sd_n.get(j).copied().flatten()?;
            (t.is_finite() && sd.is_finite() && t > 0.0 && t > CLEARLY_PULLING_SD * sd)
                .then(|| format!("T{} is {t:.2} +- {sd:.2} N", j + 1))
        })
        .collect();
    (!pulling.is_empty()).then(|| pulling.join(", "))
}

/// The question's text: what the tare takes the robot for, and why it is not so.
pub fn question(kind: TareKind, why: &str) -> String {
    let stands_for = match kind {
        TareKind::Unloaded => "hanging unloaded",
        TareKind::Straight => "held straight with no cable pulling",
    };
    format!(
        "{}? {why}, more than {CLEARLY_PULLING_SD} sd above 0: the robot is not at rest, yet the tare takes it as {stands_for}. y tares anyway, n keeps the zero",
        kind.label()
    )
}

/// The question in a window over the screen.
pub fn draw(frame: &mut Frame, area: Rect, kind: TareKind, why: &str) {
    let rect = centered(area, 64, 9);
    frame.render_widget(Clear, rect);
    let block = Block::bordered().title(title("Tare?"));
    let lines = vec![
        Line::from(question(kind, why)).fg(Color::Yellow),
        Line::from(""),
        Line::from("y tares anyway · n or Esc keeps the zero"),
    ];
    frame.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: true }).block(block),
        rect,
    );
}
