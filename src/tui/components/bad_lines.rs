//! The bad-lines list (`w`): the stream's last bad lines and where every one is written.

use super::super::app::App;
use super::super::keys::{ESC, KeyRow, KeyTable, char};
use super::help::HelpAction;
use super::widgets::title;
use super::window::centered;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// The help's keys (`w` closes the list too).
pub const KEYS: KeyTable<HelpAction> = KeyTable {
    shown: &[
        KeyRow::new("q", "quit", &[(char('q'), HelpAction::Quit)]),
        KeyRow::new(
            "?/Esc",
            "close",
            &[(char('?'), HelpAction::Close), (ESC, HelpAction::Close)],
        ),
    ],
    unlisted: &[(char('w'), HelpAction::Close)],
};

/// The list's answer to `key`.
pub fn key(key: KeyEvent) -> HelpAction {
    KEYS.command(key).unwrap_or(HelpAction::Stay)
}

/// `w`: the last bad lines of the stream and where all of them are written.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let rect = centered(area, 76, 10);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Bad lines"))
        .title_bottom(Line::from(" w or Esc closes ").right_aligned());
    let mut lines: Vec<Line> = Vec::new();
    match app.live() {
        None => lines.push(Line::from(
            "no stream: start with --demo or --port, or press s",
        )),
        Some(live) => {
            let file = live
                .errors_log_path()
                .map_or_else(|| "none yet".to_string(), |p| p.display().to_string());
            lines.push(
                Line::from(format!("{} bad lines; every one is in", live.bad_lines()))
                    .fg(Color::Gray),
            );
            lines.push(Line::from(file).fg(Color::Gray));
            if let Some(e) = live.errors_log_error() {
                lines.push(Line::from(format!("NOT WRITTEN: {e}")).fg(Color::Red));
            }
            lines.extend(
                live.recent_bad()
                    .map(|b| Line::from(format!("line {}: {}", b.line_no, b.error))),
            );
        }
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
}
