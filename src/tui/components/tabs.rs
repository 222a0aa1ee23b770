//! The tab bar over the right column when its panes share it (` t  [Side view]  Disks`), and
//! `t`, which shows the next of them.

use super::super::app::commands::Command;
use super::super::keys::{KeyRow, char};
use super::super::layout::Pane;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// `t`: the next tab (among the command keys).
pub const TAB_KEY: KeyRow<Command> = KeyRow::new("t", "next tab", &[(char('t'), Command::NextTab)]);

/// The tab after `shown` among `tabs` (the first when `shown` is not one); None when fewer
/// than two panes share the column.
pub fn next(tabs: &[Pane], shown: Pane) -> Option<Pane> {
    if tabs.len() < 2 {
        return None;
    }
    Some(match tabs.iter().position(|p| *p == shown) {
        Some(k) => tabs[(k + 1) % tabs.len()],
        None => tabs[0],
    })
}

/// ` t  [Side view]  Disks  History`: the pane shown in brackets.
pub fn draw(frame: &mut Frame, area: Rect, tabs: &[Pane], active: Option<Pane>) {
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
