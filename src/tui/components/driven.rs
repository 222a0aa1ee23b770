//! The driven-cables prompt (`d`): the cables the operator drives, 1-based (`2,6`); every
//! other cable is held at zero and only these are fitted (docs/model.md, "Which cables pull"). An
//! empty text goes back to the automatic slack search: the prompt's text, its keys and its
//! drawing (the estimator checks the cables against the robot when they are applied).

use super::super::keys::{BACKSPACE, ENTER, ESC, Key, KeyRow, KeyTable};
use super::widgets::title;
use super::window::{centered, typed_prompt};
use crate::estimate::SlackChoice;
use crate::tui::error::Refused;
use crossterm::event::{KeyCode, KeyEvent};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear};

/// The driven-cables prompt (`d`): the text typed and why Enter refused it.
#[derive(Debug, Clone, PartialEq)]
pub struct DrivenPrompt {
    /// The cable numbers typed, 1-based (`2,6`).
    pub text: String,
    /// Why the last Enter changed nothing.
    pub error: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum DrivenAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing changed.
    Cancel,
    /// Estimate with this choice from now on.
    Apply(SlackChoice),
}

impl DrivenPrompt {
    /// The prompt holding the driven cables in use (empty when automatic or fixed slack).
    pub fn new(current: &SlackChoice) -> DrivenPrompt {
        let text = match current {
            SlackChoice::Driven(v) => {
                let v: Vec<String> = v.iter().map(|j| (j + 1).to_string()).collect();
                v.join(",")
            }
            _ => String::new(),
        };
        DrivenPrompt { text, error: None }
    }

    /// The prompt's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> DrivenAction {
        let Some(command) = KEYS.command(key) else {
            return DrivenAction::Stay;
        };
        match command {
            Command::Cancel => return DrivenAction::Cancel,
            Command::Apply => match parse_driven(&self.text) {
                Ok(choice) => return DrivenAction::Apply(choice),
                Err(e) => self.error = Some(e.to_string()),
            },
            Command::Delete => {
                self.text.pop();
                self.error = None;
            }
            Command::Clear => {
                self.text.clear();
                self.error = None;
            }
            Command::Type => match key.code {
                KeyCode::Char(c) if c.is_ascii_digit() || c == ',' || c == ' ' => {
                    self.text.push(c);
                    self.error = None;
                }
                KeyCode::Char(c) => {
                    self.error = Some(format!(
                        "'{c}': type cable numbers separated by commas (2,6)"
                    ));
                }
                _ => {}
            },
        }
        DrivenAction::Stay
    }

    /// `d`: the driven cables, marked red with the reason when Enter refused them.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let prompt = self;
        let rect = centered(area, 64, 9);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title("Driven cables"))
            .title_bottom(Line::from(" Enter apply  Esc cancel ").right_aligned());
        let inner = block.inner(rect);
        let room = usize::from(inner.width).saturating_sub(8);
        let chars: Vec<char> = prompt.text.chars().collect();
        let visible: String = chars[chars.len().saturating_sub(room)..].iter().collect();
        let field = if prompt.error.is_some() {
            Span::styled(
                visible.clone(),
                Style::new().fg(Color::White).bg(Color::Red),
            )
        } else {
            Span::raw(visible.clone()).underlined()
        };
        let lines = vec![
            Line::from("Only these pull, the others held at zero; empty: automatic.")
                .fg(Color::Gray),
            Line::from(""),
            Line::from(vec![Span::raw("cable "), field]),
        ];
        let error = prompt.error.as_ref().map(|e| format!("! {e}"));
        typed_prompt(frame, rect, block, lines, error, &visible);
    }
}

/// `2,6` into the driven choice (0-based), empty into the automatic search; a number that is
/// not a cable number is refused with the reason.
pub fn parse_driven(text: &str) -> Result<SlackChoice, Refused> {
    if text.trim().is_empty() {
        return Ok(SlackChoice::Auto);
    }
    text.split(',')
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(Refused::NotACable(f.trim().to_string())),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(SlackChoice::Driven)
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// A cable number, a comma or a space; anything else is refused with the reason.
    Type,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the text.
    Clear,
    /// `Enter`: apply the cables typed.
    Apply,
    /// `Esc`: close, nothing changed.
    Cancel,
}

/// The prompt's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new(
            "type",
            "driven cables 2,6 (empty: automatic)",
            &[(Key::Text, Command::Type)],
        ),
        KeyRow::new("Enter", "apply", &[(ENTER, Command::Apply)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (BACKSPACE, Command::Delete),
        (Key::Ctrl('u'), Command::Clear),
    ],
};
