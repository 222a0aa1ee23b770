//! The two header lines, what matters first: the link state and rate, the fit in its colour,
//! the log file, the profile; then the stream's counts, the tare, the last solve and the
//! slack cables. A part that does not fit is shortened (paths from the left), then left out,
//! least important first: nothing is cut. The fit's reason is in the message lines.

use super::super::app::App;
use super::super::live::{Link, Live, LiveSpec};
use super::super::profiles::ProfileSource;
use super::slack::slack_label;
use super::widgets::labelled;
use crate::estimate::uncertainty::FIT_TEST_ALPHA;
use crate::estimate::{Estimate, Quality, SlackChoice};
use crate::stream::control::on_off;
use crate::stream::ports::{Link as PortLink, PortState, describe_all, hms};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use std::time::Duration;
use time::UtcOffset;
use time::macros::format_description;

const SEP: &str = " │ ";

/// Draws the two header lines into `area`.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let width = usize::from(area.width);
    let lines = vec![fit(width, first_line(app)), fit(width, second_line(app))];
    frame.render_widget(Paragraph::new(lines), area);
}

/// A part of a header line: its texts from the fullest to the shortest, and how much it
/// matters (0 first): what does not fit is shortened, then left out, least important first.
pub struct Part {
    priority: u8,
    forms: Vec<Vec<Span<'static>>>,
}

impl Part {
    /// A part of priority `priority` with its `forms`, the fullest first.
    pub fn new(priority: u8, forms: Vec<Vec<Span<'static>>>) -> Part {
        Part { priority, forms }
    }
}

fn spans_width(spans: &[Span]) -> usize {
    spans.iter().map(Span::width).sum()
}

/// The parts in their order, each in the fullest form the width allows; a part is never cut.
pub fn fit(width: usize, parts: Vec<Part>) -> Line<'static> {
    let mut chosen: Vec<Option<usize>> = parts.iter().map(|_| Some(0)).collect();
    let total = |chosen: &[Option<usize>]| {
        let shown: Vec<usize> = chosen
            .iter()
            .zip(&parts)
            .filter_map(|(c, p)| c.map(|k| spans_width(&p.forms[k])))
            .collect();
        1 + shown.iter().sum::<usize>() + SEP.chars().count() * shown.len().saturating_sub(1)
    };
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(parts[i].priority));
    'shrink: for &i in &order {
        while total(&chosen) > width {
            chosen[i] = match chosen[i] {
                Some(k) if k + 1 < parts[i].forms.len() => Some(k + 1),
                _ => None,
            };
            if chosen[i].is_none() {
                continue 'shrink;
            }
        }
        break;
    }
    let mut spans = vec![Span::raw(" ")];
    for (c, part) in chosen.iter().zip(parts) {
        if let Some(k) = c {
            if spans.len() > 1 {
                spans.push(Span::raw(SEP));
            }
            spans.extend(part.forms.into_iter().nth(*k).unwrap_or_default());
        }
    }
    Line::from(spans)
}

/// `text` in at most `max` characters, shortened from the left: `...A50285BI-if00-port0`.
pub fn shorten_left(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_string();
    }
    let keep = max.saturating_sub(3);
    let tail: String = text.chars().skip(n - keep).collect();
    format!("...{tail}")
}

/// The forms of a long name: whole, then shortened from the left to 40, 24 and 16 characters.
fn name_forms(text: &str) -> Vec<String> {
    let mut forms = vec![text.to_string()];
    for max in [40, 24, 16] {
        let short = shorten_left(text, max);
        if short.chars().count() < forms.last().map_or(usize::MAX, |f| f.chars().count()) {
            forms.push(short);
        }
    }
    forms
}

/// The DTR and RTS the operator set (`S`, then ^D or ^R): `DTR off RTS on`, with a gauge per
/// channel each port's with its channel, `d2 DTR off` (None: none set).
fn modem_lines(live: &Live) -> Option<String> {
    let gauges = matches!(live.spec(), LiveSpec::Gauges { .. });
    let texts: Vec<String> = live
        .command_ports()
        .iter()
        .enumerate()
        .filter_map(|(k, name)| {
            let set: Vec<String> = ["DTR", "RTS"]
                .iter()
                .zip(live.modem_lines(k))
                .filter_map(|(line, on)| on.map(|on| format!("{line} {}", on_off(on))))
                .collect();
            if set.is_empty() {
                return None;
            }
            let channel = name.split(' ').next().filter(|_| gauges);
            Some(
                channel
                    .into_iter()
                    .map(str::to_string)
                    .chain(set)
                    .collect::<Vec<_>>()
                    .join(" "),
            )
        })
        .collect();
    (!texts.is_empty()).then(|| texts.join(", "))
}

