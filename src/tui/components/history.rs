//! The history of the estimated tensions over the session (`tension_plot`): every cable's
//! tension, the selected cable's band T +- sd (`c` selects), at the session's fixed full
//! scale, the key below the plot, never over it; in ASCII mode the selected cable's values beside the chart as a table (time,
//! tension, sd), newest first, so a terminal without colour or braille can read them.

use super::super::app::App;
use super::super::app::commands::Command;
use super::super::keys::{KeyRow, char};
use super::super::scale;
use super::super::view::Glyphs;
use super::cables::{cable_color, fit_number};
use super::history_inspect;
use super::tension_plot::{self, Plot, Trace};
use super::widgets::title;
use crate::session::LogRow;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};

/// `c`: the cable whose band and values the history shows (among the command keys).
pub const CABLE_KEY: KeyRow<Command> =
    KeyRow::new("c", "history cable", &[(char('c'), Command::HistoryCable)]);

/// `h`: the next quantity the history charts.
pub const CHART_KEY: KeyRow<Command> =
    KeyRow::new("h", "history chart", &[(char('h'), Command::HistoryChart)]);

/// What the history charts: `h` goes from one to the next.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum HistoryChart {
    /// Every actuating cable's estimated tension, the selected one's band.
    #[default]
    Tensions,
    /// Every sensing cable's measured displacement, as read (signed, about 0).
    Displacements,
    /// The fit's RMS residual over the sensing cables, against the declared sigma.
    Residual,
}

impl HistoryChart {
    /// The chart after this one (`h`).
    pub fn next(self) -> HistoryChart {
        match self {
            HistoryChart::Tensions => HistoryChart::Displacements,
            HistoryChart::Displacements => HistoryChart::Residual,
            HistoryChart::Residual => HistoryChart::Tensions,
        }
    }

    /// The box's heading, long and short.
    fn headings(self) -> [&'static str; 2] {
        match self {
            HistoryChart::Tensions => ["Tensions over the session (N)", "Tensions (N)"],
            HistoryChart::Displacements => {
                ["Displacements over the session (mm)", "Displacements (mm)"]
            }
            HistoryChart::Residual => ["RMS residual over the session (mm)", "Residual (mm)"],
        }
    }
}

/// The value table's columns: time [s], tension [N], sd [N], one space apart.
const TABLE_COLUMNS: [usize; 3] = [7, 6, 5];
/// The table's width with its border.
const TABLE_W: u16 = 7 + 1 + 6 + 1 + 5 + 2;
/// The narrowest chart drawn beside the table.
const CHART_MIN_W: u16 = 24;

/// One estimate of the selected cable: (elapsed s, tension N, sd N).
type Point = (f64, f64, Option<f64>);
/// A line of the chart: (elapsed s, N) points.
type Series = Vec<(f64, f64)>;

/// Draws the history of the tensions into `area`.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let chart = app.history_chart();
    let heading = |width: u16| {
        let [long, short] = chart.headings();
        if usize::from(width) >= long.len() + 4 {
            long
        } else {
            short
        }
    };
    let block = Block::bordered().title(title(heading(area.width)));
    if app.history_points() < 2 {
        let text = "the history appears from the second estimate";
        let text = Paragraph::new(text).wrap(Wrap { trim: true });
        frame.render_widget(text.fg(Color::DarkGray).block(block), area);
        return;
    }
    if chart != HistoryChart::Tensions {
        draw_readings(frame, area, app, block, chart);
        return;
    }
    let cables = app.profile().actuating.len();
    let selected = app.history_cable().min(cables.saturating_sub(1));
    let chart_area = if app.glyphs == Glyphs::Ascii && area.width >= TABLE_W + CHART_MIN_W {
        let [chart, table] =
            Layout::horizontal([Constraint::Fill(1), Constraint::Length(TABLE_W)]).areas(area);
        draw_table(frame, table, &points(app.rows(), selected), selected);
        chart
    } else {
        area
    };
    let block = Block::bordered().title(title(heading(chart_area.width)));
    draw_chart(frame, chart_area, app, block, selected);
}

/// The selected cable's estimates, oldest first.
fn points(rows: &[LogRow], j: usize) -> Vec<Point> {
    rows.iter()
        .filter_map(|r| {
            let v = r.values.as_ref()?;
            let t = *v.tensions_n.get(j)?;
            let sd = v.tensions_sd_n.get(j).copied().flatten();
            t.is_finite()
                .then_some((r.meta.elapsed_s, t, sd.filter(|s| s.is_finite())))
        })
        .collect()
}

