//! The entry panel with its results: the sensing cables (field, model, difference), the
//! actuating cables (estimate with a bar, slack mark, applied-tension field, error), the note.

use super::super::app::{App, Shown};
use super::super::fields::{Field, FieldKind};
use super::super::mode::Mode;
use super::super::view::Glyphs;
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// Widths of the result columns.
const MODEL_W: usize = 8;
const DIFF_W: usize = 7;
const TENSION_W: usize = 6;
const APPLIED_W: usize = 9;
const ERROR_W: usize = 6;
/// The widest sd of a tension (as many of 3 decimals as fit).
const SD_W: usize = 5;
/// The narrowest bar drawn beside an sd.
const MIN_BAR_W: usize = 4;

/// A field drawn at a column of a line, remembered for the cursor.
struct Cursor {
    line: u16,
    column: u16,
}

pub fn draw_sensing(frame: &mut Frame, area: Rect, app: &App) {
    let block = Block::bordered().title(title("Sensing cables (mm)"));
    let inner = block.inner(area);
    let n = app.profile().sensing.len();
    let label_w = format!("d{n}").len();
    let width = usize::from(inner.width);
    let field_w = width
        .saturating_sub(1 + label_w + 1 + 1 + MODEL_W + 1 + DIFF_W)
        .clamp(9, 18);
    // A wide column widens the model and diff columns (right-aligned): no empty strip.
    let extra = width.saturating_sub(1 + label_w + 1 + field_w + 1 + MODEL_W + 1 + DIFF_W);
    let model_w = MODEL_W + extra / 2;
    let diff_w = DIFF_W + extra - extra / 2;
    let dim = result_style(app);
    let shown = app.last().map(|s| &s.estimate);

    let mut lines = vec![header_line(
        label_w,
        &[
            pad_right("measured", field_w),
            pad_left("model", model_w),
            pad_left("diff", diff_w),
        ],
    )];
    let mut cursor = None;
    for (i, field) in app.fields().iter().enumerate() {
        let FieldKind::Displacement(k) = field.kind else {
            continue;
        };
        let focused = is_focused(app, i);
        let mut spans = row_start(field, focused, &format!("d{}", k + 1), label_w);
        let streamed = streamed_value(app, field, focused, |s| s.estimate.measured_mm.get(k));
        push_field_or_streamed(
            &mut spans,
            (field, streamed),
            field_w,
            focused,
            lines.len(),
            &mut cursor,
        );
        let (model, diff) = match shown {
            Some(e) => (
                fit_number(e.model_mm.get(k).copied(), MODEL_W, false),
                fit_number(e.residual_mm.get(k).copied(), DIFF_W, true),
            ),
            None => (String::new(), String::new()),
        };
        spans.push(Span::raw(" "));
        spans.push(Span::styled(pad_left(&model, model_w), dim));
        spans.push(Span::raw(" "));
        spans.push(Span::styled(pad_left(&diff, diff_w), dim));
        lines.push(Line::from(spans));
    }
    frame.render_widget(Paragraph::new(lines).block(block), area);
    place_cursor(frame, inner, cursor);
}

