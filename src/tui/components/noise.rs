//! The readings prompt (`n`): the instrument noise and the model error of every sensing
//! reading \[mm\] the fit weighs with (docs/model.md, "Measurement noise": `sigma^2 = noise^2 +
//! model_error^2`), each empty for the profile's own: the prompt's fields, its keys and its
//! drawing.

use super::super::keys::{BACK_TAB, BACKSPACE, DOWN, ENTER, ESC, TAB, UP};
use super::super::keys::{Key, KeyRow, KeyTable, plain};
use super::widgets::title;
use super::window::centered;
use crate::model::profile::{MODEL_ERROR_MM_RANGE, NOISE_MM_RANGE, check_range};
use crate::tui::error::Refused;
use crossterm::event::{KeyCode, KeyEvent};
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph};

/// The two fields of the prompt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// The instrument noise.
    Noise,
    /// The model error.
    ModelError,
}

/// The readings prompt (`n`): the noise and the model error typed, and those in use.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisePrompt {
    /// The instrument noise typed (empty: the profile's).
    pub text: String,
    /// The model error typed (empty: the profile's).
    pub model_error: String,
    /// The field that takes the keys.
    pub focus: Field,
    /// The values in use when the prompt opened, for the operator to see: `0.02 (profile's)`.
    pub noise_in_use: String,
    /// The model error in use when the prompt opened: `0 mm (profile's)`.
    pub model_error_in_use: String,
    /// Why the last Enter changed nothing, shown inside the dialog.
    pub error: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing changed.
    Cancel,
    /// Use these for the next estimates (None: the profile's).
    Apply {
        /// The instrument noise of every sensing channel \[mm\].
        noise_mm: Option<f64>,
        /// The model error of every sensing channel \[mm\].
        model_error_mm: Option<f64>,
    },
    /// Closed by Esc typed fast with the next key: the prompt is closed, then the key.
    CloseThen(KeyEvent),
}

impl NoisePrompt {
    /// The prompt holding the overrides in use (None: the profile's), with the values the
    /// estimator uses now (`in_use`: noise, model error) shown beside them.
    pub fn new(
        noise_mm: Option<f64>,
        model_error_mm: Option<f64>,
        in_use: (String, String),
    ) -> NoisePrompt {
        let typed = |v: Option<f64>| v.map_or_else(String::new, |n| n.to_string());
        NoisePrompt {
            text: typed(noise_mm),
            model_error: typed(model_error_mm),
            focus: Field::Noise,
            noise_in_use: in_use.0,
            model_error_in_use: in_use.1,
            error: None,
        }
    }

    fn focused(&mut self) -> &mut String {
        match self.focus {
            Field::Noise => &mut self.text,
            Field::ModelError => &mut self.model_error,
        }
    }

    /// The prompt's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> NoiseAction {
        let Some(command) = KEYS.command(key) else {
            return NoiseAction::Stay;
        };
        match command {
            Command::CloseThen => return NoiseAction::CloseThen(plain(key)),
            Command::Cancel => return NoiseAction::Cancel,
            Command::Apply => {
                let parsed = parse_noise(&self.text).and_then(|noise_mm| {
                    parse_model_error(&self.model_error).map(|m| (noise_mm, m))
                });
                match parsed {
                    Ok((noise_mm, model_error_mm)) => {
                        return NoiseAction::Apply {
                            noise_mm,
                            model_error_mm,
                        };
                    }
                    Err(e) => self.error = Some(e.to_string()),
                }
            }
            Command::Switch => {
                self.focus = match self.focus {
                    Field::Noise => Field::ModelError,
                    Field::ModelError => Field::Noise,
                };
            }
            Command::Delete => {
                self.focused().pop();
                self.error = None;
            }
            Command::Clear => {
                self.focused().clear();
                self.error = None;
            }
            Command::Type => {
                if let KeyCode::Char(c) = key.code {
                    self.focused().push(c);
                }
                self.error = None;
            }
        }
        NoiseAction::Stay
    }
}

/// A number of mm typed for `what` within `range`: None for an empty text (the profile's),
/// anything else refused with the reason.
fn parse_mm(text: &str, what: &'static str, range: (f64, f64)) -> Result<Option<f64>, Refused> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(v) => check_range(v, range, " mm")
            .map(|()| Some(v))
            .map_err(|range| Refused::Range { what, range }),
        Err(_) => Err(Refused::NotMm {
            what,
            text: text.chars().take(20).collect(),
        }),
    }
}

