//! The profile path prompt (`p`, then its last item): the path of a profile file typed by the
//! operator (`~/` for the home folder), its keys and its drawing. A file that is no usable
//! profile is refused in one line inside the prompt, and the profile in use stays.

use super::super::keys::{BACKSPACE, ENTER, ESC, Key, KeyRow, KeyTable, plain};
use super::widgets::title;
use super::window::{PathEdit, centered, edit_path, path_tail, typed_prompt};
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear};

/// The path typed, and why the last Enter loaded nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProfilePathPrompt {
    /// The path typed.
    pub path: String,
    /// Why the last Enter loaded nothing (one line), shown inside the prompt.
    pub error: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfilePathAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing loaded.
    Cancel,
    /// Load the profile at the path typed (a refusal comes back as its `error`).
    Load,
    /// Closed by Esc typed fast with the next key: the prompt is closed, then the key.
    CloseThen(KeyEvent),
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// A character typed, `Backspace` or `Ctrl+U`: the path edited.
    Edit(PathEdit),
    /// `Enter`: load the profile.
    Load,
    /// `Esc`: close, nothing loaded.
    Cancel,
    /// Esc and a key typed fast (Alt+key): close, then the key.
    CloseThen,
}

/// The prompt's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new(
            "type",
            "path",
            &[(Key::Text, Command::Edit(PathEdit::Type))],
        ),
        KeyRow::new(
            "^U",
            "clear",
            &[(Key::Ctrl('u'), Command::Edit(PathEdit::Clear))],
        ),
        KeyRow::new("Enter", "load", &[(ENTER, Command::Load)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (Key::Alt, Command::CloseThen),
        (BACKSPACE, Command::Edit(PathEdit::Delete)),
    ],
};

impl ProfilePathPrompt {
    /// The prompt's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> ProfilePathAction {
        match KEYS.command(key) {
            None => {}
            Some(Command::CloseThen) => return ProfilePathAction::CloseThen(plain(key)),
            Some(Command::Cancel) => return ProfilePathAction::Cancel,
            Some(Command::Load) => return ProfilePathAction::Load,
            Some(Command::Edit(edit)) => edit_path(&mut self.path, edit, key),
        }
        ProfilePathAction::Stay
    }

    /// The path, and why the last Enter loaded nothing.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let rect = centered(area, 76, 8);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title("Load a profile file"))
            .title_bottom(Line::from(" Enter load  Esc cancel ").right_aligned());
        let inner = block.inner(rect);
        let visible = path_tail(&self.path, inner.width);
        let lines = vec![
            Line::from("A profile TOML file (docs/files.md); ~/ is the home folder.")
                .fg(Color::Gray),
            Line::from(""),
            Line::from(vec![
                Span::raw("path  "),
                Span::raw(visible.clone()).underlined(),
            ]),
        ];
        typed_prompt(frame, rect, block, lines, self.error.clone(), &visible);
    }
}
