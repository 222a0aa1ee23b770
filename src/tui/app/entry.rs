//! The entry form: the keys of the fields (their table and what each does), moving between
//! them, and Enter (parse, estimate, log, show).
//!
//! A caliper or indicator in keyboard mode types each reading followed by Enter or Tab (a
//! CR LF pair is one Enter, see [`App::on_key`]). On a reading, either key goes on to the next
//! reading the row has no value for yet and estimates once there is none: it never leaves the
//! readings for the applied tensions or the note, which only explicit moves (Up, Down,
//! Shift-Tab) reach. After a row is estimated its readings stay on screen but are carried
//! (see [`Field::carried`](super::super::fields::Field::carried)): each next press replaces
//! one, and a row is only made of readings typed for it.

use super::super::effect::Effects;
use super::super::fields::{FieldKind, parse_number};
use super::super::keys::{BACK_TAB, BACKSPACE, DOWN, ENTER, ESC, TAB, UP};
use super::super::keys::{Key, KeyRow, KeyTable, plain};
use super::super::message::Level;
use super::super::mode::Mode;
use super::App;
use super::Shown;
use crate::estimate::EstimateError;
use crate::session::{LogRow, RowMeta, Units};
use crossterm::event::{KeyCode, KeyEvent};

/// What a key in the fields does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldCommand {
    /// On a reading: the next reading without a value, or the estimate; elsewhere Enter
    /// estimates.
    Enter,
    /// On a reading as Enter; elsewhere the next field.
    Tab,
    /// `Down`: the next field.
    Next,
    /// `Up`, `Shift+Tab`: the previous field.
    Previous,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the field.
    Clear,
    /// A character into the field (`?` in a number field opens the help).
    Type,
    /// `Ctrl+C`: quit at once.
    Quit,
    /// Out of the fields, to the command keys.
    Leave,
    /// Esc and a key typed fast (Alt+key): out of the fields, then the key's command.
    LeaveThen,
}

/// The keys of the fields, for the help bar and the help overlay (the bar always shows the
/// last one).
pub const KEYS: KeyTable<FieldCommand> = KeyTable {
    shown: &[
        KeyRow::new(
            "Enter/Tab",
            "next empty d, or estimate",
            &[(ENTER, FieldCommand::Enter), (TAB, FieldCommand::Tab)],
        ),
        KeyRow::new(
            "↓/↑",
            "next/previous field",
            &[(DOWN, FieldCommand::Next), (UP, FieldCommand::Previous)],
        ),
        KeyRow::new(
            "S-Tab",
            "previous field",
            &[(BACK_TAB, FieldCommand::Previous)],
        ),
        KeyRow::new("Bksp", "delete", &[(BACKSPACE, FieldCommand::Delete)]),
        KeyRow::new("^U", "clear", &[(Key::Ctrl('u'), FieldCommand::Clear)]),
        KeyRow::new("0-9 - .", "type", &[(Key::Plain, FieldCommand::Type)]),
        KeyRow::new(
            "^C",
            "quit",
            &[
                (Key::Ctrl('c'), FieldCommand::Quit),
                (Key::Ctrl('C'), FieldCommand::Quit),
            ],
        ),
        KeyRow::new("Esc", "commands", &[(ESC, FieldCommand::Leave)]),
    ],
    unlisted: &[(Key::Alt, FieldCommand::LeaveThen)],
};

impl App {
    /// Whether the displacement fields no longer hold the values of the estimate shown.
    pub fn inputs_changed(&self) -> bool {
        let Some(shown) = self
            .last
            .as_ref()
            .filter(|s| !s.streamed && s.old_row.is_none())
        else {
            return false;
        };
        let units = Units::for_profile(&self.profile);
        self.fields
            .iter()
            .filter_map(|f| {
                f.kind
                    .reading_index()
                    .map(|i| (i, parse_number(&f.text, f.kind)))
            })
            .any(|(i, v)| match v {
                Ok(Some(v)) => {
                    shown.estimate.measured_mm.get(i) != Some(&units.correct_channel(i, v))
                }
                _ => true,
            })
    }

