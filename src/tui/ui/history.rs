//! The history of the estimated tensions over the session (Chart widget).

use super::super::app::App;
use super::super::view::Glyphs;
use super::cables::cable_color;
use super::widgets::title;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Wrap};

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
    // The key in the title: each cable's name in its line's colour.
    let mut key: Vec<Span> = (0..cables)
        .map(|j| {
            Span::styled(
                format!(" T{}", j + 1),
                Style::new().fg(cable_color(j)).bold(),
            )
        })
        .collect();
    key.push(Span::raw(" "));
    let block = block.title_top(Line::from(key).right_aligned());
    let chart = Chart::new(datasets)
        .block(block)
        .legend_position(None)
        .x_axis(
            Axis::default()
                .title("s")
                .style(Style::new().fg(Color::DarkGray))
                .bounds([t0, t1])
                .labels([format!("{t0:.0}"), format!("{t1:.0}")]),
        )
        .y_axis(
            Axis::default()
                .style(Style::new().fg(Color::DarkGray))
                .bounds([0.0, scale])
                .labels([
                    "0".to_string(),
                    format!("{}", scale / 2.0),
                    format!("{scale}"),
                ]),
        );
    frame.render_widget(chart.white(), area);
}
