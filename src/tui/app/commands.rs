//! The command keys, outside the fields: their table (the help bar and the help overlay show
//! it; the panes' own keys are defined beside their drawing) and what each command does.

use super::super::components::driven::DrivenPrompt;
use super::super::components::noise::NoisePrompt;
use super::super::components::ports::{self, PortPrompt};
use super::super::components::slack::slack_picker;
use super::super::components::{history, history_inspect, shape, status, tabs};
use super::super::effect::Effects;
use super::super::keys::{BACK_TAB, DOWN, ENTER, KeyHint, KeyRow, KeyTable, TAB, UP, char};
use super::super::layout;
use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::profile_picker;
use super::App;
use crate::session::TareKind;
use crate::stream::serial::DEFAULT_BAUD;
use crate::stream::settings::Settings;
use crossterm::event::KeyEvent;

/// What a command key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `Enter`: estimate the readings typed in the fields.
    Estimate,
    /// `Tab`, `i`: into the fields, at the one last in focus.
    Fields,
    /// `p`: pick another profile.
    Profile,
    /// `a`: pick the slack cables.
    Slack,
    /// `d`: name the driven cables.
    Driven,
    /// `n`: set the noise and the model error of the readings.
    Readings,
    /// `v`: the side view's next plane.
    View,
    /// `b`: braille or plain ASCII drawings.
    Glyphs,
    /// `c`: the history's next cable.
    HistoryCable,
    /// `h`: the history's next chart (tensions, displacements, residual).
    HistoryChart,
    /// `←`/`→` while paused: the history's cursor one estimate back (-1) or on (1).
    HistoryCursor(i64),
    /// `+`/`-` while paused: the history's time window halved (1) or doubled (-1).
    HistoryZoom(i32),
    /// `t`: the next tab, when panes share the right column.
    NextTab,
    /// `l`: a new session: the next estimate starts a new log.
    NewLog,
    /// `e`: export the session's rows.
    Export,
    /// `P`: the session's one-page summary figure.
    Summary,
    /// `k`: calibrate the profile to the session's rows with applied tensions.
    Calibrate,
    /// `s`: stream from a serial port.
    SerialPort,
    /// `S`: send a command to a port of the stream, toggle its DTR and RTS.
    Send,
    /// `z`: the next reading is the robot hanging unloaded (tare).
    TareUnloaded,
    /// `Z`: the next reading is the robot held straight (tare).
    TareStraight,
    /// `f`: the profile's filter over time on or off.
    Filter,
    /// `T`: clear the tare in force.
    ClearTare,
    /// `w`: the stream's last bad lines.
    BadLines,
    /// `space`: pause the display on the estimate shown (a replay itself while one runs), or
    /// resume.
    Pause,
    /// `x`: stop the stream.
    Stop,
    /// `m`: the message log.
    Messages,
    /// `L`: the line monitor, every line received.
    Monitor,
    /// `r`: the session's rows, to bring one back.
    Results,
    /// `q`: quit (asking first when rows reached no file).
    Quit,
    /// `?`: the help overlay.
    Help,
    /// A replay's rows: one on (1) or back (-1).
    Step(i64),
    /// A replay's tenths: on (1) or back (-1).
    Seek(i64),
    /// `Esc`: clear the message line.
    ClearMessage,
}

