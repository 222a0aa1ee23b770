//! The actuating cables' table: per cable the estimated tension with its sd and a bar at the
//! session's full scale (or the slack or pinned mark), the applied tension typed (or
//! streamed), and the error. With the filter on (`f`) the tension and its sd are the
//! filter's, and the title and the column say `filtered`.

use super::super::app::App;
use super::super::fields::FieldKind;
use super::super::view::Glyphs;
use super::cables::{
    cable_color, fit_number, header_line, is_focused, pad_left, pad_right, place_cursor,
    push_field_or_streamed, result_style, results_dimmed, row_start, streamed_value,
};
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// Widths of the result columns.
const TENSION_W: usize = 6;
const APPLIED_W: usize = 9;
const ERROR_W: usize = 6;
/// The widest sd of a tension (as many of 3 decimals as fit).
const SD_W: usize = 5;
/// The narrowest bar drawn beside an sd.
const MIN_BAR_W: usize = 4;

/// Draws the actuating cables' table into `area`.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let scale = app.tension_scale_n();
    let shown = app.last().map(|s| &s.estimate);
    let n = app.profile().actuating.len();
    // The filter's tensions, when the estimate on screen has them.
    let filtered = app
        .last()
        .and_then(|s| s.filtered.as_ref())
        .filter(|f| f.tensions_n.len() == n);
    let bar_title = format!(" bar 0-{scale} N ");
    let (heading, with_bar) = heading(filtered.is_some(), area.width, bar_title.chars().count());
    let mut block = Block::bordered().title(title(heading));
    // The bar's scale is named only where a bar fits beside a tension's sd (at 80 and 100
    // columns it does not: the title named a bar that was never drawn).
    if with_bar && bar_columns(area.width.saturating_sub(2), n) >= SD_BAR_MIN {
        block = block.title_top(Line::from(bar_title).right_aligned().fg(Color::DarkGray));
    }
    let inner = block.inner(area);
    let label_w = format!("T{n}").len();
    let bar_w = bar_columns(inner.width, n);
    let dim = result_style(app);

    let mut lines = vec![header_line(
        label_w,
        &[
            pad_right(
                if filtered.is_some() {
                    "filtered"
                } else {
                    "estimate"
                },
                TENSION_W + 1 + bar_w,
            ),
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
        let (tension, sd) = match filtered {
            Some(f) => (
                f.tensions_n.get(j).copied(),
                f.sd_n.get(j).copied().flatten(),
            ),
            None => (
                shown.and_then(|e| e.tensions_n.get(j).copied()),
                shown.and_then(|e| e.tensions_sd_n.get(j).copied().flatten()),
            ),
        };
        let slack = shown.is_some_and(|e| e.converged() && e.slack.contains(&j));
        // Held at zero besides the slack cable: by the bound, by parsimony, or not driven.
        let pinned = shown.is_some_and(|e| e.converged() && e.pinned.contains(&j));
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
                Style::new().fg(if results_dimmed(app) {
                    Color::DarkGray
                } else {
                    cable_color(j)
                }),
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
        let applied = streamed.unwrap_or_else(|| {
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

/// The table's title in `width` columns beside the bar's scale of `bar_w` columns, and whether
/// the scale still fits: a filtered table says so first, shortened before it is cut, and the
/// scale gives way to it.
pub fn heading(filtered: bool, width: u16, bar_w: usize) -> (&'static str, bool) {
    let room = usize::from(width).saturating_sub(2);
    // A title is drawn with a space either side.
    let fits = |text: &str, beside: usize| text.chars().count() + 2 + beside <= room;
    if !filtered {
        return ("Actuating cables (N)", true);
    }
    for text in [
        "Actuating cables (N) · filtered",
        "Actuating (N) · filtered",
    ] {
        if fits(text, bar_w) {
            return (text, true);
        }
        if fits(text, 0) {
            return (text, false);
        }
    }
    ("filtered (N)", false)
}

/// The `+- sd` text of a tension in the `width` columns of its bar, and the columns left for
/// the bar: the sd with a space and a bar of at least [`MIN_BAR_W`] when they fit, else the
/// sd alone, else no sd: it is dropped, never cut.
/// The columns left for a tension's sd and bar in a table `width` wide of `n` cables.
fn bar_columns(width: u16, n: usize) -> usize {
    let label_w = format!("T{n}").len();
    usize::from(width).saturating_sub(1 + label_w + 1 + TENSION_W + 1 + 1 + APPLIED_W + 1 + ERROR_W)
}

/// The columns an sd (`+- 0.256 `) and the narrowest bar beside it take.
const SD_BAR_MIN: usize = "+- ".len() + SD_W + 1 + MIN_BAR_W;

/// The sd's text and the bar's width in `width` columns: both while the narrowest bar fits
/// beside the sd, else the sd alone while it fits, else the bar alone.
pub fn sd_and_bar(sd: Option<f64>, width: usize) -> (String, usize) {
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
pub fn bar(fraction: f64, width: usize, glyphs: Glyphs) -> String {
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
