//! The send prompt (`S`): text to send to a port of the stream (a zero, a request: `1\r`,
//! `?\r`; `\r`, `\n`, `\t`, `\\` and `\xHH` stand for their bytes), which port when there are
//! several, and the port's DTR and RTS lines toggled (`^D`, `^R`): the prompt's state, its
//! keys and its drawing. What was sent shows in the line monitor (`L`).

use super::super::keys::{BACK_TAB, BACKSPACE, DOWN, ENTER, ESC, TAB, UP};
use super::super::keys::{Key, KeyRow, KeyTable, plain};
use super::widgets::title;
use super::window::{PathEdit, centered, edit_path, list_line, path_tail};
use crate::stream::control::{ModemLine, on_off, unescape};
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph};

/// The send prompt: the stream's ports, the one chosen and the text typed.
#[derive(Debug, Clone, PartialEq)]
pub struct SendPrompt {
    /// The ports that take commands, as the monitor names them (`d2 /dev/ttyUSB1`).
    pub ports: Vec<String>,
    /// The port chosen (an index into `ports`).
    pub port: usize,
    /// The text typed, escapes as typed (`1\r`).
    pub text: String,
    /// Why the last Enter sent nothing.
    pub error: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum SendAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing sent.
    Cancel,
    /// Send `bytes` to port `port` (the prompt closes).
    Send {
        /// The port's index.
        port: usize,
        /// The bytes, escapes turned into theirs.
        bytes: Vec<u8>,
    },
    /// Toggle `line` of port `port` (the prompt stays open).
    Toggle {
        /// The port's index.
        port: usize,
        /// The line.
        line: ModemLine,
    },
    /// Closed by Esc typed fast with the next key: the prompt is closed, then the key.
    CloseThen(KeyEvent),
}

impl SendPrompt {
    /// The prompt for `ports`, at port `port` with `text` typed (the last ones sent).
    pub fn new(ports: Vec<String>, port: usize, text: &str) -> SendPrompt {
        SendPrompt {
            port: port.min(ports.len().saturating_sub(1)),
            ports,
            text: text.to_string(),
            error: None,
        }
    }

    /// The prompt's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> SendAction {
        let Some(command) = KEYS.command(key) else {
            return SendAction::Stay;
        };
        let n = self.ports.len().max(1);
        match command {
            Command::CloseThen => return SendAction::CloseThen(plain(key)),
            Command::Cancel => return SendAction::Cancel,
            Command::Send => match unescape(&self.text) {
                Ok(bytes) => {
                    return SendAction::Send {
                        port: self.port,
                        bytes,
                    };
                }
                Err(e) => self.error = Some(e.to_string()),
            },
            Command::Line(line) => {
                return SendAction::Toggle {
                    port: self.port,
                    line,
                };
            }
            Command::Next => self.port = (self.port + 1) % n,
            Command::Previous => self.port = (self.port + n - 1) % n,
            Command::Delete | Command::Clear | Command::Type => {
                let edit = match command {
                    Command::Delete => PathEdit::Delete,
                    Command::Clear => PathEdit::Clear,
                    _ => PathEdit::Type,
                };
                edit_path(&mut self.text, edit, key);
                self.error = None;
            }
        }
        SendAction::Stay
    }
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// A character into the text.
    Type,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the text.
    Clear,
    /// The next port.
    Next,
    /// The port before.
    Previous,
    /// `Ctrl+D`, `Ctrl+R`: toggle the chosen port's DTR or RTS.
    Line(ModemLine),
    /// `Enter`: send the text.
    Send,
    /// `Esc`: close, nothing sent.
    Cancel,
    /// Esc and a key typed fast (Alt+key): close, then the key.
    CloseThen,
}

/// The prompt's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new("type", "text (\\r CR)", &[(Key::Text, Command::Type)]),
        KeyRow::new("Tab", "port", &[(TAB, Command::Next)]),
        KeyRow::new(
            "^D/^R",
            "DTR/RTS",
            &[
                (Key::Ctrl('d'), Command::Line(ModemLine::Dtr)),
                (Key::Ctrl('r'), Command::Line(ModemLine::Rts)),
            ],
        ),
        KeyRow::new("Enter", "send", &[(ENTER, Command::Send)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (Key::Alt, Command::CloseThen),
        (BACK_TAB, Command::Previous),
        (UP, Command::Previous),
        (DOWN, Command::Next),
        (BACKSPACE, Command::Delete),
        (Key::Ctrl('u'), Command::Clear),
    ],
};

/// A modem line's level as the prompt and the header show it: `on`, `off`, or `?` before the
/// operator set it (a port opens with both raised, on most systems).
pub fn level(on: Option<bool>) -> &'static str {
    on.map_or("?", on_off)
}

impl SendPrompt {
    /// `S`: the ports (the chosen one highlighted, with its DTR and RTS as set), the text
    /// typed, and why the last Enter sent nothing.
    pub fn draw(
        &self,
        frame: &mut Frame,
        area: Rect,
        lines_of: impl Fn(usize) -> [Option<bool>; 2],
    ) {
        let listed = self.ports.len().clamp(1, 6);
        let rect = centered(area, 64, u16::try_from(listed).unwrap_or(6) + 5);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title("Send to a port"))
            .title_bottom(
                Line::from(" Tab port  ^D DTR  ^R RTS  Enter send  Esc cancel ").right_aligned(),
            );
        let inner = block.inner(rect);
        let first = self.port.saturating_sub(listed - 1);
        let mut lines: Vec<Line> = Vec::new();
        for (k, port) in self.ports.iter().enumerate().skip(first).take(listed) {
            let [dtr, rts] = lines_of(k);
            let text = format!("{port}  DTR {}  RTS {}", level(dtr), level(rts));
            lines.push(list_line(&text, k == self.port));
        }
        lines.push(Line::from(""));
        let shown = path_tail(&self.text, inner.width);
        let text_row = lines.len();
        lines.push(Line::from(vec![
            Span::raw("text  "),
            Span::styled(shown.clone(), Style::new().underlined().bold()),
        ]));
        match &self.error {
            Some(e) => lines.push(Line::from(format!("! {e}")).fg(Color::Red).bold()),
            None => lines.push(
                Line::from("\\r CR, \\n LF, \\t tab, \\\\ backslash, \\xHH a byte")
                    .fg(Color::DarkGray),
            ),
        }
        frame.render_widget(Paragraph::new(lines).block(block), rect);
        let x = inner.x + 6 + u16::try_from(shown.chars().count()).unwrap_or(0);
        let pos = Position::new(x, inner.y + u16::try_from(text_row).unwrap_or(0));
        if inner.contains(pos) {
            frame.set_cursor_position(pos);
        }
    }
}
