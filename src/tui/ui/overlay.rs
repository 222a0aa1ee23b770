//! Windows over the main screen: the help, the profile and slack pickers, the export prompt.

use super::super::app::{App, COMMAND_KEYS};
use super::super::export::{self, ExportPrompt};
use super::super::fields;
use super::super::keys::KeyHint;
use super::super::mode::Mode;
use super::super::picker::{self, Picker};
use super::super::ports::{PortField, PortPrompt};
use super::widgets::title;
use crate::session::ExportFilter;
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
        Mode::Ports(prompt) => port_prompt(frame, area, prompt),
        Mode::BadLines => bad_lines(frame, area, app),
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
            "Enter logs one row, on disk before",
            "it is shown; ! marks a bad field.",
            "error = estimate - applied (N).",
            "A stream logs every sample it gets.",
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

/// `s`: the listed ports, the path and the baud rate.
fn port_prompt(frame: &mut Frame, area: Rect, prompt: &PortPrompt) {
    let listed = u16::try_from(prompt.ports.len().clamp(1, 8)).unwrap_or(8);
    let rect = centered(area, 64, listed + 8);
    frame.render_widget(Clear, rect);
    let block = Block::bordered().title(title("Serial port")).title_bottom(
        Line::from(" ↑/↓ port  Tab path/baud  Enter connect  Esc cancel ").right_aligned(),
    );
    let inner = block.inner(rect);
    let mut lines: Vec<Line> = Vec::new();
    if prompt.ports.is_empty() {
        let why = prompt
            .list_error
            .as_deref()
            .map_or_else(String::new, |e| format!(" ({e})"));
        lines.push(Line::from(format!("no serial ports found{why}: type a path")).fg(Color::Gray));
    }
    let first = prompt
        .selected
        .unwrap_or(0)
        .saturating_sub(usize::from(listed) - 1);
    for (k, port) in prompt
        .ports
        .iter()
        .enumerate()
        .skip(first)
        .take(usize::from(listed))
    {
        lines.push(if prompt.selected == Some(k) {
            Line::from(format!("> {port}"))
                .fg(Color::Black)
                .bg(Color::Yellow)
        } else {
            Line::from(format!("  {port}"))
        });
    }
    lines.push(Line::from(""));
    let field = |label: &'static str, text: &str, on: bool| {
        let style = if on {
            Style::new().underlined().bold()
        } else {
            Style::new()
        };
        Line::from(vec![
            Span::raw(label),
            Span::styled(text.to_string(), style),
        ])
    };
    lines.push(field(
        "path  ",
        &prompt.path,
        prompt.field == PortField::Path,
    ));
    lines.push(field(
        "baud  ",
        &prompt.baud,
        prompt.field == PortField::Baud,
    ));
    if let Some(e) = &prompt.error {
        lines.push(Line::from(e.clone()).fg(Color::Red));
    }
    let cursor_row = lines.len() - if prompt.error.is_some() { 3 } else { 2 };
    let (text, row) = match prompt.field {
        PortField::Path => (&prompt.path, cursor_row),
        PortField::Baud => (&prompt.baud, cursor_row + 1),
    };
    frame.render_widget(Paragraph::new(lines).block(block), rect);
    let x = inner.x + 6 + u16::try_from(text.chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + u16::try_from(row).unwrap_or(0));
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}

/// `w`: the last bad lines of the stream and where all of them are written.
fn bad_lines(frame: &mut Frame, area: Rect, app: &App) {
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
