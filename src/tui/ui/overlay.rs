//! Windows over the main screen: the help, the profile and slack pickers, the export prompt.

use super::super::app::{App, COMMAND_KEYS, Mode};
use super::super::export::{self, ExportPrompt};
use super::super::fields;
use super::super::keys::KeyHint;
use super::super::picker::{self, Picker};
use super::title;
use crate::io::ExportFilter;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Position, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, List, ListItem, ListState, Paragraph};

pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    match app.mode() {
        Mode::Normal => {}
        Mode::Help => help(frame, area),
        Mode::Profiles(p) => list(frame, area, p),
        Mode::Slack(p) => list(frame, area, p),
        Mode::Export(prompt) => export_prompt(frame, area, prompt),
    }
}

/// A `width` x `height` rectangle in the middle of `area`, never larger than it.
fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

fn key_lines(heading: &'static str, keys: &'static [KeyHint]) -> Vec<Line<'static>> {
    let mut lines = vec![Line::from(heading).bold().yellow()];
    lines.extend(keys.iter().map(|k| {
        Line::from(vec![
            Span::styled(format!("{:>8} ", k.key), Style::new().fg(Color::Cyan)),
            Span::raw(k.action),
        ])
    }));
    lines
}

fn help(frame: &mut Frame, area: Rect) {
    let rect = centered(area, 78, 22);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Help"))
        .title_bottom(Line::from(" ? or Esc closes ").right_aligned());
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Fill(1)]).areas(inner);

    let mut l = key_lines("In the fields", fields::KEYS);
    l.extend(key_lines("Pickers (p, a)", picker::KEYS));
    l.extend(key_lines("Export prompt (e)", export::KEYS));
    frame.render_widget(Paragraph::new(l), left);

    let mut r = key_lines("Outside the fields", COMMAND_KEYS);
    r.push(Line::from(""));
    r.extend(
        [
            "Enter writes one row to the session",
            "log, on disk before it is shown. A",
            "field marked ! is invalid: nothing",
            "is estimated. Applied tensions (N)",
            "are optional; the error shown is",
            "estimate - applied.",
        ]
        .map(|t| Line::from(t).fg(Color::Gray)),
    );
    frame.render_widget(Paragraph::new(r), right);
}

fn list<T>(frame: &mut Frame, area: Rect, picker: &Picker<T>) {
    let height = u16::try_from(picker.items.len())
        .unwrap_or(u16::MAX)
        .saturating_add(2);
    let rect = centered(area, 64, height.min(area.height.saturating_sub(4)));
    frame.render_widget(Clear, rect);
    let items: Vec<ListItem> = picker
        .labels()
        .map(|l| ListItem::new(l.to_string()))
        .collect();
    let block = Block::bordered()
        .title(title(&picker.title))
        .title_bottom(Line::from(" ↑/↓ choose  Enter select  Esc cancel ").right_aligned());
    let widget = List::new(items)
        .block(block)
        .highlight_symbol("> ")
        .highlight_style(Style::new().fg(Color::Black).bg(Color::Yellow));
    let mut state = ListState::default().with_selected(Some(picker.selected));
    frame.render_stateful_widget(widget, rect, &mut state);
}

fn export_prompt(frame: &mut Frame, area: Rect, prompt: &ExportPrompt) {
    let rect = centered(area, 76, 7);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Export the session to CSV"))
        .title_bottom(Line::from(" Tab rows  Enter write  Esc cancel ").right_aligned());
    let inner = block.inner(rect);
    let choice = |f: ExportFilter| {
        let mark = if prompt.filter == f { "(*)" } else { "( )" };
        format!("{mark} {}", f.label())
    };
    let room = usize::from(inner.width).saturating_sub(8);
    let chars: Vec<char> = prompt.path.chars().collect();
    let visible: String = chars[chars.len().saturating_sub(room)..].iter().collect();
    let lines = vec![
        Line::from("The file must not exist yet; the session log itself is untouched.")
            .fg(Color::Gray),
        Line::from(""),
        Line::from(vec![
            Span::raw("path  "),
            Span::raw(visible.clone()).underlined(),
        ]),
        Line::from(format!(
            "rows  {}   {}",
            choice(ExportFilter::All),
            choice(ExportFilter::WithNote)
        )),
    ];
    frame.render_widget(Paragraph::new(lines).block(block), rect);
    let x = inner.x + 6 + u16::try_from(visible.chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + 2);
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}
