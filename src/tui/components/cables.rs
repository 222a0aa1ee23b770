//! The entry panel's cells, which the sensing and the actuating tables (`sensing.rs`,
//! `actuating.rs`) are made of: a field with its marker and cursor, or the streamed value in
//! its place, and numbers fitted to their columns; and the note line below the tables. The
//! fields' keys are the entry form's (`app/entry.rs`).

use super::super::app::{App, Shown};
use super::super::fields::{Field, FieldKind};
use super::super::mode::Mode;
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// A field drawn at a column of a line, remembered for the cursor.
pub(super) struct Cursor {
    line: u16,
    column: u16,
}

/// Draws the note line into `area`, with its cursor when it has the focus.
pub fn draw_note(frame: &mut Frame, area: Rect, app: &App) {
    let Some((i, field)) = app
        .fields()
        .iter()
        .enumerate()
        .find(|(_, f)| f.kind == FieldKind::Note)
    else {
        return;
    };
    let focused = is_focused(app, i);
    let mut spans = vec![marker(field, focused), Span::raw("note ")];
    let width = usize::from(area.width).saturating_sub(spans_width(&spans) + 1);
    let mut cursor = None;
    push_field(&mut spans, field, width, focused, 0, &mut cursor);
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
    place_cursor(frame, area, cursor);
}

/// The dim column headings of a table, after the marker and label columns.
pub(super) fn header_line(label_w: usize, cells: &[String]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ".repeat(1 + label_w + 1))];
    for (k, cell) in cells.iter().enumerate() {
        if k > 0 {
            spans.push(Span::raw(" "));
        }
        spans.push(Span::raw(cell.clone()));
    }
    Line::from(spans).fg(Color::DarkGray)
}

/// The marker and the label of a field's row.
pub(super) fn row_start(
    field: &Field,
    focused: bool,
    label: &str,
    label_w: usize,
) -> Vec<Span<'static>> {
    vec![
        marker(field, focused),
        Span::raw(pad_right(label, label_w + 1)),
    ]
}

/// Appends the field, noting where the cursor goes when it is focused (on line `line`).
pub(super) fn push_field(
    spans: &mut Vec<Span<'static>>,
    field: &Field,
    width: usize,
    focused: bool,
    line: usize,
    cursor: &mut Option<Cursor>,
) {
    if focused {
        let typed = field.text.chars().count().min(width.saturating_sub(2));
        *cursor = Some(Cursor {
            line: u16::try_from(line).unwrap_or(0),
            column: u16::try_from(spans_width(spans) + 1 + typed).unwrap_or(0),
        });
    }
    spans.push(field_span(field, width, focused));
}

/// What the estimate on screen shows in place of a field that is not being edited (None:
/// the field itself): a streamed estimate's value for an empty field, an old row's (`r`)
/// for every field whatever it holds, blank where that row had none (the fields keep what
/// was typed last, not that row's values).
pub(super) fn streamed_value(
    app: &App,
    field: &Field,
    focused: bool,
    value: impl Fn(&Shown) -> Option<&f64>,
) -> Option<Option<f64>> {
    let shown = app.last().filter(|_| !focused)?;
    if shown.old_row.is_some() {
        return Some(value(shown).copied());
    }
    value(shown)
        .filter(|_| shown.streamed && field.text.is_empty())
        .map(|v| Some(*v))
}

/// The field, or in its place the streamed value (no brackets: it is not typed).
pub(super) fn push_field_or_streamed(
    spans: &mut Vec<Span<'static>>,
    (field, streamed): (&Field, Option<Option<f64>>),
    width: usize,
    focused: bool,
    line: usize,
    cursor: &mut Option<Cursor>,
) {
    match streamed {
        Some(v) => spans.push(Span::styled(
            pad_right(
                &format!(" {}", fit_number(v, width.saturating_sub(2), false)),
                width,
            ),
            Style::new().fg(Color::Cyan),
        )),
        None => push_field(spans, field, width, focused, line, cursor),
    }
}

