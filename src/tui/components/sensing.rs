//! The readings' tables: the sensing cables' and, when the profile has them, the other
//! sensors' (encoders, load cells, the tracker): per reading the value typed (or streamed),
//! the model's value and their difference, in the reading's unit.

use super::super::app::App;
use super::super::fields::FieldKind;
use super::cables::{
    fit_number, header_line, is_focused, pad_left, pad_right, place_cursor, push_field_or_streamed,
    result_style, row_start, streamed_value,
};
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// Widths of the result columns.
const MODEL_W: usize = 8;
const DIFF_W: usize = 7;

/// The sensing cables' table.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let n = app.profile().sensing.len();
    draw_table(
        frame,
        area,
        app,
        "Sensing cables (mm)",
        format!("d{n}").len(),
        |kind| match kind {
            FieldKind::Displacement(k) => Some((k, format!("d{}", k + 1))),
            _ => None,
        },
    );
}

/// The other sensors' table (nothing when the profile has none): encoders \[mm\], load cells
/// \[N\], the tracker's x, y, z \[mm\] in its own frame, each row labelled with its stream name
/// and unit (`a1 mm`, `f1 N`).
pub fn draw_others(frame: &mut Frame, area: Rect, app: &App) {
    if area.height == 0 {
        return;
    }
    draw_table(frame, area, app, "Other sensors", 5, |kind| match kind {
        FieldKind::Sensor(i, k) => Some((i, format!("{} {}", k.name(), k.unit()))),
        _ => None,
    });
}

/// A table of the fields `row` picks: each gives its reading's index in a sample and label.
fn draw_table(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    heading: &str,
    label_w: usize,
    row: impl Fn(FieldKind) -> Option<(usize, String)>,
) {
    let block = Block::bordered().title(title(heading));
    let inner = block.inner(area);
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
        let Some((k, label)) = row(field.kind) else {
            continue;
        };
        let focused = is_focused(app, i);
        let mut spans = row_start(field, focused, &label, label_w);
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
