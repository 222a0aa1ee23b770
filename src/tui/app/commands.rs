//! The command keys: what each key outside the fields does.

use super::super::components::driven::DrivenPrompt;
use super::super::components::noise::NoisePrompt;
use super::super::components::picker::slack_picker;
use super::super::components::ports::PortPrompt;
use super::super::effect::Effects;
use super::super::layout;
use super::super::live::{Live, LiveSpec};
use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::profile_picker;
use super::App;
use crate::session::TareKind;
use crate::stream::serial::DEFAULT_BAUD;
use crossterm::event::{KeyCode, KeyEvent};

impl App {
    pub(super) fn command_key(&mut self, key: KeyEvent) -> Effects {
        match key.code {
            KeyCode::Enter => self.submit(),
            KeyCode::Tab | KeyCode::BackTab | KeyCode::Down | KeyCode::Up | KeyCode::Char('i') => {
                self.move_focus(self.last_focus)
            }
            KeyCode::Char('q') => return self.ask_to_quit(),
            KeyCode::Char('?') => self.mode = Mode::Help,
            KeyCode::Char('m') => self.mode = Mode::Messages(0),
            KeyCode::Char('r') => self.mode = Mode::Results(0),
            KeyCode::Char(' ') => self.toggle_pause(),
            KeyCode::Char('x') => return self.request_stop(),
            KeyCode::Char('.') => self.step_replay(1),
            KeyCode::Char(',') => self.step_replay(-1),
            KeyCode::Char('[') => self.seek_replay(-1),
            KeyCode::Char(']') => self.seek_replay(1),
            KeyCode::Char('p') => {
                self.mode = Mode::Profiles(profile_picker(&self.options.profiles_dir, &self.origin))
            }
            KeyCode::Char('a') => self.mode = Mode::Slack(slack_picker(self.robot(), &self.slack)),
            KeyCode::Char('d') => self.mode = Mode::Driven(DrivenPrompt::new(&self.slack)),
            KeyCode::Char('n') => {
                let e = &self.estimator;
                let in_use = |values: &[f64], own: Option<f64>| {
                    let shown = crate::estimate::value_or_range(values);
                    match own {
                        Some(_) => format!("{shown} mm (set)"),
                        None => format!("{shown} mm (profile's)"),
                    }
                };
                let prompt = NoisePrompt::new(
                    self.noise_mm,
                    self.model_error_mm,
                    (
                        in_use(e.noise_mm(), self.noise_mm),
                        in_use(e.model_error_mm(), self.model_error_mm),
                    ),
                );
                self.mode = Mode::Noise(prompt);
            }
            KeyCode::Char('v') => self.projection = self.projection.next(),
            KeyCode::Char('b') => self.glyphs = self.glyphs.toggled(),
            KeyCode::Char('t') => {
                let tabs = layout::tabs(&self.layout_contents(), self.screen.0, self.screen.1);
                match tabs.iter().position(|p| *p == self.view_tab) {
                    _ if tabs.len() < 2 => self.say(Level::Info, "every pane is on screen"),
                    Some(k) => self.view_tab = tabs[(k + 1) % tabs.len()],
                    None => self.view_tab = tabs[0],
                }
            }
            KeyCode::Char('l') => {
                self.new_session();
                self.say(
                    Level::Info,
                    "new session: the next estimate starts a new log file",
                );
            }
            KeyCode::Char('e') => self.open_export(),
            KeyCode::Char('P') => self.write_summary(),
            KeyCode::Char('k') => self.calibrate_session(),
            KeyCode::Char('s') => {
                let (path, baud) = match self.live.as_ref().map(Live::spec) {
                    Some(LiveSpec::Serial { path, baud }) => (Some(path.as_str()), *baud),
                    _ => (None, DEFAULT_BAUD),
                };
                self.mode = Mode::Ports(PortPrompt::new(path, baud));
            }
            KeyCode::Char('z') => self.request_tare(TareKind::Unloaded),
            KeyCode::Char('Z') => self.request_tare(TareKind::Straight),
            KeyCode::Char('T') => self.clear_tare(),
            KeyCode::Char('c') => self.next_history_cable(),
            KeyCode::Char('w') => self.mode = Mode::BadLines,
            KeyCode::Esc => self.message = None,
            _ => {}
        }
        Effects::none()
    }
}