pub fn draw_actuating(frame: &mut Frame, area: Rect, app: &App) {
    let scale = app.tension_scale_n();
    let block = Block::bordered()
        .title(title("Actuating cables (N)"))
        .title_top(
            Line::from(format!(" bar 0-{scale} N "))
                .right_aligned()
                .fg(Color::DarkGray),
        );
    let inner = block.inner(area);
    let n = app.profile().actuating.len();
    let label_w = format!("T{n}").len();
    let width = usize::from(inner.width);
    let bar_w = width.saturating_sub(1 + label_w + 1 + TENSION_W + 1 + 1 + APPLIED_W + 1 + ERROR_W);
    let dim = result_style(app);
    let shown = app.last().map(|s| &s.estimate);

    let mut lines = vec![header_line(
        label_w,
        &[
            pad_right("estimate", TENSION_W + 1 + bar_w),
            pad_right("applied", APPLIED_W),
            pad_left("error", ERROR_W),
        ],
    )];
    let mut cursor = None;
    for (i, field) in app.fields().iter().enumerate() {
        let FieldKind::Applied(j) = field.kind else {
            continue;
        };
        let focused = is_focused(app, i);
        let mut spans = row_start(field, focused, &format!("T{}", j + 1), label_w);
        let tension = shown.and_then(|e| e.tensions_n.get(j).copied());
        let sd = shown.and_then(|e| e.tensions_sd_n.get(j).copied().flatten());
        let slack = shown.is_some_and(|e| e.converged && e.slack.contains(&j));
        // Held at zero besides the slack cable: by the bound, by parsimony, or not driven.
        let pinned = shown.is_some_and(|e| e.converged && e.pinned.contains(&j));
        let doubtful = matches!((tension, sd), (Some(t), Some(s)) if t.is_finite() && s > t / 3.0);
        let tension_text = if doubtful {
            format!("{}?", fit_number(tension, TENSION_W - 1, false))
        } else {
            fit_number(tension, TENSION_W, false)
        };
        let tension_style = if doubtful {
            dim.fg(Color::DarkGray).add_modifier(Modifier::DIM)
        } else {
            dim
        };
        spans.push(Span::styled(
            pad_left(&tension_text, TENSION_W),
            tension_style,
        ));
        spans.push(Span::raw(" "));
        let (sd_text, bar_left) = sd_and_bar(sd.filter(|_| !slack && !pinned), bar_w);
        if !sd_text.is_empty() {
            spans.push(Span::styled(sd_text, tension_style));
        }
        spans.push(match (tension, slack) {
            (_, true) => Span::styled(pad_right("slack", bar_left), Style::new().fg(Color::Cyan)),
            _ if pinned => Span::styled(
                pad_right("pinned", bar_left),
                Style::new().fg(Color::DarkGray),
            ),
            (Some(t), false) if t.is_finite() => Span::styled(
                bar(t / scale, bar_left, app.glyphs),
                Style::new().fg(cable_color(j)),
            ),
            _ => Span::raw(" ".repeat(bar_left)),
        });
        spans.push(Span::raw(" "));
        let streamed = streamed_value(app, field, focused, |s| {
            s.applied_n.get(j).and_then(Option::as_ref)
        });
        push_field_or_streamed(
            &mut spans,
            (field, streamed),
            APPLIED_W,
            focused,
            lines.len(),
            &mut cursor,
        );
        let applied = streamed.or_else(|| {
            super::super::fields::parse_number(&field.text, field.kind)
                .ok()
                .flatten()
        });
        let error = match (tension, applied) {
            (Some(t), Some(a)) if t.is_finite() => fit_number(Some(t - a), ERROR_W, true),
            _ => String::new(),
        };
        spans.push(Span::raw(" "));
        spans.push(Span::styled(pad_left(&error, ERROR_W), dim));
        lines.push(Line::from(spans));
    }
    frame.render_widget(Paragraph::new(lines).block(block), area);
    place_cursor(frame, inner, cursor);
}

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
fn header_line(label_w: usize, cells: &[String]) -> Line<'static> {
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
fn row_start(field: &Field, focused: bool, label: &str, label_w: usize) -> Vec<Span<'static>> {
    vec![
        marker(field, focused),
        Span::raw(pad_right(label, label_w + 1)),
    ]
}

/// Appends the field, noting where the cursor goes when it is focused (on line `line`).
fn push_field(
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

/// The value a streamed estimate has for an empty field that is not being edited.
fn streamed_value(
    app: &App,
    field: &Field,
    focused: bool,
    value: impl Fn(&Shown) -> Option<&f64>,
) -> Option<f64> {
    app.last()
        .filter(|s| s.streamed && !focused && field.text.is_empty())
        .and_then(value)
        .copied()
}

/// The field, or in its place the streamed value (no brackets: it is not typed).
fn push_field_or_streamed(
    spans: &mut Vec<Span<'static>>,
    (field, streamed): (&Field, Option<f64>),
    width: usize,
    focused: bool,
    line: usize,
    cursor: &mut Option<Cursor>,
) {
    match streamed {
        Some(v) => spans.push(Span::styled(
            pad_right(
                &format!(" {}", fit_number(Some(v), width.saturating_sub(2), false)),
                width,
            ),
            Style::new().fg(Color::Cyan),
        )),
        None => push_field(spans, field, width, focused, line, cursor),
    }
}

fn is_focused(app: &App, i: usize) -> bool {
    app.focus() == Some(i) && matches!(app.mode(), Mode::Normal)
}

/// Results of an estimate whose inputs were edited since are dimmed.
fn result_style(app: &App) -> Style {
    if app.inputs_changed() {
        Style::new().fg(Color::DarkGray)
    } else {
        Style::new()
    }
}

fn place_cursor(frame: &mut Frame, inner: Rect, cursor: Option<Cursor>) {
    if let Some(c) = cursor {
        let pos = Position::new(inner.x + c.column, inner.y + c.line);
        if inner.contains(pos) {
            frame.set_cursor_position(pos);
        }
    }
}

/// `>` on the focused field, `!` on an invalid one.
fn marker(field: &Field, focused: bool) -> Span<'static> {
    if field.invalid {
        Span::styled("!", Style::new().fg(Color::Red).bold())
    } else if focused {
        Span::styled(">", Style::new().fg(Color::Yellow).bold())
    } else {
        Span::raw(" ")
    }
}