/// Link state and rate, the fit, the log file, the profile.
fn first_line(app: &App) -> Vec<Part> {
    let mut parts = Vec::new();
    if let Some(live) = app.live() {
        parts.push(live_source(live, app.paused()));
    }
    parts.push(fit_status(app));
    let log = match (app.log_error(), app.log_path()) {
        (Some(_), _) => vec![vec![Span::styled(
            "log NOT WRITTEN (see below)",
            Style::new().fg(Color::Red).bold(),
        )]],
        (None, Some(path)) => {
            let name = path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into(),
            );
            name_forms(&name)
                .into_iter()
                .map(|n| labelled("log ", Span::raw(n)).to_vec())
                .collect()
        }
        (None, None) => vec![
            labelled(
                "log ",
                Span::styled(
                    "none yet (first estimate)",
                    Style::new().fg(Color::DarkGray),
                ),
            )
            .to_vec(),
            labelled(
                "log ",
                Span::styled("none yet", Style::new().fg(Color::DarkGray)),
            )
            .to_vec(),
        ],
    };
    parts.push(Part::new(2, log));
    let origin = match app.profile_source() {
        ProfileSource::BuiltIn(_) => "built-in".to_string(),
        ProfileSource::File(p) => p
            .file_name()
            .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
    };
    let name = app.profile().name.clone();
    parts.push(Part::new(
        3,
        vec![
            vec![
                Span::raw(name.clone()).bold(),
                Span::styled(format!(" · {origin}"), Style::new().fg(Color::DarkGray)),
            ],
            vec![Span::raw(name).bold()],
        ],
    ));
    if app.live().is_none() {
        parts.push(Part::new(
            4,
            vec![labelled("source ", Span::raw(app.source().to_string())).to_vec()],
        ));
    }
    parts
}

/// `source demo · 50/s`, `source ...-if00-port0 · disconnected, retrying`, `· paused`.
fn live_source(live: &Live, paused: bool) -> Part {
    let state = match live.link() {
        Link::Starting => Span::styled(" · starting", Style::new().fg(Color::Yellow)),
        Link::Connected if paused => Span::styled(
            format!(" · {}/s · paused", live.rate_hz()),
            Style::new().fg(Color::Yellow).bold(),
        ),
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
    let state = match live.mostly_bad() {
        Some(why) => Span::styled(format!(" · {why}"), Style::new().fg(Color::Red).bold()),
        None => state,
    };
    // A replay's position (the replay helper's hook): `· row 12 of 240` before the state.
    let state = match live.replay() {
        Some(r) => Span::styled(
            format!(" · row {} of {}{}", r.position(), r.len(), state.content),
            state.style,
        ),
        None => state,
    };
    if !live.ports().is_empty() {
        return gauges_source(live.ports(), state);
    }
    let forms = name_forms(&live.label())
        .into_iter()
        .map(|label| {
            let [l, v] = labelled("source ", Span::raw(label).bold());
            vec![l, v, state.clone()]
        })
        .collect();
    Part::new(0, forms)
}

/// A gauge per channel: `source 3 gauges · 10/s · d1 live, d2 OUT since 14:05:09 UTC, d3
/// live`, red while one is out; shorter, `d2 OUT 14:05:09`.
fn gauges_source(ports: &[PortState], state: Span<'static>) -> Part {
    let out = ports.iter().any(|p| !p.link.waited_for());
    let silent = ports
        .iter()
        .any(|p| matches!(p.link, PortLink::Silent { .. }));
    let style = match (out, silent) {
        (true, _) => Style::new().fg(Color::Red).bold(),
        (false, true) => Style::new().fg(Color::Yellow).bold(),
        (false, false) => Style::new().fg(Color::Green),
    };
    let short: Vec<String> = ports
        .iter()
        .map(|p| match &p.link {
            PortLink::Out { since, .. } => format!("{} OUT {}", p.channel, hms(*since)),
            PortLink::Silent { since } => format!("{} silent {}", p.channel, hms(*since)),
            _ => p.describe(),
        })
        .collect();
    let gauges = format!("{} gauges", ports.len());
    let forms = [describe_all(ports), short.join(", ")]
        .into_iter()
        .flat_map(|states| {
            let states = Span::styled(format!(" · {states}"), style);
            let [l, v] = labelled("source ", Span::raw(gauges.clone()).bold());
            [
                vec![l, v, state.clone(), states.clone()],
                vec![Span::raw(gauges.clone()).bold(), states],
            ]
        })
        .collect();
    Part::new(0, forms)
}

/// The fit of the estimate on screen in its colour, with the RMS.
fn fit_status(app: &App) -> Part {
    let Some(shown) = app.last() else {
        return Part::new(
            1,
            vec![vec![Span::styled(
                "no estimate yet",
                Style::new().fg(Color::DarkGray),
            )]],
        );
    };
    let e = &shown.estimate;
    let label = Span::styled(
        e.quality.label(),
        Style::new().fg(quality_color(&e.quality)).bold(),
    );
    // Kept on screen after the device went away: stale first, the fit dimmed.
    if let Some(since) = app.stale_since() {
        let dim = Style::new().fg(Color::DarkGray);
        let stale = Span::styled(
            format!("stale since {} UTC", clock_time(since)),
            Style::new().fg(Color::Yellow).bold(),
        );
        let fit = Span::styled(format!(" · {}", e.quality.label()), dim);
        return Part::new(
            1,
            vec![
                vec![stale.clone(), fit],
                vec![stale],
                vec![Span::styled("stale", dim)],
            ],
        );
    }
    let changed = app
        .inputs_changed()
        .then(|| Span::styled(" (fields changed since)", Style::new().fg(Color::Yellow)));
    let old = shown.old_row.map(|n| {
        Span::styled(
            format!("row {n} (old) · "),
            Style::new().fg(Color::Cyan).bold(),
        )
    });
    let test = fit_test_span(e);
    let mut full: Vec<Span> = old.iter().cloned().chain([label.clone()]).collect();
    if e.rms_mm.is_finite() {
        full.push(Span::raw(format!(" · rms {:.4} mm", e.rms_mm)));
    }
    full.extend(test.clone());
    full.extend(changed.clone());
    let mut middle: Vec<Span> = old.iter().cloned().chain([label.clone()]).collect();
    middle.extend(test);
    middle.extend(changed.clone());
    let mut short: Vec<Span> = old.into_iter().chain([label]).collect();
    short.extend(changed);
    Part::new(1, vec![full, middle, short])
}

/// ` · chi2 3.1 / 2 dof` in the colour of the fit test (green: passed, red: the readings do
/// not fit), or ` · no test (0 dof)`; nothing for a failed estimate.
fn fit_test_span(e: &Estimate) -> Option<Span<'static>> {
    if !e.converged() || !e.chi2.is_finite() {
        return None;
    }
    if e.dof == 0 {
        return Some(Span::styled(
            " · no test (0 dof)",
            Style::new().fg(Color::DarkGray),
        ));
    }
    let passed = e.p_value.is_some_and(|p| p >= FIT_TEST_ALPHA);
    let color = if passed { Color::Green } else { Color::Red };
    Some(Span::styled(
        format!(" · chi2 {:.1} / {} dof", e.chi2, e.dof),
        Style::new().fg(color),
    ))
}