/// The noise typed: None for an empty text (the profile's), else a number of mm from 1e-4
/// to 10; anything else is refused with the reason.
pub fn parse_noise(text: &str) -> Result<Option<f64>, Refused> {
    parse_mm(text, "noise", NOISE_MM_RANGE)
}

/// The model error typed: None for an empty text (the profile's), else 0 to 10 mm.
pub fn parse_model_error(text: &str) -> Result<Option<f64>, Refused> {
    parse_mm(text, "model error", MODEL_ERROR_MM_RANGE)
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// A character into the field in focus.
    Type,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the field.
    Clear,
    /// To the other field.
    Switch,
    /// `Enter`: apply both values.
    Apply,
    /// `Esc`: close, nothing changed.
    Cancel,
    /// Esc and a key typed fast (Alt+key): close, then the key.
    CloseThen,
}

/// The prompt's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new(
            "type",
            "mm (empty: profile's)",
            &[(Key::Text, Command::Type)],
        ),
        KeyRow::new("Tab", "noise/model error", &[(TAB, Command::Switch)]),
        KeyRow::new("Enter", "apply", &[(ENTER, Command::Apply)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (Key::Alt, Command::CloseThen),
        (BACK_TAB, Command::Switch),
        (UP, Command::Switch),
        (DOWN, Command::Switch),
        (BACKSPACE, Command::Delete),
        (Key::Ctrl('u'), Command::Clear),
    ],
};

impl NoisePrompt {
    /// `n`: the noise and the model error of the readings, each with the value in use; the
    /// field with the keys underlined, marked red with the reason when Enter refused it.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let prompt = self;
        let rect = centered(area, 64, 10);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title("Readings: noise and model error (mm)"))
            .title_bottom(Line::from(" Tab field  Enter apply  Esc cancel ").right_aligned());
        let inner = block.inner(rect);
        // "model error " is the longer label: both fields start after it.
        let label_width = 12;
        let room = usize::from(inner.width).saturating_sub(label_width + 2);
        let shown = |text: &str| -> String {
            let chars: Vec<char> = text.chars().collect();
            chars[chars.len().saturating_sub(room)..].iter().collect()
        };
        let field = |text: &str, focused: bool| {
            let visible = shown(text);
            let padded = format!("{visible:<10}");
            match (focused, prompt.error.is_some()) {
                (true, true) => Span::styled(padded, Style::new().fg(Color::White).bg(Color::Red)),
                (true, false) => Span::raw(padded).underlined(),
                (false, _) => Span::raw(padded).fg(Color::Gray),
            }
        };
        let row = |label: &str, text: &str, focused: bool, in_use: &str| {
            Line::from(vec![
                Span::raw(format!("{label:<label_width$}")),
                field(text, focused),
                Span::raw(" in use ").fg(Color::DarkGray),
                Span::raw(in_use.to_string()).fg(Color::DarkGray),
            ])
        };
        let on_noise = prompt.focus == Field::Noise;
        let mut lines = vec![
            Line::from("sigma^2 = noise^2 + model error^2; empty: the profile's.").fg(Color::Gray),
            Line::from(""),
            row("noise", &prompt.text, on_noise, &prompt.noise_in_use),
            row(
                "model error",
                &prompt.model_error,
                !on_noise,
                &prompt.model_error_in_use,
            ),
        ];
        if let Some(e) = &prompt.error {
            lines.push(Line::from(""));
            lines.push(Line::from(format!("! {e}")).fg(Color::Red).bold());
        }
        frame.render_widget(
            Paragraph::new(lines)
                .wrap(ratatui::widgets::Wrap { trim: false })
                .block(block),
            rect,
        );
        let (text, line) = if on_noise {
            (&prompt.text, 2)
        } else {
            (&prompt.model_error, 3)
        };
        let x = inner.x + u16::try_from(label_width + shown(text).chars().count()).unwrap_or(0);
        let pos = Position::new(x, inner.y + line);
        if inner.contains(pos) {
            frame.set_cursor_position(pos);
        }
    }
}