pub(super) fn is_focused(app: &App, i: usize) -> bool {
    app.focus() == Some(i) && matches!(app.mode(), Mode::Normal)
}

/// Whether the results on screen are dimmed: the fields were edited since their estimate, or
/// the stream's device went away after it (stale).
pub(super) fn results_dimmed(app: &App) -> bool {
    app.inputs_changed() || app.stale_since().is_some()
}

/// Results of an estimate whose inputs were edited since, or that is stale, are dimmed.
pub(super) fn result_style(app: &App) -> Style {
    if results_dimmed(app) {
        Style::new().fg(Color::DarkGray)
    } else {
        Style::new()
    }
}

pub(super) fn place_cursor(frame: &mut Frame, inner: Rect, cursor: Option<Cursor>) {
    if let Some(c) = cursor {
        let pos = Position::new(inner.x + c.column, inner.y + c.line);
        if inner.contains(pos) {
            frame.set_cursor_position(pos);
        }
    }
}

/// `>` on the focused field, `!` on an invalid one.
pub(super) fn marker(field: &Field, focused: bool) -> Span<'static> {
    if field.invalid {
        Span::styled("!", Style::new().fg(Color::Red).bold())
    } else if focused {
        Span::styled(">", Style::new().fg(Color::Yellow).bold())
    } else {
        Span::raw(" ")
    }
}

/// `[text   ]` in `width` columns, showing the end of a text too long for it.
pub(super) fn field_span(field: &Field, width: usize, focused: bool) -> Span<'static> {
    let inside = width.saturating_sub(2);
    let chars: Vec<char> = field.text.chars().collect();
    let visible: String = chars[chars.len().saturating_sub(inside)..].iter().collect();
    let text = format!("[{}]", pad_right(&visible, inside));
    let mut style = if field.invalid {
        Style::new().fg(Color::White).bg(Color::Red)
    } else if focused {
        Style::new().fg(Color::Black).bg(Color::Yellow)
    } else {
        Style::new().fg(Color::White).bg(Color::DarkGray)
    };
    if focused && field.fresh {
        style = style.add_modifier(Modifier::UNDERLINED);
    }
    Span::styled(text, style)
}

/// The colour of actuating cable `j` in bars and the history chart.
pub fn cable_color(j: usize) -> Color {
    const COLORS: [Color; 6] = [
        Color::Green,
        Color::Magenta,
        Color::Cyan,
        Color::Yellow,
        Color::LightBlue,
        Color::LightRed,
    ];
    COLORS[j % COLORS.len()]
}

/// `x` in at most `width` characters, with as many of 3 decimals as fit; empty for None,
/// `-` for NaN (a failed estimate).
pub fn fit_number(x: Option<f64>, width: usize, signed: bool) -> String {
    let Some(x) = x else {
        return String::new();
    };
    if !x.is_finite() {
        return "-".into();
    }
    for decimals in (0..=3).rev() {
        let s = fixed(x, decimals, signed);
        if s.len() <= width {
            return s;
        }
    }
    "#".repeat(width)
}

/// `x` at `decimals` decimals, with a `+` when `signed`; a value that rounds to zero is
/// written without a sign.
pub fn fixed(x: f64, decimals: usize, signed: bool) -> String {
    let s = format!("{:.decimals$}", x.abs());
    let rounds_to_zero = s.bytes().all(|b| b == b'0' || b == b'.');
    match (rounds_to_zero, x < 0.0, signed) {
        (true, _, _) => s,
        (false, true, _) => format!("-{s}"),
        (false, false, true) => format!("+{s}"),
        (false, false, false) => s,
    }
}

pub(super) fn pad_right(s: &str, width: usize) -> String {
    format!("{s:<width$}")
}

pub(super) fn pad_left(s: &str, width: usize) -> String {
    format!("{s:>width$}")
}

pub(super) fn spans_width(spans: &[Span]) -> usize {
    spans.iter().map(|s| s.width()).sum()
}