fn draw_chart(frame: &mut Frame, area: Rect, app: &App, block: Block, selected: usize) {
    let cables = app.profile().actuating.len();
    let lines = Lines {
        all: (0..cables).map(|j| points(app.rows(), j)).collect(),
        colours: (0..cables).map(cable_color).collect(),
        range: (0.0, app.tension_scale_n()),
        band_of: Some(selected),
        key: key(cables, selected, app.glyphs == Glyphs::Ascii, area.width),
        unit: "N",
    };
    draw_lines(frame, area, app, block, lines);
}

/// The sensing cables' displacements, or the fit's RMS residual, over the session: at a
/// scale that only grows (1, 2 or 5 times a power of ten above the largest so far), the
/// displacements about 0.
fn draw_readings(frame: &mut Frame, area: Rect, app: &App, block: Block, chart: HistoryChart) {
    let rows = app.rows();
    let sensing = app.profile().sensing.len();
    let ascii = app.glyphs == Glyphs::Ascii;
    let (all, names): (Vec<Vec<Point>>, Vec<String>) = match chart {
        HistoryChart::Residual => {
            let rms = rows
                .iter()
                .filter_map(|r| Some((r.meta.elapsed_s, r.values.as_ref()?.rms_mm, None)))
                .filter(|p| p.1.is_finite())
                .collect();
            (vec![rms], vec!["rms".into()])
        }
        _ => (0..sensing)
            .map(|j| {
                let p = rows
                    .iter()
                    .filter_map(|r| Some((r.meta.elapsed_s, *r.meta.measured_mm.get(j)?, None)))
                    .filter(|p: &Point| p.1.is_finite())
                    .collect();
                (p, format!("d{}", j + 1))
            })
            .unzip(),
    };
    let largest = all.iter().flatten().fold(0.0, |m: f64, p| m.max(p.1.abs()));
    let range = match chart {
        HistoryChart::Residual => (0.0, scale::round_up(largest.max(0.01))),
        _ => {
            let s = scale::round_up(largest.max(0.1));
            (-s, s)
        }
    };
    let colours: Vec<Color> = (0..all.len()).map(cable_color).collect();
    let grey = Style::new().fg(Color::DarkGray);
    let mut spans: Vec<Span> = Vec::new();
    for (j, name) in names.iter().enumerate() {
        let name = if ascii {
            format!("{}={name}", j + 1)
        } else {
            name.clone()
        };
        spans.push(Span::raw(" "));
        spans.push(Span::styled(name, Style::new().fg(colours[j])));
    }
    spans.push(Span::styled(" · h chart ", grey));
    let room = usize::from(area.width.saturating_sub(2));
    let key = if spans.iter().map(Span::width).sum::<usize>() <= room {
        Line::from(spans)
    } else {
        Line::default()
    };
    let lines = Lines {
        all,
        colours,
        range,
        band_of: None,
        key,
        unit: "mm",
    };
    draw_lines(frame, area, app, block, lines);
}

/// What one chart of the history draws: a line of points per cable, their colours, the
/// value range, whose band (T +- sd) is drawn, the bottom line and the values' unit.
struct Lines {
    all: Vec<Vec<Point>>,
    colours: Vec<Color>,
    range: (f64, f64),
    band_of: Option<usize>,
    key: Line<'static>,
    unit: &'static str,
}

