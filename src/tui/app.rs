//! The app's state and what each key does to it; no terminal in here, so it is tested as is.
//! A key goes to the fields (`app/entry.rs`: their key table and what each does), the command
//! keys (`app/commands.rs`: the same) or the open overlay, which answers it from its own
//! table (`tui::components`) with an action `app/overlays.rs` carries out. What needs the
//! main loop comes back as [`Effects`]. The other files below `app/` hold the session's
//! concerns: the live source, the replay, the calibration, the results list and the
//! session's actions (log, export, profiles).

pub mod calibration;
pub mod commands;
pub mod entry;
mod live_source;
mod overlays;
mod replay;
mod results;
mod session_actions;

use super::clock::Clock;
use super::components::{
    bad_lines, calibration as calibration_overlay, driven, export, fit_picker, help, messages,
    monitor, noise, picker, ports, profile_path, quit, results as results_list, send, tare,
};
use super::effect::{Effect, Effects};
use super::event::Event;
use super::fields::{Field, fields_for};
use super::keys::{Key, KeyHint, KeyTable};
use super::layout::{self, Contents, Pane};
use super::live::Live;
use super::message::{Level, Message, MessageLog};
use super::mode::Mode;
use super::profiles::ProfileSource;
use super::view::{Glyphs, Projection};
use crate::estimate::{Estimate, EstimateError, Estimator, EstimatorOptions, SlackChoice};
use crate::model::{Profile, Robot};
use crate::session::{ExportFilter, LogRow, SessionLog};
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::path::{Path, PathBuf};
use std::time::Duration;
use time::OffsetDateTime;

/// The full scale of the tension bars for a profile without `max_tension_n` \[N\]: the
/// largest tension of the paper's simulations.
pub const DEFAULT_BAR_SCALE_N: f64 = 10.0;

/// Rows of a session kept in memory for the history, the bars and the export.
pub const ROWS_KEPT: usize = 20_000;

/// The estimate on screen, with what the operator saw of it.
#[derive(Debug, Clone)]
pub struct Shown {
    /// The estimate as the estimator gave it (the filter's tensions are in `filtered`).
    pub estimate: Estimate,
    /// Wall time of the estimate, as the operator waited for it.
    pub solve: Duration,
    /// When it was made.
    pub at: OffsetDateTime,
    /// Whether its row reached the log.
    pub logged: bool,
    /// Whether it came from the live stream (not from the fields).
    pub streamed: bool,
    /// The tensions applied, when known (typed, or sent by the demo) \[N\].
    pub applied_n: Vec<Option<f64>>,
    /// An old row of the session brought back by the results list (`r`): its number.
    pub old_row: Option<usize>,
    /// The filter's tensions at this sample, when the filter is on (`f`).
    pub filtered: Option<crate::estimate::Filtered>,
    /// The equilibrium at the filtered tensions, the shape shown for a filtered estimate
    /// (solved once per frame for the estimate on screen, warm from the sample's own).
    pub filtered_shape: Option<crate::model::Equilibrium>,
}

impl Shown {
    /// The shape to draw: the equilibrium at the filtered tensions when the filter gave this
    /// estimate one, else the sample's own.
    pub fn shape(&self) -> Option<&crate::model::Equilibrium> {
        self.filtered_shape
            .as_ref()
            .or(self.estimate.equilibrium.as_ref())
    }

    /// The tip of [`Shown::shape`] \[mm\] (the estimate's own when there is no filtered shape).
    pub fn tip_mm(&self) -> [f64; 3] {
        match &self.filtered_shape {
            Some(eq) => {
                let tip = eq.eval.frames.tip() * 1e3;
                [tip[0], tip[1], tip[2]]
            }
            None => self.estimate.tip_mm,
        }
    }
}

/// Start-up settings.
#[derive(Debug, Clone)]
pub struct AppOptions {
    /// Where session logs go (created when missing).
    pub log_dir: PathBuf,
    /// Where `p` looks for profile files.
    pub profiles_dir: PathBuf,
    /// The `source` column: where readings come from.
    pub source: String,
    /// `--max-tension-n`: the operator's full scale of the tension bars \[N\], over the
    /// profile's `max_tension_n`.
    pub max_tension_n: Option<f64>,
    /// The settings file the ports are remembered in and offered from (None: none, as in
    /// tests; the app's own is `crate::stream::settings::settings_path`).
    pub settings: Option<PathBuf>,
    /// How the port prompt (`s`) opens ports unless its path line says otherwise (the
    /// command line's `--format`, `--baud`, framing, `--poll`, `--max-skew-ms`).
    pub ports: crate::stream::spec::PortOptions,
}

