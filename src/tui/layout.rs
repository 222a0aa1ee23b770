//! Where each pane goes for a terminal size: the sizes the app and the drawing share. It
//! knows the counts of the profile's cables and disks, not the app, so both can use it.
//!
//! One rule for every size: the left column (two fifths of the width, 38 to 56 columns) holds
//! the cable tables, the note, then the disks and the history while their rows fit; the right
//! column the side view (with the top view beside it from 140 columns) and what did not fit
//! on the left, stacked, or as tabs when too short. Which column a pane is in depends on the
//! height alone, so a pane never changes column or order as the window grows wider; every
//! pane grows with its column, the left one up to 56 columns (wider, a table's numbers would
//! sit far apart). Where each pane goes depends on the terminal's size and the profile only,
//! never on the session's state: an estimate, a poor fit's long reason, a lost device or the
//! history's second point move nothing (the message lines have rows of their own for the
//! height, see [`message_rows`]).

use ratatui::layout::{Constraint, Layout, Rect};

/// The smallest terminal the app draws in; below it, it asks for a larger window.
pub const MIN_WIDTH: u16 = 80;
/// The smallest terminal's height (see [`MIN_WIDTH`]); robots with many cables need more
/// ([`min_size`]).
pub const MIN_HEIGHT: u16 = 24;

/// Rows above and below the body: the two header lines, the message and the help bar.
const CHROME_ROWS: u16 = 4;
/// The most rows the messages take.
const MESSAGE_MAX_ROWS: u16 = 4;
/// The least heights of the side view and the history chart in the right column, and of the
/// history in the left column's spare rows.
const SHAPE_MIN_ROWS: u16 = 12;
const HISTORY_MIN_ROWS: u16 = 8;
const HISTORY_LEFT_MIN_ROWS: u16 = 7;
/// The least width of the left column.
const LEFT_MIN_WIDTH: u16 = 38;
/// The most width of the left column: its tables' numbers stay within a few columns.
const LEFT_MAX_WIDTH: u16 = 56;
/// Terminal rows for each further message row (from [`MIN_HEIGHT`]).
const ROWS_PER_MESSAGE_ROW: u16 = 8;
/// From this width the top (x-y) view is drawn beside the side view.
pub const SIDE_BY_SIDE_WIDTH: u16 = 140;

/// The panes that share the right column as tabs when the terminal is too small to show
/// them all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pane {
    /// The side view.
    #[default]
    Shape,
    /// The top (x-y) view beside the side view, on wide terminals.
    Top,
    /// The disks' bends, planes and twists.
    Disks,
    /// The history of one cable's tension.
    History,
}

impl Pane {
    /// The pane's title: `Side view`, `Top view`, `Disks`, `History`.
    pub fn label(self) -> &'static str {
        match self {
            Pane::Shape => "Side view",
            Pane::Top => "Top view",
            Pane::Disks => "Disks",
            Pane::History => "History",
        }
    }
}

/// What the layout depends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contents {
    /// Sensing cables.
    pub sensing: usize,
    /// The other readings of a sample (encoders, load cells, a tracker's three): a table of
    /// their own below the sensing cables', none when 0.
    pub others: usize,
    /// Actuating cables.
    pub actuating: usize,
    /// Disks.
    pub disks: usize,
    /// The tab shown when panes share the right column.
    pub view_tab: Pane,
}

/// Where each pane goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The sensing cables' table.
    pub sensing: Rect,
    /// The other readings' table (no rows when the profile has none).
    pub others: Rect,
    /// The actuating cables' table.
    pub actuating: Rect,
    /// The note line.
    pub note: Rect,
    /// Every pane on screen, with its area.
    pub panes: Vec<(Pane, Rect)>,
    /// The tab bar, and the panes that share the area below it (`t` switches).
    pub tabs: Option<(Rect, Vec<Pane>)>,
}

/// The size the app needs: 80x24, or taller for robots with many cables.
pub fn min_size(c: &Contents) -> (u16, u16) {
    (MIN_WIDTH, MIN_HEIGHT.max(CHROME_ROWS + entry_rows(c)))
}

/// Rows of the left column's entry part: the tables and the note line.
fn entry_rows(c: &Contents) -> u16 {
    table_rows(c.sensing) + others_rows(c) + table_rows(c.actuating) + 1
}

/// Rows of the other readings' table: none without other readings.
fn others_rows(c: &Contents) -> u16 {
    if c.others == 0 {
        0
    } else {
        table_rows(c.others)
    }
}

