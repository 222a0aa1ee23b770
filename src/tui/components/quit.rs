//! The question before quitting (`q` with rows of the session that reached no file): quit
//! anyway, export them first, or stay.

use super::super::app::App;
use super::super::keys::{ESC, KeyRow, KeyTable, char};
use super::widgets::title;
use super::window::centered;
use crate::tui::message::count;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// What a key answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuitAction {
    /// No answer: the question stays.
    Open,
    /// Quit, losing the rows no file has.
    Quit,
    /// Export the rows first.
    Export,
    /// Do not quit.
    Stay,
}

/// The question's keys.
pub const KEYS: KeyTable<QuitAction> = KeyTable {
    shown: &[
        KeyRow::new("y", "quit, losing them", &[(char('y'), QuitAction::Quit)]),
        KeyRow::new("e", "export first", &[(char('e'), QuitAction::Export)]),
        KeyRow::new("Esc", "stay", &[(ESC, QuitAction::Stay)]),
    ],
    unlisted: &[(char('q'), QuitAction::Quit), (char('n'), QuitAction::Stay)],
};

/// The answer `key` gives.
pub fn key(key: KeyEvent) -> QuitAction {
    KEYS.command(key).unwrap_or(QuitAction::Open)
}

/// `q` with rows that reached no file.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let rect = centered(area, 64, 7);
    frame.render_widget(Clear, rect);
    let block = Block::bordered().title(title("Quit?"));
    let unsaved = app.unsaved_rows();
    let since = match app.exported() {
        (n, Some(path)) if n > 0 => format!(
            " (the {} before {} exported to {})",
            count(n, "row"),
            if n == 1 { "was" } else { "were" },
            path.display()
        ),
        _ => String::new(),
    };
    let lines = vec![
        Line::from(format!(
            "{} of this session {} in memory only: the log was not written{since}.",
            count(unsaved, "row"),
            if unsaved == 1 { "is" } else { "are" }
        ))
        .fg(Color::Yellow),
        Line::from(""),
        Line::from("y quits and loses them · e exports them first · Esc stays"),
    ];
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: true })
            .block(block),
        rect,
    );
}