impl Default for AppOptions {
    fn default() -> Self {
        AppOptions {
            log_dir: PathBuf::from("logs"),
            profiles_dir: PathBuf::from("profiles"),
            source: "keyboard".to_string(),
            max_tension_n: None,
            settings: None,
            ports: Default::default(),
        }
    }
}

/// The whole state of the bench app.
pub struct App {
    /// The robot estimated.
    pub profile: Profile,
    /// Where the profile came from (built in, a file).
    pub origin: ProfileSource,
    estimator: Estimator,
    /// The entry fields: a reading per sensing cable, the applied tensions, the note.
    pub fields: Vec<Field>,
    /// The field being typed in (None: the command keys or an overlay have the keys).
    pub focus: Option<usize>,
    /// The field last typed in, where the focus goes back to from the command keys.
    pub last_focus: usize,
    /// The overlay open (`Normal`: none, the fields or the command keys have the keys).
    pub mode: Mode,
    /// The slack choice the estimator is given (`a`, `d`).
    pub slack: SlackChoice,
    /// The plane of the side view (`v`).
    pub projection: Projection,
    /// Braille or ASCII drawings (`b`).
    pub glyphs: Glyphs,
    /// The tab shown when panes share the right column.
    pub view_tab: Pane,
    /// The terminal's size (columns, rows), for the layout-dependent keys.
    screen: (u16, u16),
    /// The options the app was started with.
    pub options: AppOptions,
    log: Option<SessionLog>,
    log_error: Option<String>,
    /// The session's most recent rows, at most [`ROWS_KEPT`] (the log file has them all).
    pub rows: Vec<LogRow>,
    /// Rows of this session dropped from memory to keep it bounded.
    rows_dropped: usize,
    /// The first rows of `rows` that the last export of every row wrote to a file (and where).
    exported: (usize, Option<std::path::PathBuf>),
    /// The estimate on screen.
    pub last: Option<Shown>,
    /// The message line.
    pub message: Option<Message>,
    /// Every message said this session (`L` shows them).
    pub messages: MessageLog,
    /// The ports the settings file remembers, offered by the port prompt; None when there
    /// are none or the file is broken (then nothing is saved either).
    remembered: Option<crate::stream::settings::Settings>,
    clock: Box<dyn Clock>,
    session_start: Duration,
    /// The app is to end (the main loop stops).
    pub quit: bool,
    /// The live stream shown, if one runs.
    pub live: Option<Live>,
    /// `space`: the panes keep the estimate they show while rows go on being logged.
    pub paused: bool,
    /// The newest streamed estimate while paused, shown on resuming.
    held: Option<Shown>,
    /// A note typed while streaming, for the next streamed row.
    pending_note: Option<String>,
    /// The rows the last export took (the next prompt starts with them).
    export_filter: ExportFilter,
    /// `n`: the noise of every reading \[mm\] for the estimator and streams (None: the
    /// profile's).
    pub noise_mm: Option<f64>,
    /// `n`: the model error of every reading \[mm\] (None: the profile's).
    pub model_error_mm: Option<f64>,
    /// `k`: the calibration on screen.
    pub calibrated: Option<calibration::Calibrated>,
    /// The parameters the last calibration fitted (`k` offers them again).
    calibration_fit: Vec<crate::estimate::calibrate::FitItem>,
    /// `k`: the calibration running on the main loop's thread.
    pub calibrating: Option<calibration::Running>,
    /// Calibrations asked for so far (each run's id).
    calibration_runs: u64,
    /// `c`: the actuating cable whose band and values the history shows (0-based).
    pub history_cable: usize,
    /// `h`: what the history charts.
    pub history_chart: super::components::history::HistoryChart,
    /// The last key was Enter (a CR): an LF right after it is part of the same CR LF.
    after_cr: bool,
    /// The live feed out (`--emit`), when there is one: every row logged goes to it too.
    feed: Option<crate::session::Feed>,
    /// Tensions above the profile's limit, poor fits, a falling rate (the banner).
    alerts: super::alerts::Alerts,
    /// The history's cursor and zoom (while paused, or without a stream).
    pub history_inspect: super::components::history_inspect::Inspect,
    /// `S`: the port last sent to (or toggled) and the text last sent, offered again.
    send_to: (usize, String),
}

