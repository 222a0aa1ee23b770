//! The help overlay (`?`): every key outside the fields (a replay's first), the fields'
//! keys, the pickers' and the export prompt's where they fit, and how the readings are
//! entered; all from the key tables that dispatch the keys.

use super::super::app::App;
use super::super::app::commands::{COMMAND_KEYS, REPLAY_KEYS, hint_while};
use super::super::app::entry;
use super::super::keys::{ESC, KeyHint, KeyRow, KeyTable, char};
use super::widgets::title;
use super::window::centered;
use super::{export, picker};
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph};

/// What a key does to the help.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HelpAction {
    /// Nothing: the help stays open.
    Stay,
    /// Close the help.
    Close,
    /// Quit the app.
    Quit,
}

/// The help's own keys.
pub const KEYS: KeyTable<HelpAction> = KeyTable {
    shown: &[
        KeyRow::new("q", "quit", &[(char('q'), HelpAction::Quit)]),
        KeyRow::new(
            "?/Esc",
            "close",
            &[(char('?'), HelpAction::Close), (ESC, HelpAction::Close)],
        ),
    ],
    unlisted: &[],
};

/// The help's answer to `key`.
pub fn key(key: KeyEvent) -> HelpAction {
    KEYS.command(key).unwrap_or(HelpAction::Stay)
}

fn key_lines(heading: &'static str, keys: impl Iterator<Item = KeyHint>) -> Vec<Line<'static>> {
    let mut lines = vec![Line::from(heading).bold().yellow()];
    lines.extend(keys.map(|k| {
        Line::from(vec![
            Span::styled(format!("{:>8} ", k.key), Style::new().fg(Color::Cyan)),
            Span::raw(k.action),
        ])
    }));
    lines
}

/// The keys of the commands (a replay's first), of the fields, the pickers and the export
/// prompt, and the notes on entering readings where they fit.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    // The notes below the keys show where they fit whole (not at 80x24; the last ones on
    // taller terminals).
    let rect = centered(area, 78, area.height.saturating_sub(2).min(52));
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Help"))
        .title_bottom(Line::from(" ? or Esc closes ").right_aligned());
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Fill(1)]).areas(inner);

    // Every key outside the fields is listed: those the right column has no room for go on
    // in the left one, below the fields' keys; the pickers' and the export prompt's keys
    // (in their help bars too) follow where they fit.
    let rows = usize::from(right.height);
    // While a replay runs, its keys come first (the replay helper's hook).
    let mut r = if app.replaying() {
        key_lines("Replay", REPLAY_KEYS.iter().map(KeyRow::hint))
    } else {
        Vec::new()
    };
    // A key a replay gives another meaning (space) is listed once, with the replay's.
    let replayed =
        |row: &&KeyRow<_>| app.replaying() && REPLAY_KEYS.iter().any(|k| k.key == row.key);
    r.extend(key_lines(
        "Outside the fields",
        COMMAND_KEYS
            .iter()
            .filter(|row| !replayed(row))
            .map(|row| hint_while(row, app.live().is_some())),
    ));
    let rest = if r.len() > rows {
        let mut rest = vec![Line::from("Outside the fields (more)").bold().yellow()];
        rest.extend(r.split_off(rows));
        rest
    } else {
        Vec::new()
    };
    let mut l = key_lines("In the fields", entry::KEYS.hints());
    l.extend(rest);
    for more in [
        key_lines("Pickers (p, a)", picker::KEYS.hints()),
        key_lines("Export prompt (e)", export::KEYS.hints()),
    ] {
        if l.len() + more.len() <= rows {
            l.extend(more);
        }
    }
    // The notes go below the keys, each whole in the first column with room for it (none at
    // 80x24): how the readings are entered first.
    for notes in [
        ENTRY_NOTES,
        LOG_NOTES,
        INSPECT_NOTES,
        ALERT_NOTES,
        PROFILE_NOTES,
        PORT_NOTES,
        SEND_NOTES,
    ] {
        let column = if l.len() + 1 + notes.len() <= rows {
            &mut l
        } else if r.len() + 1 + notes.len() <= rows {
            &mut r
        } else {
            continue;
        };
        column.push(Line::from(""));
        column.extend(notes.iter().map(|t| Line::from(*t).fg(Color::Gray)));
    }
    frame.render_widget(Paragraph::new(l), left);
    frame.render_widget(Paragraph::new(r), right);
}

/// How the readings are entered, by hand or by a caliper in keyboard mode (lines of at most
/// 38 columns, the width of a help column).
const ENTRY_NOTES: &[&str] = &[
    "Enter/Tab on a reading (a caliper's;",
    "CR LF counts once) goes on to the",
    "next empty d, and estimates after the",
    "last. The row's readings then stay,",
    "selected: each new one replaces one,",
    "so no old reading joins a new row.",
];

/// Inspecting the history.
const INSPECT_NOTES: &[&str] = &[
    "Paused (space), or with no stream,",
    "←/→ put a cursor on the history: its",
    "time, every T with sd, the note, read",
    "out below the chart; +/- zoom in time",
    "about it. ▾ marks a row with a note.",
];

/// The alert banner.
const ALERT_NOTES: &[&str] = &[
    "A red ALERT line: a T above the",
    "profile's max_tension_n, over 1/4 of",
    "the last 20 fits poor, or the rate",
    "under half the device's best. m has",
    "when each began and ended.",
];

/// Several ports and the remembered ones.
const PORT_NOTES: &[&str] = &[
    "s: a gauge per channel is typed as",
    "d1=PATH d2=PATH ... (,format=mitutoyo",
    ",baud=N). The header says which is",
    "OUT; the last ports are remembered.",
];

/// Sending to a port.
const SEND_NOTES: &[&str] = &[
    "S sends text to a port (\\r is CR,",
    "\\n LF, \\xHH a byte); ^D/^R there",
    "toggle its DTR/RTS; L lists it sent.",
];

/// Profiles from files.
const PROFILE_NOTES: &[&str] = &[
    "p lists profiles/*.toml, the built-",
    "ins and a path to type; a file that",
    "is no usable profile is refused in",
    "one line, the profile in use stays.",
];

/// What Enter writes, and the stream's rows.
const LOG_NOTES: &[&str] = &[
    "Enter logs one row, on disk before",
    "it is shown; ! marks a bad field.",
    "error = estimate - applied (N).",
    "A stream logs every sample it gets;",
    "a note typed while streaming marks",
    "the next streamed row. z/Z asks",
    "first while a cable pulls (more than",
    "1.96 sd above 0): y tares anyway.",
];
