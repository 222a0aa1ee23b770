//! The disk table: per disk the bend, bending plane and twist (deg) and the origin (mm); the
//! tip position at the bottom.

use super::super::app::App;
use super::cables::{fit_number, fixed};
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Row, Table, Wrap};

/// The columns after the disk number: header, width, decimals; and the order in which they
/// are left out when the pane is too narrow for all (a column is dropped whole, never cut).
pub const COLUMNS: [(&str, usize, usize); 6] = [
    ("bend", 5, 1),
    ("plane", 6, 1),
    ("twist", 5, 2),
    ("x", 6, 1),
    ("y", 6, 1),
    ("z", 6, 1),
];
const DROP_ORDER: [&str; 5] = ["twist", "y", "x", "z", "plane"];

/// The columns that fit `width` cells beside a disk number `number_w` wide.
pub fn columns(width: usize, number_w: usize) -> Vec<usize> {
    let mut shown: Vec<usize> = (0..COLUMNS.len()).collect();
    let need = |shown: &[usize]| number_w + shown.iter().map(|&k| 1 + COLUMNS[k].1).sum::<usize>();
    for name in DROP_ORDER {
        if need(&shown) <= width {
            break;
        }
        shown.retain(|&k| COLUMNS[k].0 != name);
    }
    shown
}

/// The widths of the disk number and the `shown` columns in `width` cells: each column its
/// own width, and what is left shared among them (right-aligned, so a wide pane has no empty
/// strip on its right).
pub fn grown_widths(shown: &[usize], width: usize, number_w: usize) -> Vec<u16> {
    let need = number_w + shown.iter().map(|&k| 1 + COLUMNS[k].1).sum::<usize>();
    let extra = width.saturating_sub(need);
    let n = shown.len().max(1);
    let mut widths = vec![u16::try_from(number_w).unwrap_or(2)];
    widths.extend(shown.iter().enumerate().map(|(i, &k)| {
        let share = extra / n + usize::from(i >= n - extra % n);
        u16::try_from(COLUMNS[k].1 + share).unwrap_or(u16::MAX)
    }));
    widths
}

/// ` tip x 113.967 y -1.093 z 198.138 mm `, with fewer decimals when `room` is short.
pub fn tip_title(tip: [f64; 3], room: usize) -> String {
    let text = |d: usize| {
        format!(
            " tip x {} y {} z {} mm ",
            fixed(tip[0], d, false),
            fixed(tip[1], d, false),
            fixed(tip[2], d, false)
        )
    };
    (0..=3)
        .rev()
        .map(text)
        .find(|t| t.chars().count() <= room)
        .unwrap_or_default()
}

/// Draws the disk table into `area`.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let mut block = Block::bordered().title(title("Disks (deg, mm)"));
    let estimate = app
        .last()
        .map(|s| &s.estimate)
        .filter(|e| !e.disks.is_empty());
    let Some(e) = estimate else {
        let text = match app.last() {
            Some(_) => "no shape: the estimate failed",
            None => "the shape appears after the first estimate",
        };
        // Wrapped: at 100 columns the sentence is wider than the pane.
        let paragraph = Paragraph::new(text).wrap(Wrap { trim: true });
        frame.render_widget(paragraph.fg(Color::DarkGray).block(block), area);
        return;
    };
    let inner_w = usize::from(area.width.saturating_sub(2));
    block = block.title_bottom(Line::from(tip_title(e.tip_mm, inner_w)));
    let cell = |x: f64, w: usize, decimals: usize| -> String {
        let s = fixed(x, decimals, false);
        if s.len() <= w {
            format!("{s:>w$}")
        } else {
            fit_number(Some(x), w, false)
        }
    };
    let number_w = e.disks.len().to_string().len();
    let shown = columns(inner_w, number_w);
    let widths = grown_widths(&shown, inner_w, number_w);
    let rows = e.disks.iter().enumerate().map(|(i, d)| {
        let values = [
            d.bend_deg,
            d.plane_deg,
            d.twist_deg,
            d.origin_mm[0],
            d.origin_mm[1],
            d.origin_mm[2],
        ];
        let cells = shown
            .iter()
            .zip(&widths[1..])
            .map(|(&k, &w)| cell(values[k], usize::from(w), COLUMNS[k].2));
        Row::new(std::iter::once(format!("{:>number_w$}", i + 1)).chain(cells))
    });
    let header = Row::new(
        std::iter::once("#")
            .chain(shown.iter().map(|&k| COLUMNS[k].0))
            .zip(&widths)
            .map(|(h, &w)| format!("{h:>w$}", w = usize::from(w))),
    )
    .style(Style::new().fg(Color::DarkGray));
    let table = Table::new(rows, widths.iter().map(|&w| Constraint::Length(w)))
        .header(header)
        .column_spacing(1)
        .block(block);
    frame.render_widget(table, area);
}
