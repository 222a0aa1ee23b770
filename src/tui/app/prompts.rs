//! The overlays' keys: help, the profile and slack pickers, the export prompt, the port
//! prompt, the bad-lines list, the message log and the question before quitting.

use super::super::components::driven::DrivenAction;
use super::super::components::fit_picker::FitPickerAction;
use super::super::components::noise::NoiseAction;
use super::super::components::picker::{Picker, slack_label};
use super::super::components::ports::PortAction;
use super::super::effect::Effects;
use super::super::message::Level;
use super::super::mode::Mode;
use super::App;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

impl App {
    /// Estimates the next samples, manual and streamed, with `choice`.
    fn set_slack(&mut self, choice: crate::estimate::SlackChoice) {
        if let Some(live) = &mut self.live {
            live.pipeline.set_slack(choice.clone());
        }
        self.slack = choice;
    }

    /// A key for the overlay `mode` (taken out of the app; put back to stay open).
    pub(super) fn prompt_key(&mut self, mode: Mode, key: KeyEvent) -> Effects {
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        // Esc and a key typed fast arrive as Alt+key: close the prompt, then the key.
        if let (KeyCode::Char(c), true) = (key.code, key.modifiers == KeyModifiers::ALT)
            && matches!(mode, Mode::Export(_) | Mode::Ports(_) | Mode::Noise(_))
        {
            self.say(Level::Info, "closed");
            return self.on_key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
        }
        match mode {
            Mode::Normal => self.mode = Mode::Normal,
            Mode::Help => match key.code {
                KeyCode::Esc | KeyCode::Char('?') => {}
                KeyCode::Char('q') => return self.ask_to_quit(),
                _ => self.mode = Mode::Help,
            },
            Mode::Profiles(mut picker) => match key.code {
                KeyCode::Esc => {}
                KeyCode::Enter => {
                    if let Some(source) = picker.current().cloned() {
                        return self.switch_profile(source);
                    }
                }
                code => {
                    move_in_picker(&mut picker, code);
                    self.mode = Mode::Profiles(picker);
                }
            },
            Mode::Slack(mut picker) => match key.code {
                KeyCode::Esc => {}
                KeyCode::Enter => {
                    if let Some(choice) = picker.current().cloned() {
                        self.say(Level::Info, format!("slack: {}", slack_label(&choice)));
                        self.set_slack(choice);
                    }
                }
                code => {
                    move_in_picker(&mut picker, code);
                    self.mode = Mode::Slack(picker);
                }
            },
            Mode::Export(mut prompt) => match key.code {
                KeyCode::Esc => self.say(Level::Info, "export cancelled"),
                KeyCode::Enter => {
                    if let Err(e) = self.export(&prompt) {
                        prompt.error = Some(e);
                        self.mode = Mode::Export(prompt);
                    }
                }
                KeyCode::Tab | KeyCode::BackTab => {
                    prompt.toggle_filter();
                    self.mode = Mode::Export(prompt);
                }
                KeyCode::Backspace => {
                    prompt.path.pop();
                    self.mode = Mode::Export(prompt);
                }
                KeyCode::Char('u') if ctrl => {
                    prompt.path.clear();
                    self.mode = Mode::Export(prompt);
                }
                KeyCode::Char(c) if !ctrl && !c.is_control() => {
                    prompt.path.push(c);
                    self.mode = Mode::Export(prompt);
                }
                _ => self.mode = Mode::Export(prompt),
            },
            Mode::Noise(mut prompt) => match prompt.key(key) {
                NoiseAction::Stay => self.mode = Mode::Noise(prompt),
                NoiseAction::Cancel => self.say(Level::Info, "noise and model error unchanged"),
                NoiseAction::Apply {
                    noise_mm,
                    model_error_mm,
                } => self.set_noise(noise_mm, model_error_mm),
            },
            Mode::Ports(mut prompt) => match prompt.key(key) {
                PortAction::Stay => self.mode = Mode::Ports(prompt),
                PortAction::Cancel => self.say(Level::Info, "port unchanged"),
                PortAction::Connect(spec) => return self.start_source(spec),
            },
            Mode::BadLines => match key.code {
                KeyCode::Esc | KeyCode::Char('w' | '?') => {}
                KeyCode::Char('q') => return self.ask_to_quit(),
                _ => self.mode = Mode::BadLines,
            },
            Mode::Messages(up) => match key.code {
                KeyCode::Esc | KeyCode::Char('m' | 'q') => {}
                KeyCode::Up | KeyCode::Char('k') => {
                    self.mode = Mode::Messages((up + 1).min(self.messages.len().saturating_sub(1)))
                }
                KeyCode::Down | KeyCode::Char('j') => {
                    self.mode = Mode::Messages(up.saturating_sub(1))
                }
                _ => self.mode = Mode::Messages(up),
            },
            Mode::Results(k) => {
                let last = self.rows.len().saturating_sub(1);
                match key.code {
                    KeyCode::Esc | KeyCode::Char('r' | 'q') => {}
                    KeyCode::Enter => self.show_old_row(k),
                    KeyCode::Up | KeyCode::Char('k') => {
                        self.mode = Mode::Results(k.saturating_sub(1))
                    }
                    KeyCode::Down | KeyCode::Char('j') => {
                        self.mode = Mode::Results((k + 1).min(last))
                    }
                    KeyCode::PageUp => self.mode = Mode::Results(k.saturating_sub(10)),
                    KeyCode::PageDown => self.mode = Mode::Results((k + 10).min(last)),
                    _ => self.mode = Mode::Results(k),
                }
            }
            Mode::Driven(mut prompt) => match prompt.key(key) {
                DrivenAction::Stay => self.mode = Mode::Driven(prompt),
                DrivenAction::Cancel => self.say(Level::Info, "driven cables unchanged"),
                DrivenAction::Apply(choice) => match self.estimator.check_slack(&choice) {
                    Ok(()) => {
                        let said = slack_label(&choice);
                        self.set_slack(choice);
                        self.say(
                            Level::Info,
                            format!("slack {said}: the next estimates use it"),
                        );
                    }
                    Err(e) => {
                        prompt.error = Some(e.to_string());
                        self.mode = Mode::Driven(prompt);
                    }
                },
            },
            Mode::CalibrateSetup(mut picker) => match picker.key(key) {
                FitPickerAction::Stay => self.mode = Mode::CalibrateSetup(picker),
                FitPickerAction::Cancel => self.say(Level::Info, "no calibration"),
                FitPickerAction::Start(fit) => return self.start_calibration(fit),
            },
            Mode::Calibration => match key.code {
                KeyCode::Esc | KeyCode::Char('k' | 'q') if self.calibrating.is_some() => {
                    self.cancel_calibration()
                }
                KeyCode::Enter | KeyCode::Char('y') if self.calibrated.is_some() => {
                    return self.write_calibrated();
                }
                KeyCode::Esc | KeyCode::Char('k' | 'q') => {
                    self.calibrated = None;
                    self.say(Level::Info, "calibration closed, nothing written");
                }
                _ => self.mode = Mode::Calibration,
            },
            Mode::ConfirmQuit => match key.code {
                KeyCode::Char('y' | 'q') => return self.quit(),
                KeyCode::Char('e') => self.open_export(),
                KeyCode::Esc | KeyCode::Char('n') => self.say(Level::Info, "not quitting"),
                _ => self.mode = Mode::ConfirmQuit,
            },
        }
        Effects::none()
    }
}

fn move_in_picker<T>(picker: &mut Picker<T>, code: KeyCode) {
    match code {
        KeyCode::Up | KeyCode::Char('k') | KeyCode::BackTab => picker.up(),
        KeyCode::Down | KeyCode::Char('j') | KeyCode::Tab => picker.down(),
        _ => {}
    }
}
