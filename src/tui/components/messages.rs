//! The message log (`m`): the last messages with their times, scrolled up from the newest.

use super::super::app::App;
use super::super::keys::KeyTable;
use super::super::message::{Level, MESSAGES_KEPT};
use super::window::large_window;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// What a key of the log does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Scroll up to older messages.
    Older,
    /// Scroll down to newer messages.
    Newer,
    /// Close the log.
    Close,
}

/// The keys of a scrolled log closed by `close` (shown as `shown`, with Esc) or q.
macro_rules! log_keys {
    ($close:literal, $shown:literal) => {
        KeyTable {
            shown: &[
                $crate::tui::keys::KeyRow::new(
                    "↑/↓",
                    "scroll",
                    &[
                        ($crate::tui::keys::UP, Command::Older),
                        ($crate::tui::keys::DOWN, Command::Newer),
                    ],
                ),
                $crate::tui::keys::KeyRow::new(
                    $shown,
                    "close",
                    &[
                        ($crate::tui::keys::char($close), Command::Close),
                        ($crate::tui::keys::ESC, Command::Close),
                    ],
                ),
            ],
            unlisted: &[
                ($crate::tui::keys::char('k'), Command::Older),
                ($crate::tui::keys::char('j'), Command::Newer),
                ($crate::tui::keys::char('q'), Command::Close),
            ],
        }
    };
}
pub(crate) use log_keys;

/// The log's keys.
pub const KEYS: KeyTable<Command> = log_keys!('m', "m/Esc");

/// The log scrolled up by `up` of `count` messages after `key` (None: closed).
pub fn key(up: usize, count: usize, key: KeyEvent) -> Option<usize> {
    scroll(up, count, KEYS.command(key))
}

/// A log scrolled up by `up` of `count` entries after `command` (None: closed; no command:
/// as it was): what the message log and the line monitor share.
pub fn scroll(up: usize, count: usize, command: Option<Command>) -> Option<usize> {
    match command {
        None => Some(up),
        Some(Command::Older) => Some((up + 1).min(count.saturating_sub(1))),
        Some(Command::Newer) => Some(up.saturating_sub(1)),
        Some(Command::Close) => None,
    }
}

/// `m`: the last messages with their times, the newest at the bottom, wrapped.
pub fn draw(frame: &mut Frame, area: Rect, app: &App, up: usize) {
    let log = app.messages();
    let heading = format!("Messages ({} of the last {MESSAGES_KEPT})", log.len());
    let entries = log.iter().rev().map(|(at, m)| {
        let style = match m.level {
            Level::Info => Style::new(),
            Level::Warning => Style::new().fg(Color::Yellow),
            Level::Error => Style::new().fg(Color::Red).bold(),
        };
        (format!("{}  {}", clock(*at), m.text), style)
    });
    let window = LogWindow {
        heading: &heading,
        hint: " ↑/↓ scroll  m or Esc closes ",
        empty: "no messages yet",
    };
    window.draw(frame, area, entries, up);
}

/// `14:05:09`, UTC.
fn clock(at: time::OffsetDateTime) -> String {
    at.to_offset(time::UtcOffset::UTC)
        .format(time::macros::format_description!(
            "[hour]:[minute]:[second]"
        ))
        .unwrap_or_default()
}

/// A large window of log entries, the newest at the bottom, wrapped, scrolled up by a number
/// of entries: the message log's and the line monitor's.
pub struct LogWindow<'a> {
    /// The title.
    pub heading: &'a str,
    /// The keys, at the bottom right.
    pub hint: &'static str,
    /// What it says with no entry.
    pub empty: &'a str,
}

impl LogWindow<'_> {
    /// Draws `entries` (text and style, the newest first) with the newest `up` scrolled off
    /// the bottom.
    pub fn draw(
        &self,
        frame: &mut Frame,
        area: Rect,
        entries: impl Iterator<Item = (String, Style)>,
        up: usize,
    ) {
        let (rect, block) = large_window(frame, area, self.heading, self.hint);
        let inner = block.inner(rect);
        let width = usize::from(inner.width).max(1);
        // The newest `up` entries are scrolled off the bottom; the others fill from the bottom.
        let mut lines: Vec<Line> = Vec::new();
        for (text, style) in entries.skip(up) {
            let mut rows: Vec<Line> = wrap(&text, width)
                .into_iter()
                .map(|r| Line::from(Span::styled(r, style)))
                .collect();
            rows.reverse();
            lines.extend(rows);
            if lines.len() >= usize::from(inner.height) {
                break;
            }
        }
        lines.truncate(usize::from(inner.height));
        lines.reverse();
        if lines.is_empty() {
            lines.push(Line::from(self.empty.to_string()).fg(Color::DarkGray));
        }
        frame.render_widget(Paragraph::new(lines).block(block), rect);
    }
}

/// `text` in lines of at most `width` characters, broken at spaces where one is near.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let needed = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if needed > width && !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
        while line.chars().count() > width {
            let head: String = line.chars().take(width).collect();
            line = line.chars().skip(width).collect();
            lines.push(head);
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}