    /// A key in field `i`: the command of [`KEYS`] it stands for.
    pub(super) fn field_key(&mut self, i: usize, key: KeyEvent) -> Effects {
        let n = self.fields.len();
        let Some(command) = KEYS.command(key) else {
            return Effects::none();
        };
        // A terminator ends a typed reading (while streaming the readings are not estimated:
        // Enter marks the next streamed row, below).
        let ends_reading = self.fields[i].kind.is_reading() && self.live.is_none();
        match command {
            FieldCommand::Type => {
                let KeyCode::Char(c) = key.code else {
                    return Effects::none();
                };
                let field = &mut self.fields[i];
                if !field.type_char(c) {
                    let name = field.kind.name();
                    if c == '?' {
                        self.mode = Mode::Help;
                    } else {
                        self.say(
                            Level::Warning,
                            format!(
                                "{name} takes digits, '-' and '.'; Esc leaves the fields for \
                                 the command keys"
                            ),
                        );
                    }
                }
            }
            FieldCommand::Clear => self.fields[i].clear(),
            FieldCommand::LeaveThen => {
                self.leave_field(i);
                self.focus = None;
                return self.command_key(plain(key));
            }
            FieldCommand::Delete => self.fields[i].backspace(),
            FieldCommand::Enter | FieldCommand::Tab if ends_reading => self.end_reading(i),
            FieldCommand::Tab | FieldCommand::Next => self.move_focus((i + 1) % n),
            FieldCommand::Previous => self.move_focus((i + n - 1) % n),
            FieldCommand::Enter => self.submit(),
            FieldCommand::Quit => return self.quit(),
            FieldCommand::Leave => {
                self.leave_field(i);
                self.focus = None;
            }
        }
        Effects::none()
    }

    /// Enter or Tab on reading `i`: on to the next reading without a value for this row
    /// (after `i`, wrapping round the readings), or, when every reading has one, the estimate.
    /// A reading without a value of its own (empty, or the last row's) neither moves nor
    /// estimates: a stray terminator shifts no reading into the wrong cable.
    fn end_reading(&mut self, i: usize) {
        let field = &self.fields[i];
        if field.pending() {
            let name = field.kind.name();
            let why = if field.text.is_empty() {
                format!("{name} is empty: type its reading (Down and Up move without one)")
            } else {
                format!(
                    "{name} still holds the last row's reading: type the new one (Esc, Enter \
                     estimates the fields as they are)"
                )
            };
            self.say(Level::Warning, why);
            return;
        }
        let n = self.fields.len();
        let next = (1..n).map(|k| (i + k) % n).find(|&j| {
            let f = &self.fields[j];
            f.kind.is_reading() && f.pending()
        });
        match next {
            Some(j) => self.move_focus(j),
            None => self.submit(),
        }
    }

    /// After a refused Enter in the fields: to the first reading marked invalid, its text
    /// selected, so that the reading typed next replaces it.
    fn focus_invalid_reading(&mut self) {
        if self.focus.is_none() {
            return;
        }
        if let Some(j) = self
            .fields
            .iter()
            .position(|f| f.invalid && f.kind.is_reading())
        {
            self.move_focus(j);
        }
    }

    pub(super) fn leave_field(&mut self, i: usize) {
        if let Some(f) = self.fields.get_mut(i) {
            f.fresh = false;
        }
        self.last_focus = i;
    }

    pub(super) fn move_focus(&mut self, to: usize) {
        if let Some(i) = self.focus {
            self.leave_field(i);
        }
        let to = to.min(self.fields.len().saturating_sub(1));
        if let Some(f) = self.fields.get_mut(to) {
            f.fresh = !f.text.is_empty();
        }
        self.focus = Some(to);
    }

