//! The results list (`r`): the session's rows, newest first; Enter brings the highlighted
//! one back into every pane.

use super::super::app::App;
use super::super::keys::{DOWN, ENTER, ESC, KeyRow, KeyTable, PAGE_DOWN, PAGE_UP, UP, char};
use super::window::large_window;
use crate::tui::message::count;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{List, ListItem, ListState, Paragraph};

/// What a key of the list does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// The row above (newer).
    Up,
    /// The row below (older).
    Down,
    /// Ten rows up (newer).
    PageUp,
    /// Ten rows down (older).
    PageDown,
    /// `Enter`: show the highlighted row in the panes.
    Show,
    /// Close the list.
    Close,
}

/// What a key did to the list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResultsAction {
    /// The list stays open with this row highlighted (0: the newest).
    Highlight(usize),
    /// Show this row in the panes.
    Show(usize),
    /// Close the list.
    Close,
}

/// The list's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new(
            "↑/↓ PgUp/PgDn",
            "choose",
            &[
                (UP, Command::Up),
                (DOWN, Command::Down),
                (PAGE_UP, Command::PageUp),
                (PAGE_DOWN, Command::PageDown),
            ],
        ),
        KeyRow::new("Enter", "show in the panes", &[(ENTER, Command::Show)]),
        KeyRow::new(
            "r/Esc",
            "close",
            &[(char('r'), Command::Close), (ESC, Command::Close)],
        ),
    ],
    unlisted: &[
        (char('k'), Command::Up),
        (char('j'), Command::Down),
        (char('q'), Command::Close),
    ],
};

/// The list of `rows` rows with row `selected` highlighted, after `key`.
pub fn key(selected: usize, rows: usize, key: KeyEvent) -> ResultsAction {
    let last = rows.saturating_sub(1);
    match KEYS.command(key) {
        None => ResultsAction::Highlight(selected),
        Some(Command::Up) => ResultsAction::Highlight(selected.saturating_sub(1)),
        Some(Command::Down) => ResultsAction::Highlight((selected + 1).min(last)),
        Some(Command::PageUp) => ResultsAction::Highlight(selected.saturating_sub(10)),
        Some(Command::PageDown) => ResultsAction::Highlight((selected + 10).min(last)),
        Some(Command::Show) => ResultsAction::Show(selected),
        Some(Command::Close) => ResultsAction::Close,
    }
}

/// `r`: the session's rows, newest first, the highlighted one kept in view.
pub fn draw(frame: &mut Frame, area: Rect, app: &App, selected: usize) {
    let rows = app.rows();
    let heading = format!("Results ({}, newest first)", count(rows.len(), "row"));
    let (rect, block) = large_window(frame, area, &heading, " Enter shows it  r or Esc closes ");
    let items: Vec<ListItem> = rows
        .iter()
        .rev()
        .enumerate()
        .map(|(k, r)| {
            let number = app.row_number(k).unwrap_or(0);
            let time = r
                .meta
                .timestamp
                .to_offset(time::UtcOffset::UTC)
                .format(time::macros::format_description!(
                    "[hour]:[minute]:[second]"
                ))
                .unwrap_or_default();
            let tensions = r.values.as_ref().map_or_else(
                || "-".to_string(),
                |v| {
                    v.tensions_n
                        .iter()
                        .map(|t| format!("{t:.3}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                },
            );
            let style = match r.status.as_str() {
                "converged" => Style::new(),
                "poor fit" => Style::new().fg(Color::Yellow),
                _ => Style::new().fg(Color::Red),
            };
            let mut spans = vec![
                Span::raw(format!("{number:>6}  {time}  ")),
                Span::styled(format!("{:<10} ", r.status), style),
                Span::raw(format!("T {tensions}")),
            ];
            if !r.meta.note.is_empty() {
                spans.push(Span::styled(
                    format!("  {}", r.meta.note),
                    Style::new().fg(Color::Cyan),
                ));
            }
            ListItem::new(Line::from(spans))
        })
        .collect();
    if items.is_empty() {
        let text = Paragraph::new("no rows in this session yet").fg(Color::DarkGray);
        frame.render_widget(text.block(block), rect);
        return;
    }
    let widget = List::new(items)
        .block(block)
        .highlight_style(Style::new().bold().reversed());
    let mut state = ListState::default().with_selected(Some(selected));
    frame.render_stateful_widget(widget, rect, &mut state);
}
