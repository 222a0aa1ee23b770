//! The two header lines: profile, source and log file; solver status and last solve.

use super::super::app::App;
use super::super::live::{Link, Live};
use super::super::picker::slack_label;
use super::super::profiles::ProfileSource;
use super::widgets::labelled;
use crate::estimate::{Quality, SlackChoice};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use std::time::Duration;
use time::UtcOffset;
use time::macros::format_description;

const SEP: &str = " │ ";

pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let lines = vec![source_line(app), status_line(app)];
    frame.render_widget(Paragraph::new(lines), area);
}

fn source_line(app: &App) -> Line<'static> {
    let origin = match app.profile_source() {
        ProfileSource::BuiltIn(_) => "built-in".to_string(),
        ProfileSource::File(p) => p
            .file_name()
            .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
    };
    let log = match (app.log_error(), app.log_file_name()) {
        (Some(_), _) => Span::styled(
            "NOT WRITTEN (see below)",
            Style::new().fg(Color::Red).bold(),
        ),
        (None, Some(name)) => Span::raw(name),
        (None, None) => Span::styled(
            "none yet (first estimate)",
            Style::new().fg(Color::DarkGray),
        ),
    };
    let mut spans = vec![
        Span::raw(" "),
        Span::raw(app.profile().name.clone()).bold(),
        Span::styled(format!(" · {origin}"), Style::new().fg(Color::DarkGray)),
        Span::raw(SEP),
    ];
    match app.live() {
        Some(live) => spans.extend(live_source(live)),
        None => spans.extend(labelled("source ", Span::raw(app.source().to_string()))),
    }
    spans.push(Span::raw(SEP));
    spans.extend(labelled("log ", log));
    Line::from(spans)
}

/// `source demo · 50/s`, `source /tmp/x · DISCONNECTED, retrying`.
fn live_source(live: &Live) -> Vec<Span<'static>> {
    let state = match live.link() {
        Link::Starting => Span::styled(" · starting", Style::new().fg(Color::Yellow)),
        Link::Connected => Span::styled(
            format!(" · {}/s", live.rate_hz()),
            Style::new().fg(Color::Green),
        ),
        Link::Disconnected(_) => Span::styled(
            " · disconnected, retrying",
            Style::new().fg(Color::Red).bold(),
        ),
        Link::Ended => Span::styled(" · ended", Style::new().fg(Color::Yellow)),
    };
    let [label, value] = labelled("source ", Span::raw(live.label()).bold());
    vec![label, value, state]
}

/// `rows 1234 · not estimated 0 · bad lines 2`: what became of the stream's samples.
fn live_counts(live: &Live) -> Vec<Span<'static>> {
    let warn = |n: u64| {
        if n > 0 {
            Style::new().fg(Color::Yellow).bold()
        } else {
            Style::new()
        }
    };
    vec![
        Span::raw(SEP),
        Span::raw(format!("rows {}", live.rows())),
        Span::styled(
            format!(" · not estimated {}", live.not_estimated()),
            warn(live.not_estimated()),
        ),
        Span::styled(
            format!(" · bad lines {}", live.bad_lines()),
            warn(live.bad_lines()),
        ),
    ]
}

fn status_line(app: &App) -> Line<'static> {
    let mut line = estimate_status(app);
    if let Some(live) = app.live() {
        // The counts go right after the quality, where a narrow terminal still shows them.
        let at = line
            .spans
            .iter()
            .position(|s| s.content == SEP)
            .unwrap_or(line.spans.len());
        let tail = line.spans.split_off(at);
        line.spans.extend(live_counts(live));
        line.spans.extend(tail);
    }
    line
}

fn estimate_status(app: &App) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    let slack = match app.slack() {
        SlackChoice::Auto => "auto".to_string(),
        fixed => slack_label(fixed),
    };
    let Some(shown) = app.last() else {
        spans.push(Span::styled(
            "no estimate yet",
            Style::new().fg(Color::DarkGray),
        ));
        spans.push(Span::raw(SEP));
        spans.extend(labelled("slack ", Span::raw(slack)));
        return Line::from(spans);
    };
    let e = &shown.estimate;
    let color = match e.quality {
        Quality::Good => Color::Green,
        Quality::Poor(_) => Color::Yellow,
        Quality::Failed(_) => Color::Red,
    };
    spans.push(Span::styled(
        e.quality.label(),
        Style::new().fg(color).bold(),
    ));
    if e.rms_mm.is_finite() {
        spans.push(Span::raw(format!(" · rms {:.4} mm", e.rms_mm)));
    }
    if app.inputs_changed() {
        spans.push(Span::styled(
            " (fields changed since)",
            Style::new().fg(Color::Yellow),
        ));
    }
    spans.push(Span::raw(SEP));
    let at = shown
        .at
        .to_offset(UtcOffset::UTC)
        .format(format_description!("[hour]:[minute]:[second]"))
        .unwrap_or_default();
    spans.extend(labelled(
        "solved ",
        Span::raw(format!("{at} UTC in {}", duration_text(shown.solve))),
    ));
    spans.push(Span::raw(SEP));
    let slack_now = e
        .slack_numbers()
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(";");
    let slack_now = if slack_now.is_empty() {
        "-".into()
    } else {
        slack_now
    };
    spans.extend(labelled(
        "slack ",
        Span::raw(format!("{slack_now} ({slack})")),
    ));
    if let Some(reason) = e.quality.reason() {
        spans.push(Span::raw(SEP));
        spans.push(Span::styled(reason.to_string(), Style::new().fg(color)));
    }
    Line::from(spans)
}

/// `850 us`, `12.3 ms`, `1.25 s`.
pub fn duration_text(d: Duration) -> String {
    let us = d.as_secs_f64() * 1e6;
    if us < 1000.0 {
        format!("{us:.0} us")
    } else if us < 1e6 {
        format!("{:.1} ms", us / 1e3)
    } else {
        format!("{:.2} s", us / 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_naturally() {
        assert_eq!(duration_text(Duration::from_micros(850)), "850 us");
        assert_eq!(duration_text(Duration::from_micros(12_340)), "12.3 ms");
        assert_eq!(duration_text(Duration::from_millis(1250)), "1.25 s");
    }
}
