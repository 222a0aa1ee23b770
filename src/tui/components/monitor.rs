//! The line monitor (`L`): every line the stream received, the last
//! [`crate::tui::live::MONITOR_LINES`], each with its reception time, its port
//! (a gauge's channel and port) and how it was read; scrolled as the message log is.

use super::super::app::App;
use super::super::keys::KeyTable;
use super::super::live::{LineRead, MONITOR_LINES};
use super::messages::{Command, LogWindow, log_keys, scroll};
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use time::macros::format_description;

/// The monitor's keys.
pub const KEYS: KeyTable<Command> = log_keys!('L', "L/Esc");

/// The monitor scrolled up by `up` of `count` lines after `key` (None: closed).
pub fn key(up: usize, count: usize, key: KeyEvent) -> Option<usize> {
    scroll(up, count, KEYS.command(key))
}

/// `L`: the received lines, the newest at the bottom: `14:05:09.123  d2 /dev/ttyUSB1  value
/// 9.17`, a device error in yellow, a bad line in red with its text.
pub fn draw(frame: &mut Frame, area: Rect, app: &App, up: usize) {
    let lines = app.live().map(|l| l.monitor());
    let heading = format!(
        "Line monitor ({} of the last {MONITOR_LINES})",
        lines.map_or(0, |l| l.len())
    );
    let entries = lines.into_iter().flat_map(|l| l.iter().rev()).map(|line| {
        let at = line
            .received
            .to_offset(time::UtcOffset::UTC)
            .format(format_description!(
                "[hour]:[minute]:[second].[subsecond digits:3]"
            ))
            .unwrap_or_default();
        let (how, style) = match &line.read {
            LineRead::Value(v) => (format!("value {v}"), Style::new()),
            LineRead::DeviceError(e) => (e.clone(), Style::new().fg(Color::Yellow)),
            LineRead::Sent(text) => (format!("sent \"{text}\""), Style::new().fg(Color::Cyan)),
            LineRead::Bad { error, text } => (
                format!("bad line {text:?}: {error}"),
                Style::new().fg(Color::Red),
            ),
        };
        (format!("{at}  {}  {how}", line.from), style)
    });
    let window = LogWindow {
        heading: &heading,
        hint: " ↑/↓ scroll  L or Esc closes ",
        empty: match app.live() {
            None => "no stream: start with --demo or --port, or press s",
            Some(_) => "no line received yet",
        },
    };
    window.draw(frame, area, entries, up);
}
