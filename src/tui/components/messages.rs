//! The message log (`m`): the last messages with their times, scrolled up from the newest.

use super::super::app::App;
use super::super::keys::{DOWN, ESC, KeyRow, KeyTable, UP, char};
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

/// The log's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new(
            "↑/↓",
            "scroll",
            &[(UP, Command::Older), (DOWN, Command::Newer)],
        ),
        KeyRow::new(
            "m/Esc",
            "close",
            &[(char('m'), Command::Close), (ESC, Command::Close)],
        ),
    ],
    unlisted: &[
        (char('k'), Command::Older),
        (char('j'), Command::Newer),
        (char('q'), Command::Close),
    ],
};

/// The log scrolled up by `up` of `count` messages after `key` (None: closed).
pub fn key(up: usize, count: usize, key: KeyEvent) -> Option<usize> {
    match KEYS.command(key) {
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
    let (rect, block) = large_window(frame, area, &heading, " ↑/↓ scroll  m or Esc closes ");
    let inner = block.inner(rect);
    let width = usize::from(inner.width).max(1);
    // The newest `up` messages are scrolled off the bottom; the others fill from the bottom.
    let mut lines: Vec<Line> = Vec::new();
    for (at, m) in log.iter().rev().skip(up) {
        let time = at
            .to_offset(time::UtcOffset::UTC)
            .format(time::macros::format_description!(
                "[hour]:[minute]:[second]"
            ))
            .unwrap_or_default();
        let style = match m.level {
            Level::Info => Style::new(),
            Level::Warning => Style::new().fg(Color::Yellow),
            Level::Error => Style::new().fg(Color::Red).bold(),
        };
        let text = format!("{time}  {}", m.text);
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
        lines.push(Line::from("no messages yet").fg(Color::DarkGray));
    }
    frame.render_widget(Paragraph::new(lines).block(block), rect);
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
