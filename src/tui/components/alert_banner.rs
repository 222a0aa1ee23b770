//! The alert banner: the active alerts (`tui::alerts`) in the message lines' first rows,
//! white on red, above the last message; it keeps no state of its own and takes no keys (the
//! message log, `m`, keeps when each alert was raised and when it was over).

use super::super::app::App;
use ratatui::style::{Color, Modifier, Style};

/// The banner's style: white on red, bold.
pub fn style() -> Style {
    Style::new()
        .fg(Color::White)
        .bg(Color::Red)
        .add_modifier(Modifier::BOLD)
}

/// The banner's text, None without an active alert: `ALERT T2 12.40 N above max_tension_n
/// 10 N · 8 of the last 20 fits poor`.
pub fn text(app: &App) -> Option<String> {
    let active = app.alerts().active();
    (!active.is_empty()).then(|| {
        let parts: Vec<String> = active.iter().map(|a| a.text()).collect();
        format!("ALERT {}", parts.join(" · "))
    })
}