impl App {
    /// The app on `profile`, focus in the first displacement field, no log file yet.
    pub fn new(
        profile: Profile,
        origin: ProfileSource,
        options: AppOptions,
        clock: Box<dyn Clock>,
    ) -> Result<App, EstimateError> {
        let estimator = new_estimator(&profile, None, None)?;
        let session_start = clock.monotonic();
        let mut app = App {
            fields: fields_for(&profile),
            profile,
            origin,
            estimator,
            focus: Some(0),
            last_focus: 0,
            mode: Mode::Normal,
            slack: SlackChoice::Auto,
            projection: Projection::default(),
            glyphs: Glyphs::default(),
            view_tab: Pane::default(),
            screen: (layout::MIN_WIDTH, layout::MIN_HEIGHT),
            options,
            log: None,
            log_error: None,
            rows: Vec::new(),
            rows_dropped: 0,
            exported: (0, None),
            last: None,
            message: None,
            messages: MessageLog::default(),
            clock,
            session_start,
            quit: false,
            live: None,
            paused: false,
            held: None,
            pending_note: None,
            export_filter: ExportFilter::All,
            noise_mm: None,
            model_error_mm: None,
            calibrated: None,
            calibration_fit: crate::estimate::calibrate::CalibrateOptions::default().fit,
            calibrating: None,
            calibration_runs: 0,
            history_cable: 0,
            history_chart: Default::default(),
            after_cr: false,
            feed: None,
            alerts: super::alerts::Alerts::default(),
            history_inspect: Default::default(),
            remembered: None,
            send_to: (0, String::new()),
        };
        app.load_settings();
        Ok(app)
    }

    /// The profile in use.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Where the profile in use came from.
    pub fn profile_source(&self) -> &ProfileSource {
        &self.origin
    }

    /// The noise set with `n` \[mm\] (None: the profile's).
    pub fn noise_mm(&self) -> Option<f64> {
        self.noise_mm
    }

    /// The model error set with `n` \[mm\] (None: the profile's).
    pub fn model_error_mm(&self) -> Option<f64> {
        self.model_error_mm
    }

    /// The estimator of the profile in use, with the noise and model error set.
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    /// The robot of the profile in use.
    pub fn robot(&self) -> &Robot {
        self.estimator.robot()
    }

    /// The entry fields, in screen order.
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The focused field (None: outside the fields).
    pub fn focus(&self) -> Option<usize> {
        self.focus
    }

    /// What the keys go to now.
    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    /// The slack cables: automatic, fixed or driven.
    pub fn slack(&self) -> &SlackChoice {
        &self.slack
    }

    /// The `source` column of rows typed in the fields (`keyboard`).
    pub fn source(&self) -> &str {
        &self.options.source
    }

    /// The open log file.
    pub fn log_path(&self) -> Option<&Path> {
        self.log.as_ref().map(|l| l.path())
    }

    /// Rows in the open log file.
    pub fn log_rows(&self) -> usize {
        self.log.as_ref().map_or(0, |l| l.rows())
    }

    /// Why the last row could not be written (cleared by the next one that is).
    pub fn log_error(&self) -> Option<&str> {
        self.log_error.as_deref()
    }

    /// The rows of this session (since start, `l` or a profile change), logged or not.
    pub fn rows(&self) -> &[LogRow] {
        &self.rows
    }

    /// The estimate on screen, if there is one.
    pub fn last(&self) -> Option<&Shown> {
        self.last.as_ref()
    }

    /// The message line, if there is one.
    pub fn message(&self) -> Option<&Message> {
        self.message.as_ref()
    }

    /// The terminal's size as last reported.
    pub fn screen(&self) -> (u16, u16) {
        self.screen
    }

    /// Whether the operator quit (the main loop ends on the [`Effect::Quit`] that said so).
    pub fn should_quit(&self) -> bool {
        self.quit
    }

    /// Quits: the app is done, and the loop is told to end.
    fn quit(&mut self) -> Effects {
        self.quit = true;
        Effects::one(Effect::Quit)
    }

