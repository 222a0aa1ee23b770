//! The driven-cables prompt (`d`): the cables the operator drives, 1-based (`2,6`); every
//! other cable is held at zero and only these are fitted (docs/model.md, "Which cables pull"). An
//! empty text goes back to the automatic slack search. The prompt owns its text and keys; the
//! estimator checks the cables against the robot when they are applied.

use super::super::keys::KeyHint;
use crate::estimate::SlackChoice;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

#[derive(Debug, Clone, PartialEq)]
pub struct DrivenPrompt {
    pub text: String,
    /// Why the last Enter changed nothing.
    pub error: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum DrivenAction {
    Stay,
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

    /// The prompt's answer to `key`.
    pub fn key(&mut self, key: KeyEvent) -> DrivenAction {
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        match key.code {
            KeyCode::Esc => return DrivenAction::Cancel,
            KeyCode::Enter => match parse_driven(&self.text) {
                Ok(choice) => return DrivenAction::Apply(choice),
                Err(e) => self.error = Some(e),
            },
            KeyCode::Backspace => {
                self.text.pop();
                self.error = None;
            }
            KeyCode::Char('u') if ctrl => {
                self.text.clear();
                self.error = None;
            }
            KeyCode::Char(c) if !ctrl && (c.is_ascii_digit() || c == ',' || c == ' ') => {
                self.text.push(c);
                self.error = None;
            }
            KeyCode::Char(c) if !ctrl && !c.is_control() => {
                self.error = Some(format!(
                    "'{c}': type cable numbers separated by commas (2,6)"
                ));
            }
            _ => {}
        }
        DrivenAction::Stay
    }
}

/// `2,6` into the driven choice (0-based), empty into the automatic search; a number that is
/// not a cable number is refused with the reason.
pub fn parse_driven(text: &str) -> Result<SlackChoice, String> {
    if text.trim().is_empty() {
        return Ok(SlackChoice::Auto);
    }
    text.split(',')
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(format!("'{}' is not a cable number (1, 2, ...)", f.trim())),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(SlackChoice::Driven)
}

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("type", "driven cables 2,6 (empty: automatic)"),
    KeyHint::new("Enter", "apply"),
    KeyHint::new("Esc", "cancel"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cable_numbers_are_one_based_and_empty_is_automatic() {
        assert_eq!(parse_driven("2, 6"), Ok(SlackChoice::Driven(vec![1, 5])));
        assert_eq!(parse_driven(" "), Ok(SlackChoice::Auto));
        assert!(parse_driven("0").is_err());
        assert!(parse_driven("2,,6").is_err());
        let mut p = DrivenPrompt::new(&SlackChoice::Driven(vec![1]));
        assert_eq!(p.text, "2");
        p.key(KeyEvent::new(KeyCode::Char('a'), KeyModifiers::NONE));
        assert!(p.error.is_some());
        assert_eq!(p.text, "2");
    }
}
