//! The disk table: per disk the bend, bending plane and twist (deg) and the origin (mm); the
//! tip position at the bottom.

use super::super::app::App;
use super::cables::{fit_number, fixed};
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Row, Table};

/// Column widths after the disk number: bend, plane, twist, x, y, z.
const WIDTHS: [u16; 6] = [5, 6, 5, 6, 6, 6];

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
        frame.render_widget(Paragraph::new(text).fg(Color::DarkGray).block(block), area);
        return;
    };
    let tip = e.tip_mm;
    block = block.title_bottom(Line::from(format!(
        " tip x {} y {} z {} mm ",
        fit_number(Some(tip[0]), 8, false),
        fit_number(Some(tip[1]), 8, false),
        fit_number(Some(tip[2]), 8, false)
    )));
    let cell = |x: f64, w: u16, decimals: usize| -> String {
        let s = fixed(x, decimals, false);
        if s.len() <= usize::from(w) {
            format!("{s:>w$}", w = usize::from(w))
        } else {
            fit_number(Some(x), usize::from(w), false)
        }
    };
    let number_w = e.disks.len().to_string().len();
    let mut widths = vec![u16::try_from(number_w).unwrap_or(2)];
    widths.extend(WIDTHS);
    let rows = e.disks.iter().enumerate().map(|(i, d)| {
        Row::new([
            format!("{:>number_w$}", i + 1),
            cell(d.bend_deg, WIDTHS[0], 1),
            cell(d.plane_deg, WIDTHS[1], 1),
            cell(d.twist_deg, WIDTHS[2], 2),
            cell(d.origin_mm[0], WIDTHS[3], 1),
            cell(d.origin_mm[1], WIDTHS[4], 1),
            cell(d.origin_mm[2], WIDTHS[5], 1),
        ])
    });
    let header = Row::new(
        ["#", "bend", "plane", "twist", "x", "y", "z"]
            .iter()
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