/// A bordered table with a header row and `n` rows.
fn table_rows(n: usize) -> u16 {
    u16::try_from(n).unwrap_or(u16::MAX).saturating_add(3)
}

/// The screen's parts: the header, the body, the message lines and the help bar.
pub fn chrome(area: Rect, c: &Contents) -> [Rect; 4] {
    Layout::vertical([
        Constraint::Length(2),
        Constraint::Fill(1),
        Constraint::Length(message_rows(area, c)),
        Constraint::Length(1),
    ])
    .areas(area)
}

/// Rows for the messages: one at 24 rows, one more every `ROWS_PER_MESSAGE_ROW` rows, at
/// most `MESSAGE_MAX_ROWS`, and never the entry part's rows. They depend on the terminal's
/// height alone, not on the messages: a longer message is wrapped into them and ends in `…`
/// when it is cut (the message log, `m`, has it whole), so the panes never move for one.
pub fn message_rows(area: Rect, c: &Contents) -> u16 {
    let by_height = 1 + area.height.saturating_sub(MIN_HEIGHT) / ROWS_PER_MESSAGE_ROW;
    let spare = area.height.saturating_sub(CHROME_ROWS - 1 + entry_rows(c));
    by_height.min(MESSAGE_MAX_ROWS).min(spare).max(1)
}

/// The panes that share the right column as tabs on a `width` x `height` terminal (empty when
/// every pane has a place of its own).
pub fn tabs(c: &Contents, width: u16, height: u16) -> Vec<Pane> {
    let [_, body, _, _] = chrome(Rect::new(0, 0, width, height), c);
    plan(body, c).tabs.map(|(_, t)| t).unwrap_or_default()
}

/// Left: the cable tables and the note, then the disks and the history while they fit.
/// Right: the side view with whatever did not fit on the left, stacked when there is room,
/// else as tabs.
/// The left column's width on a `width`-column body: two fifths, 38 to 56 columns; it never
/// shrinks as the width grows, nor does the right column.
pub fn left_width(width: u16) -> u16 {
    let two_fifths = u16::try_from(u32::from(width) * 2 / 5).unwrap_or(u16::MAX);
    two_fifths.clamp(LEFT_MIN_WIDTH, LEFT_MAX_WIDTH).min(width)
}

/// Where each pane goes in `body` (the rows between the header and the message lines).
pub fn plan(body: Rect, c: &Contents) -> Plan {
    let left_w = left_width(body.width);
    let [left, right] =
        Layout::horizontal([Constraint::Length(left_w), Constraint::Fill(1)]).areas(body);
    let [sensing, others, actuating, note, mut spare] = Layout::vertical([
        Constraint::Length(table_rows(c.sensing)),
        Constraint::Length(others_rows(c)),
        Constraint::Length(table_rows(c.actuating)),
        Constraint::Length(1),
        Constraint::Fill(1),
    ])
    .areas(left);

    let hd = table_rows(c.disks);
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
        Pane::Shape | Pane::Top => SHAPE_MIN_ROWS,
        Pane::Disks => hd,
        Pane::History => HISTORY_MIN_ROWS,
    };
    let mut tabs = None;
    if right_panes.iter().map(need).sum::<u16>() <= right.height {
        let constraints = right_panes.iter().map(|pane| match pane {
            Pane::Shape | Pane::Top => Constraint::Fill(1),
            Pane::Disks => Constraint::Length(hd),
            Pane::History => Constraint::Percentage(38),
        });
        let areas = Layout::vertical(constraints).split(right);
        panes.extend(right_panes.iter().copied().zip(areas.iter().copied()));
    } else {
        let [bar, rest] =
            Layout::vertical([Constraint::Length(1), Constraint::Fill(1)]).areas(right);
        let active = if right_panes.contains(&c.view_tab) {
            c.view_tab
        } else {
            right_panes[0]
        };
        panes.push((active, rest));
        tabs = Some((bar, right_panes));
    }
    if body.width >= SIDE_BY_SIDE_WIDTH {
        beside_the_side_view(&mut panes);
    }
    Plan {
        sensing,
        others,
        actuating,
        note,
        panes,
        tabs,
    }
}

/// Splits the side view's place in two: the side view on the left, the top view beside it.
fn beside_the_side_view(panes: &mut Vec<(Pane, Rect)>) {
    let Some(k) = panes.iter().position(|(p, _)| *p == Pane::Shape) else {
        return;
    };
    let [side, top] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Fill(1)]).areas(panes[k].1);
    panes[k].1 = side;
    panes.insert(k + 1, (Pane::Top, top));
}