/// The keys outside the fields, as the help shows them (the help bar always shows the last
/// one).
pub const COMMAND_KEYS: &[KeyRow<Command>] = &[
    KeyRow::new("Enter", "estimate", &[(ENTER, Command::Estimate)]),
    KeyRow::new(
        "Tab/i",
        "fields",
        &[(TAB, Command::Fields), (char('i'), Command::Fields)],
    ),
    KeyRow::new("p", "profile", &[(char('p'), Command::Profile)]),
    KeyRow::new("a", "slack", &[(char('a'), Command::Slack)]),
    KeyRow::new("d", "driven cables", &[(char('d'), Command::Driven)]),
    KeyRow::new(
        "n",
        "noise + model error",
        &[(char('n'), Command::Readings)],
    ),
    shape::VIEW_KEY,
    shape::GLYPHS_KEY,
    history::CABLE_KEY,
    history::CHART_KEY,
    history_inspect::INSPECT_KEY,
    tabs::TAB_KEY,
    KeyRow::new("l", "new log", &[(char('l'), Command::NewLog)]),
    KeyRow::new("e", "export", &[(char('e'), Command::Export)]),
    KeyRow::new("P", "summary figure", &[(char('P'), Command::Summary)]),
    KeyRow::new("k", "calibrate", &[(char('k'), Command::Calibrate)]),
    KeyRow::new(
        "s/S",
        "serial port(s)/send",
        &[(char('s'), Command::SerialPort), (char('S'), Command::Send)],
    ),
    KeyRow::new(
        "z/Z",
        "tare unloaded/straight",
        &[
            (char('z'), Command::TareUnloaded),
            (char('Z'), Command::TareStraight),
        ],
    ),
    KeyRow::new("T", "clear tare", &[(char('T'), Command::ClearTare)]),
    KeyRow::new("f", "filter on/off", &[(char('f'), Command::Filter)]),
    KeyRow::new("w", "bad lines", &[(char('w'), Command::BadLines)]),
    KeyRow::new("L", "line monitor", &[(char('L'), Command::Monitor)]),
    KeyRow::new("space", "pause display", &[(char(' '), Command::Pause)]),
    KeyRow::new("x", "stop stream", &[(char('x'), Command::Stop)]),
    KeyRow::new("m", "messages", &[(char('m'), Command::Messages)]),
    KeyRow::new("r", "results", &[(char('r'), Command::Results)]),
    KeyRow::new("q", "quit", &[(char('q'), Command::Quit)]),
    KeyRow::new("?", "help", &[(char('?'), Command::Help)]),
];

/// What Enter does while a stream runs: the rows come from the stream, and Enter puts the
/// note typed on the next one.
pub const ENTER_WHILE_STREAMING: &str = "note next row";

/// `row`'s hint, with what Enter does while a stream runs (`streaming`).
pub fn hint_while(row: &KeyRow<Command>, streaming: bool) -> KeyHint {
    let hint = row.hint();
    if streaming && row.keys.iter().any(|(_, c)| *c == Command::Estimate) {
        KeyHint::new(hint.key, ENTER_WHILE_STREAMING)
    } else {
        hint
    }
}

/// The command keys: those the help shows, and the moves into the fields and Esc (the message
/// line's) it does not name.
pub const COMMANDS: KeyTable<Command> = KeyTable {
    shown: COMMAND_KEYS,
    unlisted: &[
        (BACK_TAB, Command::Fields),
        (DOWN, Command::Fields),
        (UP, Command::Fields),
        status::CLEAR_KEY,
    ],
};

/// The keys of a replay, shown first in the help bar and the help overlay while one runs
/// (`space` then pauses the replay, not the display). They are taken without a replay too,
/// and say that they need one.
pub const REPLAY_KEYS: &[KeyRow<Command>] = &[
    KeyRow::new("space", "pause replay", &[(char(' '), Command::Pause)]),
    KeyRow::new(".", "step", &[(char('.'), Command::Step(1))]),
    KeyRow::new(",", "step back", &[(char(','), Command::Step(-1))]),
    KeyRow::new(
        "[/]",
        "seek 10 %",
        &[
            (char('['), Command::Seek(-1)),
            (char(']'), Command::Seek(1)),
        ],
    ),
];

/// The keys of a replay ([`REPLAY_KEYS`]); none it does not show.
pub const REPLAY: KeyTable<Command> = KeyTable {
    shown: REPLAY_KEYS,
    unlisted: &[],
};

/// The command `key` stands for outside the fields (None: nothing happens).
pub fn command(key: KeyEvent) -> Option<Command> {
    REPLAY.command(key).or_else(|| COMMANDS.command(key))
}

impl App {
    /// A key outside the fields: the command of [`COMMANDS`] or [`REPLAY`] it stands for.
    pub(super) fn command_key(&mut self, key: KeyEvent) -> Effects {
        match command(key) {
            Some(command) => self.command(command),
            None => Effects::none(),
        }
    }