fn quality_color(q: &Quality) -> Color {
    match q {
        Quality::Good | Quality::Untested => Color::Green,
        Quality::Poor(_) => Color::Red,
        Quality::Failed(_) => Color::Red,
    }
}

/// A time of day in UTC, `14:05:09`.
fn clock_time(at: time::OffsetDateTime) -> String {
    at.to_offset(UtcOffset::UTC)
        .format(format_description!("[hour]:[minute]:[second]"))
        .unwrap_or_default()
}

/// `rows 1234 · not estimated 0 · bad lines 2`: what became of the stream's samples.
fn live_counts(live: &Live) -> Part {
    let warn = |n: u64| {
        if n > 0 {
            Style::new().fg(Color::Yellow).bold()
        } else {
            Style::new()
        }
    };
    let full = vec![
        Span::raw(format!("rows {}", live.rows())),
        Span::styled(
            format!(" · not estimated {}", live.not_estimated()),
            warn(live.not_estimated()),
        ),
        Span::styled(
            format!(" · bad lines {}", live.bad_lines()),
            warn(live.bad_lines()),
        ),
    ];
    Part::new(0, vec![full])
}

/// The stream's counts, the tare, when the estimate was solved, the slack cables.
fn second_line(app: &App) -> Vec<Part> {
    let mut parts = Vec::new();
    if let Some(live) = app.live() {
        parts.push(live_counts(live));
        if let Some(lines) = modem_lines(live) {
            parts.push(Part::new(
                1,
                vec![vec![Span::styled(lines, Style::new().fg(Color::Cyan))]],
            ));
        }
        if live.pipeline.tare().is_some() {
            parts.push(Part::new(
                1,
                vec![vec![Span::styled("tared", Style::new().fg(Color::Cyan))]],
            ));
        }
    }
    let slack = match app.slack() {
        SlackChoice::Auto => "auto".to_string(),
        fixed => slack_label(fixed),
    };
    // What the fit weighs the readings with: `noise 0.02 + model 0.23 mm`, cyan when set with
    // `n` rather than the profile's.
    let e = app.estimator();
    let label = crate::estimate::readings_label(e.noise_mm(), e.model_error_mm());
    let readings = match (app.noise_mm(), app.model_error_mm()) {
        (None, None) => Span::raw(label),
        _ => Span::styled(label, Style::new().fg(Color::Cyan)),
    };
    parts.push(Part::new(2, vec![vec![readings]]));
    let Some(shown) = app.last() else {
        parts.push(Part::new(
            3,
            vec![labelled("slack ", Span::raw(slack)).to_vec()],
        ));
        return parts;
    };
    let e = &shown.estimate;
    let at = clock_time(shown.at);
    parts.push(Part::new(
        2,
        vec![
            labelled(
                "solved ",
                Span::raw(format!("{at} UTC in {}", duration_text(shown.solve))),
            )
            .to_vec(),
            labelled("solved ", Span::raw(format!("{at} UTC"))).to_vec(),
        ],
    ));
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
    parts.push(Part::new(
        1,
        vec![
            labelled("slack ", Span::raw(format!("{slack_now} ({slack})"))).to_vec(),
            labelled("slack ", Span::raw(slack_now)).to_vec(),
        ],
    ));
    parts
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