/// Draws `lines` in `block` over the session, or while inspecting over the zoomed window
/// about the cursor (its readout in the last rows), the notes marked on the top row.
fn draw_lines(frame: &mut Frame, area: Rect, app: &App, block: Block, lines: Lines) {
    let (floor, scale) = lines.range;
    let session = lines
        .all
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(a, b), &(t, _, _)| {
            (a.min(t), b.max(t))
        });
    // While inspecting, the window the zoom keeps about the cursor.
    let inspect = app.history_inspect();
    let inspecting = app.history_inspectable();
    let (w0, w1) = if inspecting {
        inspect.window(app.rows(), session)
    } else {
        session
    };
    let within = |t: f64| t >= w0 - 1e-9 && t <= w1 + 1e-9;
    let raw: Vec<Vec<Point>> = lines
        .all
        .iter()
        .map(|p| p.iter().copied().filter(|&(t, _, _)| within(t)).collect())
        .collect();
    let cursor_row = inspect.row(app.rows()).filter(|_| inspecting);
    let notes: Vec<f64> = app
        .rows()
        .iter()
        .filter(|r| !r.meta.note.is_empty() && within(r.meta.elapsed_s))
        .map(|r| r.meta.elapsed_s)
        .collect();
    let over = raw.iter().flatten().any(|&(_, v, _)| v > scale);
    // A value above the full scale runs along the top: the scale is never changed.
    let series: Vec<Series> = raw
        .iter()
        .map(|p| {
            p.iter()
                .map(|&(s, v, _)| (s, v.clamp(floor, scale)))
                .collect()
        })
        .collect();
    let band = lines
        .band_of
        .map(|j| band(&raw[j], scale))
        .unwrap_or_default();
    let band_colour = cable_color(lines.band_of.unwrap_or(0));
    let (t0, t1) = if inspecting { (w0, w1) } else { session };
    let ascii = app.glyphs == Glyphs::Ascii;
    let mut block = block.title_bottom(lines.key);
    if over {
        block = block.title_top(
            Line::from(format!(" above {scale} {}: at the top ", lines.unit))
                .right_aligned()
                .fg(Color::Red),
        );
    }
    let mut inner = block.inner(area);
    frame.render_widget(block, area);
    // The readout of the row under the cursor, in the chart's last rows (at most 3, and the
    // chart keeps 3 of its own).
    if let Some(row) = cursor_row {
        let width = usize::from(inner.width).max(1);
        let text = wrap_words(&history_inspect::readout(row), width);
        let n = (text.len() as u16)
            .min(3)
            .min(inner.height.saturating_sub(3));
        let [chart, below] =
            Layout::vertical([Constraint::Fill(1), Constraint::Length(n)]).areas(inner);
        let text: Vec<Line> = text
            .into_iter()
            .take(usize::from(n))
            .map(|l| Line::from(l).fg(Color::Yellow))
            .collect();
        frame.render_widget(Paragraph::new(text), below);
        inner = chart;
    }
    let plot = Plot {
        traces: series
            .iter()
            .enumerate()
            .map(|(j, points)| Trace {
                points,
                colour: lines.colours[j],
                mark: char::from_digit(j as u32 + 1, 10).unwrap_or('+'),
            })
            .collect(),
        band: (&band.0, &band.1, band_colour),
        time: (t0, t1),
        floor,
        scale,
        ascii,
        cursor: cursor_row.map(|r| r.meta.elapsed_s),
        notes: &notes,
    };
    tension_plot::draw(frame.buffer_mut(), inner, &plot);
}

/// The bottom line: the selected cable's band, the key (each cable's name in its colour, in
/// ASCII its mark: `1=T1`) and `c`, as much of it as `width` holds whole (the band alone
/// before the key alone: the ASCII marks are the cables' numbers).
fn key(cables: usize, selected: usize, ascii: bool, width: u16) -> Line<'static> {
    let grey = Style::new().fg(Color::DarkGray);
    let names: Vec<Span> = (0..cables)
        .flat_map(|j| {
            let name = if ascii {
                format!("{}=T{}", j + 1, j + 1)
            } else {
                format!("T{}", j + 1)
            };
            [
                Span::raw(" "),
                Span::styled(name, Style::new().fg(cable_color(j))),
            ]
        })
        .collect();
    let band = Span::styled(format!(" band T{} +- sd ", selected + 1), grey);
    let dot = Span::styled("·", grey);
    let forms = [
        [
            vec![band.clone(), dot.clone()],
            names.clone(),
            vec![Span::styled(" · c cable ", grey)],
        ]
        .concat(),
        [vec![band.clone(), dot], names.clone(), vec![Span::raw(" ")]].concat(),
        vec![band],
        [names, vec![Span::raw(" ")]].concat(),
    ];
    let room = usize::from(width.saturating_sub(2));
    forms
        .into_iter()
        .find(|f| f.iter().map(Span::width).sum::<usize>() <= room)
        .map(Line::from)
        .unwrap_or_default()
}

/// `text` in lines of at most `width` characters, broken between words.
fn wrap_words(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.chars().take(width).collect()),
        }
    }
    lines
}

/// The band's edges T + sd and T - sd of the points that have an sd, within 0..`scale`.
pub fn band(points: &[Point], scale: f64) -> (Series, Series) {
    points
        .iter()
        .filter_map(|&(s, t, sd)| {
            let sd = sd?;
            Some((
                (s, (t + sd).clamp(0.0, scale)),
                (s, (t - sd).clamp(0.0, scale)),
            ))
        })
        .unzip()
}

/// The selected cable's values, newest first, as many as the rows allow.
fn draw_table(frame: &mut Frame, area: Rect, points: &[Point], selected: usize) {
    let block = Block::bordered().title(title(&format!("T{}", selected + 1)));
    let rows = usize::from(area.height.saturating_sub(3));
    let [tw, nw, sw] = TABLE_COLUMNS;
    let mut lines = vec![
        Line::from(format!("{:>tw$} {:>nw$} {:>sw$}", "t s", "T N", "sd")).fg(Color::DarkGray),
    ];
    lines.extend(points.iter().rev().take(rows).map(|&(s, t, sd)| {
        Line::from(format!(
            "{:>tw$} {:>nw$} {:>sw$}",
            fit_number(Some(s), tw, false),
            fit_number(Some(t), nw, false),
            fit_number(sd, sw, false),
        ))
    }));
    frame.render_widget(Paragraph::new(lines).block(block), area);
}
