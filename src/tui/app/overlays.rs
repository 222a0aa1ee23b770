//! What the app does with the action of the open overlay's key: each overlay (in
//! `tui::components`) answers the key from its own key table and state; the app carries out
//! what the answer asks of the session (switch the profile, write the export, start a source
//! or a calibration, quit), or puts the overlay back to stay open.

use super::super::components::calibration::{self, CalibrationAction};
use super::super::components::driven::DrivenAction;
use super::super::components::export::ExportAction;
use super::super::components::fit_picker::FitPickerAction;
use super::super::components::help::{self, HelpAction};
use super::super::components::noise::NoiseAction;
use super::super::components::picker::PickerAction;
use super::super::components::ports::PortAction;
use super::super::components::profile_path::{ProfilePathAction, ProfilePathPrompt};
use super::super::components::quit::{self, QuitAction};
use super::super::components::results::{self, ResultsAction};
use super::super::components::slack::slack_label;
use super::super::components::tare::{self, TareAnswer};
use super::super::components::{bad_lines, messages, monitor};
use super::super::effect::Effects;
use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::ProfileChoice;
use super::App;
use crossterm::event::KeyEvent;

impl App {
    /// Estimates the next samples, manual and streamed, with `choice`.
    fn set_slack(&mut self, choice: crate::estimate::SlackChoice) {
        if let Some(live) = &mut self.live {
            live.pipeline.set_slack(choice.clone());
        }
        self.slack = choice;
    }

    /// Esc and a key typed fast closed a prompt: said, then the key as if the prompt was not.
    pub(super) fn closed_then(&mut self, key: KeyEvent) -> Effects {
        self.say(Level::Info, "closed");
        self.on_key(key)
    }

    /// A key for the overlay `mode` (taken out of the app; put back to stay open).
    pub(super) fn overlay_key(&mut self, mode: Mode, key: KeyEvent) -> Effects {
        match mode {
            Mode::Normal => {}
            Mode::Help => match help::key(key) {
                HelpAction::Stay => self.mode = Mode::Help,
                HelpAction::Close => {}
                HelpAction::Quit => return self.ask_to_quit(),
            },
            Mode::BadLines => match bad_lines::key(key) {
                HelpAction::Stay => self.mode = Mode::BadLines,
                HelpAction::Close => {}
                HelpAction::Quit => return self.ask_to_quit(),
            },
            Mode::Profiles(mut picker) => match picker.key(key) {
                PickerAction::Stay => self.mode = Mode::Profiles(picker),
                PickerAction::Cancel => {}
                PickerAction::Select => match picker.current().cloned() {
                    Some(ProfileChoice::Load(source)) => return self.switch_profile(source),
                    Some(ProfileChoice::TypePath) => {
                        self.mode = Mode::ProfilePath(ProfilePathPrompt::default())
                    }
                    None => {}
                },
            },
            Mode::ProfilePath(mut prompt) => match prompt.key(key) {
                ProfilePathAction::Stay => self.mode = Mode::ProfilePath(prompt),
                ProfilePathAction::Cancel => self.say(Level::Info, "profile unchanged"),
                ProfilePathAction::Load => match self.profile_at(&prompt.path) {
                    Ok(source) => return self.switch_profile(source),
                    Err(why) => {
                        prompt.error = Some(why.to_string());
                        self.mode = Mode::ProfilePath(prompt);
                    }
                },
                ProfilePathAction::CloseThen(key) => return self.closed_then(key),
            },
            Mode::Slack(mut picker) => match picker.key(key) {
                PickerAction::Stay => self.mode = Mode::Slack(picker),
                PickerAction::Cancel => {}
                PickerAction::Select => {
                    if let Some(choice) = picker.current().cloned() {
                        self.say(Level::Info, format!("slack: {}", slack_label(&choice)));
                        self.set_slack(choice);
                    }
                }
            },
            Mode::Export(mut prompt) => match prompt.key(key) {
                ExportAction::Stay => self.mode = Mode::Export(prompt),
                ExportAction::Cancel => self.say(Level::Info, "export cancelled"),
                ExportAction::Write => {
                    if let Err(e) = self.export(&prompt) {
                        prompt.error = Some(e.to_string());
                        self.mode = Mode::Export(prompt);
                    }
                }
                ExportAction::CloseThen(key) => return self.closed_then(key),
            },
            Mode::Noise(mut prompt) => match prompt.key(key) {
                NoiseAction::Stay => self.mode = Mode::Noise(prompt),
                NoiseAction::Cancel => self.say(Level::Info, "noise and model error unchanged"),
                NoiseAction::Apply {
                    noise_mm,
                    model_error_mm,
                } => self.set_noise(noise_mm, model_error_mm),
                NoiseAction::CloseThen(key) => return self.closed_then(key),
            },
            Mode::Ports(mut prompt) => match prompt.key(key, &self.profile) {
                PortAction::Stay => self.mode = Mode::Ports(prompt),
                PortAction::Cancel => self.say(Level::Info, "port unchanged"),
                PortAction::Connect(spec) => return self.start_source(spec),
                PortAction::CloseThen(key) => return self.closed_then(key),
            },
            Mode::Send(prompt) => return self.send_key(prompt, key),
            Mode::Messages(up) => {
                if let Some(up) = messages::key(up, self.messages.len(), key) {
                    self.mode = Mode::Messages(up);
                }
            }
            Mode::Monitor(up) => {
                let count = self.live.as_ref().map_or(0, |l| l.monitor().len());
                if let Some(up) = monitor::key(up, count, key) {
                    self.mode = Mode::Monitor(up);
                }
            }
            Mode::Results(k) => match results::key(k, self.rows.len(), key) {
                ResultsAction::Highlight(k) => self.mode = Mode::Results(k),
                ResultsAction::Show(k) => self.show_old_row(k),
                ResultsAction::Close => {}
            },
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
            Mode::Calibration => match calibration::key(self, key) {
                CalibrationAction::Cancel => self.cancel_calibration(),
                CalibrationAction::Write if self.calibrated.is_some() => {
                    return self.write_calibrated();
                }
                CalibrationAction::Close => {
                    self.calibrated = None;
                    self.say(Level::Info, "calibration closed, nothing written");
                }
                CalibrationAction::Write | CalibrationAction::Stay => self.mode = Mode::Calibration,
            },
            Mode::ConfirmTare(kind, why) => match tare::key(key) {
                TareAnswer::Open => self.mode = Mode::ConfirmTare(kind, why),
                TareAnswer::Tare => self.take_tare(kind),
                TareAnswer::Keep => self.say(Level::Info, "no tare: the zero in force is kept"),
            },
            Mode::ConfirmQuit => match quit::key(key) {
                QuitAction::Open => self.mode = Mode::ConfirmQuit,
                QuitAction::Quit => return self.quit(),
                QuitAction::Export => self.open_export(),
                QuitAction::Stay => self.say(Level::Info, "not quitting"),
            },
        }
        Effects::none()
    }
}
