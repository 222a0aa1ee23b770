//! The export prompt (`e`): the CSV path the operator types and which rows to take, its keys
//! and its drawing.

use super::super::keys::{BACK_TAB, BACKSPACE, ENTER, ESC, Key, KeyRow, KeyTable, TAB, plain};
use super::widgets::title;
use super::window::{PathEdit, centered, edit_path, path_tail, typed_prompt};
use crate::session::ExportFilter;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear};

/// The export prompt (`e`): the path typed, which rows, and why Enter wrote nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportPrompt {
    /// The CSV path typed.
    pub path: String,
    /// All rows, or those with a note.
    pub filter: ExportFilter,
    /// Why the last Enter wrote nothing, shown inside the dialog.
    pub error: Option<String>,
}

impl ExportPrompt {
    /// The prompt at `path` taking the rows of `filter`.
    pub fn new(path: String, filter: ExportFilter) -> ExportPrompt {
        ExportPrompt {
            path,
            filter,
            error: None,
        }
    }

    /// All rows, or those with a note: the other one.
    pub fn toggle_filter(&mut self) {
        self.filter = match self.filter {
            ExportFilter::All => ExportFilter::WithNote,
            ExportFilter::WithNote => ExportFilter::All,
        };
    }
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing written.
    Cancel,
    /// Write the export the prompt describes (a refusal comes back as its `error`).
    Write,
    /// Closed by Esc typed fast with the next key: the prompt is closed, then the key.
    CloseThen(KeyEvent),
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// A character typed, `Backspace` or `Ctrl+U`: the path edited.
    Edit(PathEdit),
    /// All rows, or those with a note.
    Toggle,
    /// `Enter`: write the export.
    Write,
    /// `Esc`: close, nothing written.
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
        KeyRow::new("Tab", "all / with a note", &[(TAB, Command::Toggle)]),
        KeyRow::new(
            "^U",
            "clear",
            &[(Key::Ctrl('u'), Command::Edit(PathEdit::Clear))],
        ),
        KeyRow::new("Enter", "write", &[(ENTER, Command::Write)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (Key::Alt, Command::CloseThen),
        (BACK_TAB, Command::Toggle),
        (BACKSPACE, Command::Edit(PathEdit::Delete)),
    ],
};

impl ExportPrompt {
    /// The prompt's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> ExportAction {
        match KEYS.command(key) {
            None => {}
            Some(Command::CloseThen) => return ExportAction::CloseThen(plain(key)),
            Some(Command::Cancel) => return ExportAction::Cancel,
            Some(Command::Write) => return ExportAction::Write,
            Some(Command::Toggle) => self.toggle_filter(),
            Some(Command::Edit(edit)) => edit_path(&mut self.path, edit, key),
        }
        ExportAction::Stay
    }

    /// `e`: the path, which rows, and why the last Enter wrote nothing.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let prompt = self;
        let rect = centered(area, 76, 9);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title("Export the session to CSV"))
            .title_bottom(Line::from(" Tab rows  Enter write  Esc cancel ").right_aligned());
        let inner = block.inner(rect);
        let choice = |f: ExportFilter| {
            let mark = if prompt.filter == f { "(*)" } else { "( )" };
            format!("{mark} {}", f.label())
        };
        let visible = path_tail(&prompt.path, inner.width);
        let lines = vec![
            Line::from("The file must not exist yet; the session log itself is untouched.")
                .fg(Color::Gray),
            Line::from(""),
            Line::from(vec![
                Span::raw("path  "),
                Span::raw(visible.clone()).underlined(),
            ]),
            Line::from(format!(
                "rows  {}   {}",
                choice(ExportFilter::All),
                choice(ExportFilter::WithNote)
            )),
        ];
        typed_prompt(frame, rect, block, lines, prompt.error.clone(), &visible);
    }
}