    /// The keys that work now, for the help bar: the hints of the table the next key is
    /// looked up in (outside the fields only the commands that do something now, a replay's
    /// first).
    pub fn active_keys(&self) -> Vec<KeyHint> {
        fn hints<C: Copy>(table: &KeyTable<C>) -> Vec<KeyHint> {
            table.hints().collect()
        }
        match (&self.mode, self.focus) {
            (Mode::Normal, Some(_)) => hints(&entry::KEYS),
            (Mode::Normal, None) => {
                let replay = if self.replaying() {
                    commands::REPLAY_KEYS
                } else {
                    &[]
                };
                let available = commands::COMMAND_KEYS
                    .iter()
                    .filter(|row| row.keys.iter().all(|(_, c)| self.command_available(*c)));
                let streaming = self.live.is_some();
                replay
                    .iter()
                    .chain(available)
                    .map(|row| commands::hint_while(row, streaming))
                    .collect()
            }
            (Mode::Help, _) => hints(&help::KEYS),
            (Mode::Profiles(_) | Mode::Slack(_), _) => hints(&picker::KEYS),
            (Mode::Export(_), _) => hints(&export::KEYS),
            (Mode::ProfilePath(_), _) => hints(&profile_path::KEYS),
            (Mode::Ports(_), _) => hints(&ports::KEYS),
            (Mode::Send(_), _) => hints(&send::KEYS),
            (Mode::BadLines, _) => hints(&bad_lines::KEYS),
            (Mode::Messages(_), _) => hints(&messages::KEYS),
            (Mode::Monitor(_), _) => hints(&monitor::KEYS),
            (Mode::ConfirmQuit, _) => hints(&quit::KEYS),
            (Mode::ConfirmTare(..), _) => hints(&tare::KEYS),
            (Mode::Results(_), _) => hints(&results_list::KEYS),
            (Mode::Noise(_), _) => hints(&noise::KEYS),
            (Mode::Driven(_), _) => hints(&driven::KEYS),
            (Mode::CalibrateSetup(_), _) => hints(&fit_picker::KEYS),
            (Mode::Calibration, _) => hints(calibration_overlay::keys(self)),
        }
    }

    /// What the layout of the panes depends on.
    pub fn layout_contents(&self) -> Contents {
        Contents {
            sensing: self.profile.sensing.len(),
            others: self.robot().reading_count() - self.profile.sensing.len(),
            actuating: self.profile.actuating.len(),
            disks: self.profile.disks.count,
            view_tab: self.view_tab,
        }
    }

    /// The message lines: why the estimate on screen is poor or failed (while the last
    /// message does not say it already), and the last message.
    pub fn message_lines(&self) -> [Option<(Level, String)>; 2] {
        let reason = self.last.as_ref().and_then(|s| {
            let reason = s.estimate.quality.reason()?;
            let said = self
                .message
                .as_ref()
                .is_some_and(|m| m.text.contains(reason));
            let level = if s.estimate.converged() {
                Level::Warning
            } else {
                Level::Error
            };
            (!said).then(|| (level, format!("{}: {reason}", s.estimate.quality.label())))
        });
        let message = self.message.as_ref().map(|m| (m.level, m.text.clone()));
        [reason, message]
    }

    /// The actuating cable (0-based) whose sd band and values the history shows (`c`).
    pub fn history_cable(&self) -> usize {
        self.history_cable
    }

    /// What the history charts (`h`).
    pub fn history_chart(&self) -> super::components::history::HistoryChart {
        self.history_chart
    }

    /// The history's cursor and zoom; they take effect while [`App::history_inspectable`].
    pub fn history_inspect(&self) -> &super::components::history_inspect::Inspect {
        &self.history_inspect
    }

    /// Whether the history can be inspected (cursor, zoom): the display or a replay paused,
    /// or no stream running, and two estimates to chart.
    pub fn history_inspectable(&self) -> bool {
        (self.paused() || self.live.is_none()) && self.history_points() >= 2
    }

    /// `h`: the next quantity the history charts.
    pub(super) fn next_history_chart(&mut self) {
        self.history_chart = self.history_chart.next();
    }

    /// `c`: the next actuating cable in the history.
    pub(super) fn next_history_cable(&mut self) {
        let n = self.profile.actuating.len().max(1);
        self.history_cable = (self.history_cable + 1) % n;
    }

    /// Estimates of the session that have tensions to chart.
    pub fn history_points(&self) -> usize {
        self.rows.iter().filter(|r| r.values.is_some()).count()
    }

    /// The tension a full bar stands for, fixed for the session: the operator's
    /// `--max-tension-n`, else the profile's `max_tension_n`, else [`DEFAULT_BAR_SCALE_N`],
    /// rounded up to 1, 2 or 5 times a power of ten. A larger tension is drawn as a full
    /// bar with an overflow mark, never by rescaling.
    pub fn tension_scale_n(&self) -> f64 {
        let max = self
            .options
            .max_tension_n
            .or(self.profile.max_tension_n)
            .filter(|t| t.is_finite() && *t > 0.0)
            .unwrap_or(DEFAULT_BAR_SCALE_N);
        super::scale::round_up(max)
    }

