//! The bottom lines: the fit's reason and the last message, wrapped, and the help bar of the
//! focused component.

use super::super::app::App;
use super::super::app::commands::Command;
use super::super::keys::KeyHint;
use super::super::keys::{ESC, Key};
use super::super::message::Level;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// Esc outside the fields clears the message line (a command key the help does not name).
pub const CLEAR_KEY: (Key, Command) = (ESC, Command::ClearMessage);

/// Draws the message lines into `area`: the fit's reason and the last message, wrapped.
pub fn draw_message(frame: &mut Frame, area: Rect, app: &App) {
    let lines: Vec<Line> = app
        .message_lines()
        .into_iter()
        .flatten()
        .map(|(level, text)| {
            let style = match level {
                Level::Info => Style::new().fg(Color::Gray),
                Level::Warning => Style::new().fg(Color::Yellow),
                Level::Error => Style::new().fg(Color::Red).bold(),
            };
            Line::from(Span::styled(format!(" {text}"), style))
        })
        .collect();
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), area);
}

/// As many of the component's keys as fit, in order, and always its last one.
pub fn draw_help_bar(frame: &mut Frame, area: Rect, app: &App) {
    let keys = app.active_keys();
    let keys = keys.as_slice();
    let width = |k: &KeyHint| k.key.chars().count() + k.action.chars().count() + 3;
    let Some((last, rest)) = keys.split_last() else {
        return;
    };
    let mut room = usize::from(area.width).saturating_sub(1 + width(last));
    let mut shown: Vec<&KeyHint> = Vec::new();
    for k in rest {
        if width(k) > room {
            break;
        }
        room -= width(k);
        shown.push(k);
    }
    shown.push(last);
    let mut spans = vec![Span::raw(" ")];
    for k in shown {
        spans.push(Span::styled(
            k.key,
            Style::new().fg(Color::Black).bg(Color::Gray),
        ));
        spans.push(Span::raw(format!(" {}  ", k.action)));
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}
