//! Drawing: `draw(frame, &app)` lays the panes out for the terminal's size and renders them.
//! It only reads the app, so any state can be drawn into a test backend.

mod cables;
mod disks;
mod header;
mod history;
mod overlay;
mod shape;
mod status;

use super::app::{App, Pane};
use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// The smallest terminal the app draws in; below it, it asks for a larger window.
pub const MIN_WIDTH: u16 = 80;
pub const MIN_HEIGHT: u16 = 24;

/// Rows above and below the body: the two header lines, the message and the help bar.
const CHROME_ROWS: u16 = 4;
/// The least heights of the side view and the history chart in the right column, and of the
/// history in the left column's spare rows.
const SHAPE_MIN_ROWS: u16 = 12;
const HISTORY_MIN_ROWS: u16 = 8;
const HISTORY_LEFT_MIN_ROWS: u16 = 7;

/// Where each pane goes.
#[derive(Debug, Clone, PartialEq)]
struct Plan {
    sensing: Rect,
    actuating: Rect,
    note: Rect,
    panes: Vec<(Pane, Rect)>,
    /// The tab bar, and the panes that share the area below it (`t` switches).
    tabs: Option<(Rect, Vec<Pane>)>,
}

/// The size the app needs for `app`'s profile: 80x24, or taller for robots with many cables.
pub fn min_size(app: &App) -> (u16, u16) {
    (MIN_WIDTH, MIN_HEIGHT.max(CHROME_ROWS + entry_rows(app)))
}

/// Rows of the left column's entry part: two tables and the note line.
fn entry_rows(app: &App) -> u16 {
    let p = app.profile();
    table_rows(p.sensing.len()) + table_rows(p.actuating.len()) + 1
}

/// A bordered table with a header row and `n` rows.
fn table_rows(n: usize) -> u16 {
    u16::try_from(n).unwrap_or(u16::MAX).saturating_add(3)
}

/// The screen's parts: the header, the body, the message line and the help bar.
fn chrome(area: Rect) -> [Rect; 4] {
    Layout::vertical([
        Constraint::Length(2),
        Constraint::Fill(1),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area)
}

/// The panes that share the right column as tabs on a `width` x `height` terminal (empty when
/// every pane has a place of its own).
pub fn tabs(app: &App, width: u16, height: u16) -> Vec<Pane> {
    let [_, body, _, _] = chrome(Rect::new(0, 0, width, height));
    plan(body, app).tabs.map(|(_, t)| t).unwrap_or_default()
}

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let (min_w, min_h) = min_size(app);
    if area.width < min_w || area.height < min_h {
        too_small(frame, area, (min_w, min_h));
        return;
    }
    let [header_area, body, message_area, help_area] = chrome(area);
    header::draw(frame, header_area, app);
    let plan = plan(body, app);
    cables::draw_sensing(frame, plan.sensing, app);
    cables::draw_actuating(frame, plan.actuating, app);
    cables::draw_note(frame, plan.note, app);
    for &(pane, rect) in &plan.panes {
        match pane {
            Pane::Shape => shape::draw(frame, rect, app),
            Pane::Disks => disks::draw(frame, rect, app),
            Pane::History => history::draw(frame, rect, app),
        }
    }
    if let Some((bar, tabs)) = &plan.tabs {
        let active = plan.panes.last().map(|(p, _)| *p);
        tab_bar(frame, *bar, tabs, active);
    }
    status::draw_message(frame, message_area, app);
    status::draw_help_bar(frame, help_area, app);
    overlay::draw(frame, area, app);
}

/// Left: the cable tables and the note, then the disks and the history while they fit.
/// Right: the side view with whatever did not fit on the left, stacked when there is room,
/// else as tabs.
fn plan(body: Rect, app: &App) -> Plan {
    let p = app.profile();
    let left_w = (body.width * 2 / 5).clamp(37, 56);
    let [left, right] =
        Layout::horizontal([Constraint::Length(left_w), Constraint::Fill(1)]).areas(body);
    let [sensing, actuating, note, mut spare] = Layout::vertical([
        Constraint::Length(table_rows(p.sensing.len())),
        Constraint::Length(table_rows(p.actuating.len())),
        Constraint::Length(1),
        Constraint::Fill(1),
    ])
    .areas(left);

    let hd = table_rows(p.disks.count);
    let mut panes = Vec::new();
    let mut right_panes = vec![Pane::Shape];
    if spare.height >= hd {
        let [d, rest] =
            Layout::vertical([Constraint::Length(hd), Constraint::Fill(1)]).areas(spare);
        panes.push((Pane::Disks, d));
        spare = rest;
    } else {
        right_panes.push(Pane::Disks);
    }
    if spare.height >= HISTORY_LEFT_MIN_ROWS {
        panes.push((Pane::History, spare));
    } else {
        right_panes.push(Pane::History);
    }

    let need = |pane: &Pane| match pane {
        Pane::Shape => SHAPE_MIN_ROWS,
        Pane::Disks => hd,
        Pane::History => HISTORY_MIN_ROWS,
    };
    let mut tabs = None;
    if right_panes.iter().map(need).sum::<u16>() <= right.height {
        // Until there is a history to chart, the side view takes its place.
        if history::points(app) < 2 {
            right_panes.retain(|p| *p != Pane::History);
        }
        let constraints = right_panes.iter().map(|pane| match pane {
            Pane::Shape => Constraint::Fill(1),
            Pane::Disks => Constraint::Length(hd),
            Pane::History => Constraint::Percentage(38),
        });
        let areas = Layout::vertical(constraints).split(right);
        panes.extend(right_panes.iter().copied().zip(areas.iter().copied()));
    } else {
        let [bar, rest] =
            Layout::vertical([Constraint::Length(1), Constraint::Fill(1)]).areas(right);
        let active = if right_panes.contains(&app.view_tab) {
            app.view_tab
        } else {
            right_panes[0]
        };
        panes.push((active, rest));
        tabs = Some((bar, right_panes));
    }
    Plan {
        sensing,
        actuating,
        note,
        panes,
        tabs,
    }
}

/// ` t  [Side view]  Disks  History`: the pane shown in brackets.
fn tab_bar(frame: &mut Frame, area: Rect, tabs: &[Pane], active: Option<Pane>) {
    let mut spans = vec![Span::styled(
        " t ",
        Style::new().fg(Color::Black).bg(Color::Gray),
    )];
    for &t in tabs {
        spans.push(if Some(t) == active {
            Span::styled(format!(" [{}]", t.label()), Style::new().bold().yellow())
        } else {
            Span::styled(format!("  {} ", t.label()), Style::new().fg(Color::Gray))
        });
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

fn too_small(frame: &mut Frame, area: Rect, (w, h): (u16, u16)) {
    let text = vec![
        Line::from("enlarge the window".bold()),
        Line::from(format!(
            "cablescope needs {w}x{h}; this terminal is {}x{}",
            area.width, area.height
        )),
        Line::from("Ctrl-C quits"),
    ];
    let top = area.height.saturating_sub(3) / 2;
    let [_, middle] = Layout::vertical([Constraint::Length(top), Constraint::Fill(1)]).areas(area);
    frame.render_widget(
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true }),
        middle,
    );
}

/// `(label, value)` pairs of a header line, `label` dim.
fn labelled<'a>(label: &'a str, value: Span<'a>) -> [Span<'a>; 2] {
    [Span::styled(label, Style::new().fg(Color::DarkGray)), value]
}

/// A block title: ` text `.
fn title(text: &str) -> Line<'static> {
    Line::from(format!(" {text} ")).bold()
}
