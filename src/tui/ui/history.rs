//! The history of the estimated tensions over the session (Chart widget).

use super::super::app::App;
use super::super::view::Glyphs;
use super::cables::cable_color;
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::Constraint;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, LegendPosition, Paragraph, Wrap};

pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let block = Block::bordered().title(title("Tensions over the session (N)"));
    if app.history_points() < 2 {
        let text = "the history appears from the second estimate";
        let text = Paragraph::new(text).wrap(Wrap { trim: true });
        frame.render_widget(text.fg(Color::DarkGray).block(block), area);
        return;
    }
    let cables = app.profile().actuating.len();
    let series: Vec<Vec<(f64, f64)>> = (0..cables)
        .map(|j| {
            app.rows()
                .iter()
                .filter_map(|r| {
                    let t = *r.values.as_ref()?.tensions_n.get(j)?;
                    t.is_finite().then_some((r.meta.elapsed_s, t))
                })
                .collect()
        })
        .collect();
    let (t0, t1) = series
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(a, b), &(t, _)| (a.min(t), b.max(t)));
    let (t0, t1) = if t0 < t1 {
        (t0, t1)
    } else {
        (t0.min(0.0), t0.max(0.0) + 1.0)
    };
    let scale = app.tension_scale_n();
    let datasets = series
        .iter()
        .enumerate()
        .map(|(j, data)| {
            let marker = match app.glyphs {
                Glyphs::Braille => Marker::Braille,
                Glyphs::Ascii => Marker::Custom(char::from_digit(j as u32 + 1, 10).unwrap_or('+')),
            };
            Dataset::default()
                .name(format!("T{}", j + 1))
                .marker(marker)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(cable_color(j)))
                .data(data)
        })
        .collect();
    // The key inside the plot area (top left, where the bars start low), not in the title.
    let mid = (t0 + t1) / 2.0;
    let chart = Chart::new(datasets)
        .block(block)
        .legend_position(Some(LegendPosition::TopLeft))
        .hidden_legend_constraints((Constraint::Ratio(1, 2), Constraint::Ratio(3, 4)))
        .x_axis(
            // The unit in the last tick: an axis title would be drawn over the data.
            Axis::default()
                .style(Style::new().fg(Color::DarkGray))
                .bounds([t0, t1])
                .labels([whole(t0), whole(mid), format!("{} s", whole(t1))]),
        )
        .y_axis(
            Axis::default()
                .style(Style::new().fg(Color::DarkGray))
                .bounds([0.0, scale])
                .labels([
                    "0".to_string(),
                    format!("{}", scale / 4.0),
                    format!("{}", scale / 2.0),
                    format!("{}", 3.0 * scale / 4.0),
                    format!("{scale}"),
                ]),
        );
    frame.render_widget(chart.white(), area);
}

/// `x` rounded to a whole number, `0` rather than `-0`.
fn whole(x: f64) -> String {
    format!("{:.0}", x.round() + 0.0)
}