/// `[text   ]` in `width` columns, showing the end of a text too long for it.
fn field_span(field: &Field, width: usize, focused: bool) -> Span<'static> {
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

/// The `+- sd` text of a tension in the `width` columns of its bar, and the columns left for
/// the bar: the sd with a space and a bar of at least [`MIN_BAR_W`] when they fit, else the
/// sd alone, else no sd: it is dropped, never cut.
fn sd_and_bar(sd: Option<f64>, width: usize) -> (String, usize) {
    let Some(sd) = sd.filter(|s| s.is_finite()) else {
        return (String::new(), width);
    };
    let number = fit_number(Some(sd), SD_W, false);
    let full = format!("+- {number}");
    let n = full.chars().count();
    if width >= n + 1 + MIN_BAR_W {
        (format!("{full} "), width - n - 1)
    } else if width >= n {
        (pad_right(&full, width), 0)
    } else {
        (String::new(), width)
    }
}

/// A horizontal bar for `fraction` (0..1) of `width` cells; past 1 (a tension above the
/// session's full scale) a full bar whose last cell is the overflow mark `▶` (`>`).
fn bar(fraction: f64, width: usize, glyphs: Glyphs) -> String {
    if fraction.is_finite() && fraction > 1.0 && width > 0 {
        let (full, mark) = match glyphs {
            Glyphs::Ascii => ("#", ">"),
            Glyphs::Braille => ("█", "▶"),
        };
        return full.repeat(width - 1) + mark;
    }
    let fraction = if fraction.is_finite() {
        fraction.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut s = match glyphs {
        Glyphs::Ascii => "#".repeat((fraction * width as f64).round() as usize),
        Glyphs::Braille => {
            let eighths = (fraction * width as f64 * 8.0).round() as usize;
            let mut s = "█".repeat(eighths / 8);
            const PARTIAL: [&str; 8] = ["", "▏", "▎", "▍", "▌", "▋", "▊", "▉"];
            s.push_str(PARTIAL[eighths % 8]);
            s
        }
    };
    let used = s.chars().count();
    s.push_str(&" ".repeat(width.saturating_sub(used)));
    s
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

fn pad_right(s: &str, width: usize) -> String {
    format!("{s:<width$}")
}

fn pad_left(s: &str, width: usize) -> String {
    format!("{s:>width$}")
}

fn spans_width(spans: &[Span]) -> usize {
    spans.iter().map(|s| s.width()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_fit_their_columns() {
        assert_eq!(fit_number(Some(5.01234), 6, false), "5.012");
        assert_eq!(fit_number(Some(123.456), 6, false), "123.46");
        assert_eq!(fit_number(Some(0.0123), 6, true), "+0.012");
        assert_eq!(fit_number(Some(-12.3456), 6, true), "-12.35");
        assert_eq!(fit_number(Some(f64::NAN), 6, false), "-");
        assert_eq!(fit_number(None, 6, false), "");
        assert_eq!(fit_number(Some(1e9), 6, false), "######");
        assert_eq!(fit_number(Some(-0.0004), 6, true), "0.000");
        assert_eq!(fixed(-0.004, 2, false), "0.00");
    }

    #[test]
    fn the_sd_takes_the_bar_s_room_and_is_dropped_before_it_is_cut() {
        assert_eq!(sd_and_bar(Some(0.0312), 20), ("+- 0.031 ".to_string(), 11));
        assert_eq!(sd_and_bar(Some(0.0312), 9), ("+- 0.031 ".to_string(), 0));
        assert_eq!(sd_and_bar(Some(0.0312), 8), ("+- 0.031".to_string(), 0));
        assert_eq!(sd_and_bar(Some(0.0312), 7), (String::new(), 7));
        assert_eq!(sd_and_bar(None, 12), (String::new(), 12));
        assert_eq!(sd_and_bar(Some(123.456), 20), ("+- 123.5 ".to_string(), 11));
    }

    #[test]
    fn bars_fill_their_width() {
        assert_eq!(bar(0.5, 4, Glyphs::Ascii), "##  ");
        assert_eq!(bar(1.0, 3, Glyphs::Braille), "███");
        // Above full scale: full, with the overflow mark, never rescaled.
        assert_eq!(bar(1.5, 3, Glyphs::Braille), "██▶");
        assert_eq!(bar(1.01, 4, Glyphs::Ascii), "###>");
        assert_eq!(bar(0.0625, 2, Glyphs::Braille), "▏ ");
        assert_eq!(bar(f64::NAN, 2, Glyphs::Ascii), "  ");
    }
}