    /// Whether `command`'s key is worth showing now: `t` with tabs, the stream's keys with a
    /// stream, `T` with a tare.
    pub(super) fn command_available(&self, command: Command) -> bool {
        let (w, h) = self.screen;
        match command {
            Command::NextTab => !layout::tabs(&self.layout_contents(), w, h).is_empty(),
            Command::Pause => self.live.is_some() && !self.replaying(),
            Command::HistoryCursor(_) | Command::HistoryZoom(_) => self.history_inspectable(),
            Command::Stop
            | Command::TareUnloaded
            | Command::TareStraight
            | Command::BadLines
            | Command::Filter => self.live.is_some(),
            Command::ClearTare => self
                .live
                .as_ref()
                .is_some_and(|l| l.pipeline.tare().is_some()),
            _ => true,
        }
    }

    fn command(&mut self, command: Command) -> Effects {
        match command {
            Command::Estimate => self.submit(),
            Command::Fields => self.move_focus(self.last_focus),
            Command::Quit => return self.ask_to_quit(),
            Command::Help => self.mode = Mode::Help,
            Command::Messages => self.mode = Mode::Messages(0),
            Command::Monitor => self.mode = Mode::Monitor(0),
            Command::Results => self.mode = Mode::Results(0),
            Command::Filter => self.toggle_filter(),
            Command::Pause => self.toggle_pause(),
            Command::Stop => return self.request_stop(),
            Command::Step(rows) => self.step_replay(rows),
            Command::Seek(tenths) => self.seek_replay(tenths),
            Command::Profile => {
                self.mode = Mode::Profiles(profile_picker(&self.options.profiles_dir, &self.origin))
            }
            Command::Slack => self.mode = Mode::Slack(slack_picker(self.robot(), &self.slack)),
            Command::Driven => self.mode = Mode::Driven(DrivenPrompt::new(&self.slack)),
            Command::Readings => {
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
            Command::View => {
                self.projection = if self.screen.0 >= layout::SIDE_BY_SIDE_WIDTH {
                    self.projection.next_beside_top()
                } else {
                    self.projection.next()
                }
            }
            Command::Glyphs => self.glyphs = self.glyphs.toggled(),
            Command::HistoryCable => self.next_history_cable(),
            Command::HistoryChart => self.next_history_chart(),
            Command::HistoryCursor(by) if self.history_inspectable() => {
                self.history_inspect.step(&self.rows, by)
            }
            Command::HistoryZoom(by) if self.history_inspectable() => {
                self.history_inspect.zoom(&self.rows, by)
            }
            Command::HistoryCursor(_) | Command::HistoryZoom(_) => self.say(
                Level::Info,
                "the history is inspected while paused (space) or without a stream",
            ),
            Command::NextTab => {
                let tabs = layout::tabs(&self.layout_contents(), self.screen.0, self.screen.1);
                match tabs::next(&tabs, self.view_tab) {
                    Some(tab) => self.view_tab = tab,
                    None => self.say(Level::Info, "every pane is on screen"),
                }
            }
            Command::NewLog => {
                self.new_session();
                self.say(
                    Level::Info,
                    "new session: the next estimate starts a new log file",
                );
            }
            Command::Export => self.open_export(),
            Command::Summary => self.write_summary(),
            Command::Calibrate => self.calibrate_session(),
            Command::SerialPort => {
                let in_use = self
                    .live
                    .as_ref()
                    .and_then(|l| l.spec().source_spec())
                    .and_then(|spec| Settings::of_source(&spec))
                    .or_else(|| self.remembered.clone());
                let (path, baud) = match in_use {
                    Some(ports) => ports::prompt_text(&ports),
                    None => (None, DEFAULT_BAUD),
                };
                let prompt =
                    PortPrompt::new(path.as_deref(), baud).with_options(self.options.ports);
                self.mode = Mode::Ports(prompt);
            }
            Command::Send => self.open_send(),
            Command::TareUnloaded => self.request_tare(TareKind::Unloaded),
            Command::TareStraight => self.request_tare(TareKind::Straight),
            Command::ClearTare => self.clear_tare(),
            Command::BadLines => self.mode = Mode::BadLines,
            Command::ClearMessage => self.message = None,
        }
        Effects::none()
    }
}