    /// Parses the fields, estimates, logs the row and shows the result (in that order: the row
    /// is on disk before the screen shows the estimate). An invalid field is marked and nothing
    /// is estimated.
    pub fn submit(&mut self) {
        if self.live.is_some() {
            self.mark_next_row();
            return;
        }
        let n_act = self.profile.actuating.len();
        let mut measured = vec![f64::NAN; self.profile.channels().len()];
        let mut applied = vec![None; n_act];
        let mut note = String::new();
        let mut errors = Vec::new();
        for f in &mut self.fields {
            let parsed = match f.kind {
                FieldKind::Note => {
                    note = f.text.trim().to_string();
                    continue;
                }
                kind => parse_number(&f.text, kind),
            };
            match (f.kind, parsed) {
                (_, Err(e)) => {
                    f.invalid = true;
                    errors.push(e);
                }
                (FieldKind::Displacement(i) | FieldKind::Sensor(i, _), Ok(v)) => {
                    measured[i] = v.unwrap_or(f64::NAN);
                }
                (FieldKind::Applied(j), Ok(v)) => applied[j] = v,
                (FieldKind::Note, _) => {}
            }
        }
        if let Some(first) = errors.first() {
            let more = match errors.len() {
                1 => String::new(),
                n => format!(" (and {} more)", n - 1),
            };
            self.say(Level::Error, format!("{first}{more}; nothing estimated"));
            self.focus_invalid_reading();
            return;
        }

        let at = self.clock.now_utc();
        let started = self.clock.monotonic();
        // The estimator sees the readings corrected for the profile's gains and offsets; the
        // log keeps them as typed.
        let corrected = Units::for_profile(&self.profile).correct(&measured);
        let result = self.estimator.estimate(&corrected, &self.slack, None);
        let solve = self.clock.monotonic().saturating_sub(started);
        let estimate = match result {
            Ok(e) => e,
            Err(e) => {
                let name = match &e {
                    EstimateError::OutOfRange { cable, .. }
                    | EstimateError::NotFinite { cable, .. } => Some(format!("d{cable}")),
                    EstimateError::Reading { name, .. } => Some(name.clone()),
                    _ => None,
                };
                if let Some(f) = name.and_then(|name| {
                    self.fields
                        .iter_mut()
                        .find(|f| f.kind.is_reading() && f.kind.name() == name)
                }) {
                    f.invalid = true;
                }
                self.say(Level::Error, format!("{e}; nothing estimated"));
                self.focus_invalid_reading();
                return;
            }
        };

        let meta = RowMeta {
            timestamp: at,
            elapsed_s: started.saturating_sub(self.session_start).as_secs_f64(),
            device_t_s: None,
            slack_mode: crate::session::SlackMode::of(&self.slack),
            source: self.options.source.clone(),
            profile: self.profile.name.clone(),
            note,
            measured_mm: measured,
            applied_n: applied,
            model_error_mm: self.estimator.model_error_mm().to_vec(),
        };
        let row = LogRow::from_estimate(meta, &estimate, solve);
        let logged = self.write_row(&row, at);
        self.emit(&row, estimate.converged().then_some(&estimate));
        let message = match (&logged, estimate.quality.reason()) {
            (Err(e), _) => (Level::Error, format!("NOT LOGGED: {e}")),
            (Ok(()), Some(reason)) => {
                let level = if estimate.converged() {
                    Level::Warning
                } else {
                    Level::Error
                };
                (level, format!("{}: {reason}", estimate.quality.label()))
            }
            (Ok(()), None) => (
                Level::Info,
                format!(
                    "estimate {} written to {}",
                    self.log_rows(),
                    self.log_file_name().unwrap_or_default()
                ),
            ),
        };
        let applied_n = row.meta.applied_n.clone();
        self.keep_row(row);
        self.last = Some(Shown {
            estimate,
            solve,
            at,
            logged: logged.is_ok(),
            streamed: false,
            applied_n,
            old_row: None,
            filtered: None,
            filtered_shape: None,
        });
        self.say(message.0, message.1);
        // Ready for the next row (also when the log failed: the row is kept for an export):
        // the readings stay beside their estimate, carried, so the next ones typed replace
        // them and only those make the next row; the next reading goes into d1.
        for f in &mut self.fields {
            match f.kind {
                FieldKind::Note => f.clear(),
                FieldKind::Displacement(_) | FieldKind::Sensor(..) => f.carried = true,
                FieldKind::Applied(_) => {}
            }
        }
        if self.focus.is_some() {
            self.move_focus(0);
        } else {
            self.last_focus = 0;
        }
    }

    /// Enter while streaming: the note marks the next streamed row; the typed fields are not
    /// estimated (the stream's readings are).
    fn mark_next_row(&mut self) {
        let note = self
            .fields
            .iter_mut()
            .find(|f| f.kind == FieldKind::Note)
            .map(|f| {
                let text = f.text.trim().to_string();
                f.clear();
                text
            })
            .unwrap_or_default();
        if note.is_empty() {
            self.say(
                Level::Info,
                "streaming: the rows come from the stream; type a note and Enter to mark the next one",
            );
        } else {
            self.say(
                Level::Info,
                format!("note '{note}' goes on the next streamed row"),
            );
            self.pending_note = Some(note);
        }
    }

    /// Puts `note` back into the note field.
    pub(super) fn restore_note(&mut self, note: String) {
        if let Some(f) = self.fields.iter_mut().find(|f| f.kind == FieldKind::Note) {
            f.text = note;
        }
    }
}
