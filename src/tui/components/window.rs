//! The frames the overlays are drawn in: a window in the middle of the screen, a large one
//! with its heading and closing keys, and the body of a prompt with one typed field.

use super::widgets::title;
use crossterm::event::{KeyCode, KeyEvent};
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// A cleared window over most of `area`, and its block with `heading` and the closing keys.
pub fn large_window(
    frame: &mut Frame,
    area: Rect,
    heading: &str,
    keys: &'static str,
) -> (Rect, Block<'static>) {
    let width = area.width.saturating_sub(4).max(60);
    let rect = centered(area, width, area.height.saturating_sub(2));
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title(heading))
        .title_bottom(Line::from(keys).right_aligned());
    (rect, block)
}

/// What a key does to a path typed in a prompt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathEdit {
    /// A character into the path.
    Type,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the path.
    Clear,
}

/// Applies `edit`, made by `key`, to `path`.
pub fn edit_path(path: &mut String, edit: PathEdit, key: KeyEvent) {
    match edit {
        PathEdit::Delete => {
            path.pop();
        }
        PathEdit::Clear => path.clear(),
        PathEdit::Type => {
            if let KeyCode::Char(c) = key.code {
                path.push(c);
            }
        }
    }
}

/// The end of `path` that fits in a prompt whose inside is `inner_width` wide (after
/// `path  `).
pub fn path_tail(path: &str, inner_width: u16) -> String {
    let room = usize::from(inner_width).saturating_sub(8);
    let chars: Vec<char> = path.chars().collect();
    chars[chars.len().saturating_sub(room)..].iter().collect()
}

/// One item of a list in a prompt: `> item` highlighted when `selected`, else `  item`.
pub fn list_line(item: &str, selected: bool) -> Line<'static> {
    if selected {
        Line::from(format!("> {item}"))
            .fg(Color::Black)
            .bg(Color::Yellow)
    } else {
        Line::from(format!("  {item}"))
    }
}

/// A `width` x `height` rectangle in the middle of `area`, never larger than it.
pub fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// A one-field prompt's body in `block` at `rect`: `lines`, the error (red) under them, and
/// the cursor after `visible`, the shown part of the field typed on the third line.
pub fn typed_prompt(
    frame: &mut Frame,
    rect: Rect,
    block: Block,
    mut lines: Vec<Line>,
    error: Option<String>,
    visible: &str,
) {
    let inner = block.inner(rect);
    if let Some(e) = error {
        lines.push(Line::from(""));
        lines.push(Line::from(e).fg(Color::Red).bold());
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
    let x = inner.x + 6 + u16::try_from(visible.chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + 2);
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}
