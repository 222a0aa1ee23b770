//! The bottom lines: the fit's reason and the last message, wrapped into the rows the layout
//! gives them (ending in `…` when cut: `m` shows the message whole), and the help bar of the
//! focused component.

use super::super::app::App;
use super::super::app::commands::Command;
use super::super::keys::KeyHint;
use super::super::keys::{ESC, Key};
use super::super::message::Level;
use super::alert_banner;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// Esc outside the fields clears the message line (a command key the help does not name).
pub const CLEAR_KEY: (Key, Command) = (ESC, Command::ClearMessage);

/// Draws the message lines into `area`: the alert banner first (`alert_banner`), then the
/// fit's reason and the last message, wrapped at its width into its rows; the last row ends
/// in `…` when the text goes on.
pub fn draw_message(frame: &mut Frame, area: Rect, app: &App) {
    let width = usize::from(area.width).saturating_sub(1).max(1);
    let banner = alert_banner::text(app).map(|t| (Level::Error, t));
    let has_banner = banner.is_some();
    let mut rows: Vec<(Style, String)> = banner
        .into_iter()
        .chain(app.message_lines().into_iter().flatten())
        .enumerate()
        .flat_map(|(k, (level, text))| {
            let style = match level {
                _ if k == 0 && has_banner => alert_banner::style(),
                Level::Info => Style::new().fg(Color::Gray),
                Level::Warning => Style::new().fg(Color::Yellow),
                Level::Error => Style::new().fg(Color::Red).bold(),
            };
            wrap(&text, width).into_iter().map(move |row| (style, row))
        })
        .collect();
    let room = usize::from(area.height);
    // One row for the banner and a message: both on it, the banner in at most half of it.
    if room == 1 && has_banner && rows.len() > 1 {
        let banner = cut(&rows[0].1, width / 2);
        let rest = width.saturating_sub(banner.chars().count() + 1);
        let message = rows.iter().skip(1).find(|(style, _)| *style != rows[0].0);
        let mut spans = vec![Span::styled(format!(" {banner}"), alert_banner::style())];
        if let Some((style, text)) = message {
            spans.push(Span::styled(format!(" {}", cut(text, rest)), *style));
        }
        frame.render_widget(Paragraph::new(Line::from(spans)), area);
        return;
    }
    if rows.len() > room {
        rows.truncate(room);
        if let Some((_, last)) = rows.last_mut() {
            let kept: String = last.chars().take(width.saturating_sub(1)).collect();
            *last = format!("{kept}…");
        }
    }
    let lines: Vec<Line> = rows
        .into_iter()
        .map(|(style, row)| Line::from(Span::styled(format!(" {row}"), style)))
        .collect();
    frame.render_widget(Paragraph::new(lines), area);
}

/// `text` in at most `width` characters, ending in `…` when cut.
fn cut(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return text.to_string();
    }
    let kept: String = text.chars().take(width.saturating_sub(1)).collect();
    format!("{kept}…")
}

/// `text` in rows of at most `width` characters, broken between words (a word longer than a
/// row across rows).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut rows = vec![String::new()];
    for word in text.split(' ') {
        let mut word: Vec<char> = word.chars().collect();
        while let Some(row) = rows.last_mut() {
            let used = row.chars().count();
            let gap = usize::from(used > 0);
            if used + gap + word.len() <= width {
                if gap == 1 {
                    row.push(' ');
                }
                row.extend(word.iter());
                break;
            }
            if used == 0 {
                // Longer than a row: as much as fits, the rest on the next.
                row.extend(word.iter().take(width));
                word.drain(..width.min(word.len()));
            }
            rows.push(String::new());
        }
    }
    rows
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
