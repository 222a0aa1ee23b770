//! Small pieces every pane draws with: block titles and labelled header values.

use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};

/// `(label, value)` pairs of a header line, `label` dim.
pub fn labelled<'a>(label: &'a str, value: Span<'a>) -> [Span<'a>; 2] {
    [Span::styled(label, Style::new().fg(Color::DarkGray)), value]
}

/// A block title: ` text `.
pub fn title(text: &str) -> Line<'static> {
    Line::from(format!(" {text} ")).bold()
}