    /// Puts `text` on the message line and in the message log.
    pub fn say(&mut self, level: Level, text: impl Into<String>) {
        let message = Message {
            level,
            text: text.into(),
        };
        self.messages.push(self.clock.now_utc(), message.clone());
        self.message = Some(message);
    }

    /// The alerts active now and what raised them (the banner above the help bar).
    pub fn alerts(&self) -> &super::alerts::Alerts {
        &self.alerts
    }

    /// Logs alerts raised (as errors) and over (as information) in the message log; the
    /// banner shows the active ones, so the message line keeps the last action's message.
    fn log_alerts(&mut self, changes: Vec<super::alerts::Change>) {
        for change in changes {
            let level = match change {
                super::alerts::Change::Raised(_) => Level::Error,
                super::alerts::Change::Over(_) => Level::Info,
            };
            let text = change.text();
            self.messages
                .push(self.clock.now_utc(), Message { level, text });
        }
    }

    /// The last messages with their times (`m`).
    pub fn messages(&self) -> &MessageLog {
        &self.messages
    }

    /// Whether the panes are paused on a stream, or a replay is paused (`space`).
    pub fn paused(&self) -> bool {
        self.paused
            || self
                .live
                .as_ref()
                .and_then(|l| l.replay())
                .is_some_and(|r| r.paused())
    }

    /// The note waiting for the next streamed row.
    pub fn pending_note(&self) -> Option<&str> {
        self.pending_note.as_deref()
    }

    /// Reacts to one event; returns what the main loop is to do about it.
    pub fn handle(&mut self, event: Event) -> Effects {
        match event {
            Event::Key(key) => return self.on_key(key),
            Event::Resize(w, h) => self.screen = (w, h),
            Event::SourceFailed(why) => self.say(Level::Error, why),
            Event::CommandRefused(why) => self.say(Level::Warning, why),
            Event::Source(e) => {
                if let Some(live) = &mut self.live {
                    live.push(e);
                }
            }
            _ => {}
        }
        Effects::none()
    }

    /// Reacts to one key; returns what the main loop is to do about it.
    pub fn on_key(&mut self, key: KeyEvent) -> Effects {
        if key.kind == KeyEventKind::Release {
            return Effects::none();
        }
        // A caliper or indicator in keyboard mode ends a reading with CR, Tab, LF or CR LF. In
        // raw mode the terminal passes CR as Enter and LF as Ctrl-J: an LF right after a CR is
        // part of it (one terminator, not two), an LF on its own is an Enter.
        let line_feed = key.code == KeyCode::Char('\n')
            || (key.modifiers == KeyModifiers::CONTROL
                && matches!(key.code, KeyCode::Char('j' | 'J')));
        let after_cr = std::mem::replace(&mut self.after_cr, key.code == KeyCode::Enter);
        let key = match (line_feed, after_cr) {
            (true, true) => return Effects::none(),
            (true, false) => KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE),
            (false, _) => key,
        };
        // The fields take Ctrl-C as one of their keys; everywhere else it quits unsaid.
        let in_fields = self.mode == Mode::Normal && self.focus.is_some();
        if !in_fields && ANYWHERE_KEYS.command(key).is_some() {
            return self.quit();
        }
        match std::mem::replace(&mut self.mode, Mode::Normal) {
            Mode::Normal => match self.focus {
                Some(i) => self.field_key(i, key),
                None => self.command_key(key),
            },
            mode => self.overlay_key(mode, key),
        }
    }
}

/// Ctrl-C, which quits from every overlay and from the commands as it does from the fields
/// (the fields' keys list it; the help bar of the others has no room for it).
pub const ANYWHERE_KEYS: KeyTable<()> = KeyTable {
    shown: &[],
    unlisted: &[(Key::Ctrl('c'), ()), (Key::Ctrl('C'), ())],
};

fn new_estimator(
    profile: &Profile,
    noise_mm: Option<f64>,
    model_error_mm: Option<f64>,
) -> Result<Estimator, EstimateError> {
    Estimator::new(
        Robot::from_profile(profile),
        EstimatorOptions::with_readings(noise_mm, model_error_mm),
    )
}
