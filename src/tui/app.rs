//! The app's state and what each key does to it; no terminal in here, so it is tested as is.

use super::clock::Clock;
use super::event::Event;
use super::export::ExportPrompt;
use super::fields::{Field, FieldKind, parse_number};
use super::keys::KeyHint;
use super::live::{Link, Live, LiveSpec};
use super::picker::Picker;
use super::ports::{PortAction, PortPrompt};
use crate::estimate::{Estimate, EstimateError, Estimator, EstimatorOptions, SlackChoice};
use crate::session::TareKind;
use crate::session::{
    Columns, LogError, LogRow, RowMeta, SessionLog, export_log_file, export_rows, session_stem,
};
use crate::stream::SourceEvent;
use crate::stream::serial::DEFAULT_BAUD;

/// Rows of a session kept in memory for the history, the bars and the export.
pub const ROWS_KEPT: usize = 20_000;
use crate::model::profile::BUILTIN_PROFILES;
use crate::model::{Profile, ProfileError, Robot};
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// Where the profile in use came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProfileSource {
    File(PathBuf),
    BuiltIn(String),
}

impl ProfileSource {
    pub fn label(&self) -> String {
        match self {
            ProfileSource::File(p) => p.display().to_string(),
            ProfileSource::BuiltIn(name) => format!("built-in {name}"),
        }
    }

    pub fn load(&self) -> Result<Profile, ProfileError> {
        match self {
            ProfileSource::File(p) => Profile::from_file(p),
            ProfileSource::BuiltIn(name) => {
                Profile::builtin(name).ok_or_else(|| ProfileError::UnknownName(name.clone()))
            }
        }
    }
}

/// Which plane the side view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    #[default]
    XZ,
    YZ,
}

impl Projection {
    pub fn label(self) -> &'static str {
        match self {
            Projection::XZ => "x-z",
            Projection::YZ => "y-z",
        }
    }
}

/// Characters for the drawings: braille dots, or plain ASCII for terminals and captures
/// without braille.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Glyphs {
    #[default]
    Braille,
    Ascii,
}

/// The panes that share the right column as tabs when the terminal is too small to show
/// them all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pane {
    #[default]
    Shape,
    Disks,
    History,
}

impl Pane {
    pub fn label(self) -> &'static str {
        match self {
            Pane::Shape => "Side view",
            Pane::Disks => "Disks",
            Pane::History => "History",
        }
    }
}

/// What the keys currently go to.
#[derive(Debug, Clone, PartialEq)]
pub enum Mode {
    Normal,
    Help,
    Profiles(Picker<ProfileSource>),
    Slack(Picker<SlackChoice>),
    Export(ExportPrompt),
    /// `s`: choose a serial port and baud rate.
    Ports(PortPrompt),
    /// `w`: the last bad lines of the stream.
    BadLines,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warning,
    Error,
}

/// The line above the help bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub level: Level,
    pub text: String,
}

/// The estimate on screen, with what the operator saw of it.
#[derive(Debug, Clone)]
pub struct Shown {
    pub estimate: Estimate,
    /// Wall time of the estimate, as the operator waited for it.
    pub solve: Duration,
    /// When it was made.
    pub at: OffsetDateTime,
    /// Whether its row reached the log.
    pub logged: bool,
    /// Whether it came from the live stream (not from the fields).
    pub streamed: bool,
    /// The tensions applied, when known (typed, or sent by the demo) [N].
    pub applied_n: Vec<Option<f64>>,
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
}

impl Default for AppOptions {
    fn default() -> Self {
        AppOptions {
            log_dir: PathBuf::from("logs"),
            profiles_dir: PathBuf::from("profiles"),
            source: "keyboard".to_string(),
        }
    }
}

/// The keys outside the fields (the help bar always shows the last one).
pub const COMMAND_KEYS: &[KeyHint] = &[
    KeyHint::new("Enter", "estimate"),
    KeyHint::new("Tab/i", "fields"),
    KeyHint::new("p", "profile"),
    KeyHint::new("a", "slack"),
    KeyHint::new("v", "x-z/y-z"),
    KeyHint::new("b", "braille/ASCII"),
    KeyHint::new("t", "next tab"),
    KeyHint::new("l", "new log"),
    KeyHint::new("e", "export"),
    KeyHint::new("s", "serial port"),
    KeyHint::new("z/Z", "tare unloaded/straight"),
    KeyHint::new("w", "bad lines"),
    KeyHint::new("q", "quit"),
    KeyHint::new("?", "help"),
];

/// The keys of the help overlay.
pub const HELP_KEYS: &[KeyHint] = &[KeyHint::new("q", "quit"), KeyHint::new("?/Esc", "close")];

/// The whole state of the bench app.
pub struct App {
    profile: Profile,
    origin: ProfileSource,
    estimator: Estimator,
    fields: Vec<Field>,
    focus: Option<usize>,
    last_focus: usize,
    mode: Mode,
    slack: SlackChoice,
    pub projection: Projection,
    pub glyphs: Glyphs,
    /// The tab shown when panes share the right column.
    pub view_tab: Pane,
    /// The terminal's size (columns, rows), for the layout-dependent keys.
    screen: (u16, u16),
    options: AppOptions,
    log: Option<SessionLog>,
    log_error: Option<String>,
    /// The session's most recent rows, at most [`ROWS_KEPT`] (the log file has them all).
    rows: Vec<LogRow>,
    /// Rows of this session dropped from memory to keep it bounded.
    rows_dropped: usize,
    last: Option<Shown>,
    message: Option<Message>,
    clock: Box<dyn Clock>,
    session_start: Duration,
    quit: bool,
    /// The live stream shown, if one runs.
    live: Option<Live>,
    /// A source for the main loop to (re)start.
    source_request: Option<LiveSpec>,
}

impl App {
    /// The app on `profile`, focus in the first displacement field, no log file yet.
    pub fn new(
        profile: Profile,
        origin: ProfileSource,
        options: AppOptions,
        clock: Box<dyn Clock>,
    ) -> Result<App, EstimateError> {
        let estimator = new_estimator(&profile)?;
        let session_start = clock.monotonic();
        Ok(App {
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
            screen: (super::ui::MIN_WIDTH, super::ui::MIN_HEIGHT),
            options,
            log: None,
            log_error: None,
            rows: Vec::new(),
            rows_dropped: 0,
            last: None,
            message: None,
            clock,
            session_start,
            quit: false,
            live: None,
            source_request: None,
        })
    }

    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    pub fn profile_source(&self) -> &ProfileSource {
        &self.origin
    }

    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    pub fn robot(&self) -> &Robot {
        self.estimator.robot()
    }

    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The focused field (None: outside the fields).
    pub fn focus(&self) -> Option<usize> {
        self.focus
    }

    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    pub fn slack(&self) -> &SlackChoice {
        &self.slack
    }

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

    pub fn last(&self) -> Option<&Shown> {
        self.last.as_ref()
    }

    pub fn message(&self) -> Option<&Message> {
        self.message.as_ref()
    }

    /// The terminal's size as last reported.
    pub fn screen(&self) -> (u16, u16) {
        self.screen
    }

    pub fn should_quit(&self) -> bool {
        self.quit
    }

    /// The keys that work now, for the help bar.
    pub fn active_keys(&self) -> &'static [KeyHint] {
        match (&self.mode, self.focus) {
            (Mode::Normal, Some(_)) => super::fields::KEYS,
            (Mode::Normal, None) => COMMAND_KEYS,
            (Mode::Help, _) => HELP_KEYS,
            (Mode::Profiles(_) | Mode::Slack(_), _) => super::picker::KEYS,
            (Mode::Export(_), _) => super::export::KEYS,
            (Mode::Ports(_), _) => super::ports::KEYS,
            (Mode::BadLines, _) => HELP_KEYS,
        }
    }

    /// Whether the displacement fields no longer hold the values of the estimate shown.
    pub fn inputs_changed(&self) -> bool {
        let Some(shown) = self.last.as_ref().filter(|s| !s.streamed) else {
            return false;
        };
        self.fields
            .iter()
            .filter_map(|f| match f.kind {
                FieldKind::Displacement(i) => Some((i, parse_number(&f.text, f.kind))),
                _ => None,
            })
            .any(|(i, v)| match v {
                Ok(Some(v)) => shown.estimate.measured_mm.get(i) != Some(&v),
                _ => true,
            })
    }

    /// The tension a full bar stands for: the largest of the session, rounded up to 1, 2 or 5
    /// times a power of ten (at least 1 N).
    pub fn tension_scale_n(&self) -> f64 {
        let max = self
            .rows
            .iter()
            .filter_map(|r| r.values.as_ref())
            .flat_map(|v| v.tensions_n.iter().copied())
            .filter(|t| t.is_finite())
            .fold(1.0_f64, f64::max);
        super::scale::round_up(max)
    }

    fn say(&mut self, level: Level, text: impl Into<String>) {
        self.message = Some(Message {
            level,
            text: text.into(),
        });
    }

    /// Reacts to one event.
    pub fn handle(&mut self, event: Event) {
        match event {
            Event::Key(key) => self.on_key(key),
            Event::Resize(w, h) => self.screen = (w, h),
            Event::SourceFailed(why) => self.say(Level::Error, why),
            Event::Source(e) => {
                if let Some(live) = &mut self.live {
                    live.push(e);
                }
            }
            _ => {}
        }
    }

    /// Reacts to one key.
    pub fn on_key(&mut self, key: KeyEvent) {
        if key.kind == KeyEventKind::Release {
            return;
        }
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        if ctrl && matches!(key.code, KeyCode::Char('c' | 'C')) {
            self.quit = true;
            return;
        }
        match std::mem::replace(&mut self.mode, Mode::Normal) {
            Mode::Normal => match self.focus {
                Some(i) => self.field_key(i, key),
                None => self.command_key(key),
            },
            Mode::Help => match key.code {
                KeyCode::Esc | KeyCode::Char('?') => {}
                KeyCode::Char('q') => self.quit = true,
                _ => self.mode = Mode::Help,
            },
            Mode::Profiles(mut picker) => match key.code {
                KeyCode::Esc => {}
                KeyCode::Enter => {
                    if let Some(source) = picker.current().cloned() {
                        self.switch_profile(source);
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
                        if let Some(live) = &mut self.live {
                            live.pipeline.set_slack(choice.clone());
                        }
                        self.slack = choice;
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
                    if !self.export(&prompt) {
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
            Mode::Ports(mut prompt) => match prompt.key(key) {
                PortAction::Stay => self.mode = Mode::Ports(prompt),
                PortAction::Cancel => self.say(Level::Info, "port unchanged"),
                PortAction::Connect(spec) => self.start_source(spec),
            },
            Mode::BadLines => match key.code {
                KeyCode::Esc | KeyCode::Char('w' | '?') => {}
                KeyCode::Char('q') => self.quit = true,
                _ => self.mode = Mode::BadLines,
            },
        }
    }

    fn field_key(&mut self, i: usize, key: KeyEvent) {
        let plain = !key
            .modifiers
            .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT);
        let n = self.fields.len();
        match key.code {
            KeyCode::Char(c) if plain => {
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
            KeyCode::Char('u') if key.modifiers.contains(KeyModifiers::CONTROL) => {
                self.fields[i].clear()
            }
            // Esc and a key typed together arrive as Alt+key: leave the fields, then the key.
            KeyCode::Char(c) if key.modifiers == KeyModifiers::ALT => {
                self.leave_field(i);
                self.focus = None;
                self.command_key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
            }
            KeyCode::Backspace => self.fields[i].backspace(),
            KeyCode::Tab | KeyCode::Down => self.move_focus((i + 1) % n),
            KeyCode::BackTab | KeyCode::Up => self.move_focus((i + n - 1) % n),
            KeyCode::Enter => self.submit(),
            KeyCode::Esc => {
                self.leave_field(i);
                self.focus = None;
            }
            _ => {}
        }
    }

    fn leave_field(&mut self, i: usize) {
        if let Some(f) = self.fields.get_mut(i) {
            f.fresh = false;
        }
        self.last_focus = i;
    }

    fn move_focus(&mut self, to: usize) {
        if let Some(i) = self.focus {
            self.leave_field(i);
        }
        let to = to.min(self.fields.len().saturating_sub(1));
        if let Some(f) = self.fields.get_mut(to) {
            f.fresh = !f.text.is_empty();
        }
        self.focus = Some(to);
    }

    fn command_key(&mut self, key: KeyEvent) {
        match key.code {
            KeyCode::Enter => self.submit(),
            KeyCode::Tab | KeyCode::BackTab | KeyCode::Down | KeyCode::Up | KeyCode::Char('i') => {
                self.move_focus(self.last_focus)
            }
            KeyCode::Char('q') => self.quit = true,
            KeyCode::Char('?') => self.mode = Mode::Help,
            KeyCode::Char('p') => self.mode = Mode::Profiles(self.profile_picker()),
            KeyCode::Char('a') => self.mode = Mode::Slack(self.slack_picker()),
            KeyCode::Char('v') => {
                self.projection = match self.projection {
                    Projection::XZ => Projection::YZ,
                    Projection::YZ => Projection::XZ,
                }
            }
            KeyCode::Char('b') => {
                self.glyphs = match self.glyphs {
                    Glyphs::Braille => Glyphs::Ascii,
                    Glyphs::Ascii => Glyphs::Braille,
                }
            }
            KeyCode::Char('t') => {
                let tabs = super::ui::tabs(self, self.screen.0, self.screen.1);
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
            KeyCode::Char('e') => self.mode = Mode::Export(ExportPrompt::new(self.export_path())),
            KeyCode::Char('s') => {
                let (path, baud) = match self.live.as_ref().map(Live::spec) {
                    Some(LiveSpec::Serial { path, baud }) => (Some(path.as_str()), *baud),
                    _ => (None, DEFAULT_BAUD),
                };
                self.mode = Mode::Ports(PortPrompt::new(path, baud));
            }
            KeyCode::Char('z') => self.request_tare(TareKind::Unloaded),
            KeyCode::Char('Z') => self.request_tare(TareKind::Straight),
            KeyCode::Char('w') => self.mode = Mode::BadLines,
            KeyCode::Esc => self.message = None,
            _ => {}
        }
    }

    /// Keeps `row` in memory, dropping the oldest tenth once [`ROWS_KEPT`] are held, so that
    /// hours of a fast stream keep memory flat (the log file holds every row).
    fn keep_row(&mut self, row: LogRow) {
        if self.rows.len() >= ROWS_KEPT {
            let drop = ROWS_KEPT / 10;
            self.rows.drain(..drop);
            self.rows_dropped += drop;
        }
        self.rows.push(row);
    }

    /// Closes the log and forgets the session's rows; the next estimate opens a new file.
    fn new_session(&mut self) {
        self.log = None;
        self.log_error = None;
        if let Some(live) = &mut self.live {
            live.new_session();
        }
        self.rows.clear();
        self.rows_dropped = 0;
        self.session_start = self.clock.monotonic();
    }

    /// Parses the fields, estimates, logs the row and shows the result (in that order: the row
    /// is on disk before the screen shows the estimate). An invalid field is marked and nothing
    /// is estimated.
    pub fn submit(&mut self) {
        let n_act = self.profile.actuating.len();
        let mut measured = vec![f64::NAN; self.profile.sensing.len()];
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
                (FieldKind::Displacement(i), Ok(v)) => measured[i] = v.unwrap_or(f64::NAN),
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
            return;
        }

        let at = self.clock.now_utc();
        let started = self.clock.monotonic();
        let result = self.estimator.estimate(&measured, &self.slack, None);
        let solve = self.clock.monotonic().saturating_sub(started);
        let estimate = match result {
            Ok(e) => e,
            Err(e) => {
                if let EstimateError::OutOfRange { cable, .. }
                | EstimateError::NotFinite { cable, .. } = &e
                {
                    let cable = *cable;
                    if let Some(f) = self
                        .fields
                        .iter_mut()
                        .find(|f| f.kind == FieldKind::Displacement(cable - 1))
                    {
                        f.invalid = true;
                    }
                }
                self.say(Level::Error, format!("{e}; nothing estimated"));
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
        };
        let row = LogRow::from_estimate(meta, &estimate, solve);
        let logged = self.write_row(&row, at);
        let message = match (&logged, estimate.quality.reason()) {
            (Err(e), _) => (Level::Error, format!("NOT LOGGED: {e}")),
            (Ok(()), Some(reason)) => {
                let level = if estimate.converged {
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
        });
        self.say(message.0, message.1);
        for f in &mut self.fields {
            if f.kind == FieldKind::Note {
                f.clear();
            }
        }
        if self.focus.is_some() {
            self.move_focus(0);
        }
    }

    /// Appends `row` to the log, opening one first when none is open.
    fn write_row(&mut self, row: &LogRow, at: OffsetDateTime) -> Result<(), String> {
        let streamed = self.live.is_some();
        let result = self.open_log(at).and_then(|log| {
            if streamed {
                log.append_streamed(row)
            } else {
                log.append(row)
            }
        });
        self.log_error = result.as_ref().err().map(|e| e.to_string());
        result.map_err(|e| e.to_string())
    }

    /// The open log, created (named after `at`) when none is open.
    fn open_log(&mut self, at: OffsetDateTime) -> Result<&mut SessionLog, LogError> {
        let log = match self.log.take() {
            Some(log) => log,
            None => SessionLog::create(&self.options.log_dir, at, &self.profile)?,
        };
        Ok(self.log.insert(log))
    }

    /// The live stream shown, if any.
    pub fn live(&self) -> Option<&Live> {
        self.live.as_ref()
    }

    /// Streams from `spec` from now on (the main loop starts it); what the previous source
    /// had queued is logged first. Keys then go to the commands, not the fields.
    pub fn start_source(&mut self, spec: LiveSpec) {
        self.process_source(None);
        match Live::new(spec.clone(), &self.profile, self.clock.now_utc()) {
            Ok(mut live) => {
                live.pipeline.set_slack(self.slack.clone());
                self.say(Level::Info, format!("streaming from {}", live.label()));
                self.live = Some(live);
                self.source_request = Some(spec);
                if let Some(i) = self.focus.take() {
                    self.leave_field(i);
                }
            }
            Err(e) => self.say(Level::Error, e),
        }
    }

    /// The source the main loop is to start (taken once).
    pub fn take_source_request(&mut self) -> Option<LiveSpec> {
        self.source_request.take()
    }

    /// Source events waiting to be estimated and logged.
    pub fn source_pending(&self) -> usize {
        self.live.as_ref().map_or(0, Live::pending)
    }

    /// Whether more events can be queued (bounds the queue; the source's channel waits).
    pub fn source_wants_more(&self) -> bool {
        self.live.as_ref().is_some_and(Live::wants_more)
    }

    /// Estimates and logs the queued source events, oldest first, until `until` passes (all
    /// of them with None). Returns how many were handled.
    pub fn process_source(&mut self, until: Option<Instant>) -> usize {
        let mut n = 0;
        while until.is_none_or(|t| Instant::now() < t) {
            let Some(event) = self.live.as_mut().and_then(Live::pop) else {
                break;
            };
            self.source_event(event, None);
            n += 1;
        }
        n
    }

    /// Logs what is still queued as not estimated because of `reason` (quitting): nothing
    /// received is dropped silently.
    pub fn finish_source(&mut self, reason: &str) {
        while let Some(event) = self.live.as_mut().and_then(Live::pop) {
            self.source_event(event, Some(reason));
        }
    }

    fn request_tare(&mut self, kind: TareKind) {
        match &mut self.live {
            Some(live) => {
                live.pipeline.request_tare(kind);
                self.say(
                    Level::Info,
                    format!("{}: the next reading becomes the zero", kind.label()),
                );
            }
            None => self.say(
                Level::Warning,
                "taring needs a stream: start cablescope with --demo or --port, or press s",
            ),
        }
    }

    /// One event of the live source: a sample becomes a log row (estimated, or marked not
    /// estimated when `skip` says why or the estimator is behind), on disk before the screen
    /// shows it.
    fn source_event(&mut self, event: SourceEvent, skip: Option<&str>) {
        let Some(live) = &mut self.live else {
            return;
        };
        match event {
            SourceEvent::Sample {
                received,
                sample,
                applied_n,
                ..
            } => {
                live.count_sample(received);
                let behind = live.behind(received, self.clock.now_utc());
                let skip = skip.or(behind.then_some("the estimator was behind the stream"));
                let row = live
                    .pipeline
                    .row(received, &sample, applied_n.as_deref(), skip);
                let estimate = live
                    .pipeline
                    .last()
                    .filter(|e| row.values.is_some() && e.measured_mm == row.meta.measured_mm)
                    .cloned();
                let tared = live
                    .pipeline
                    .tare()
                    .filter(|_| row.has_note())
                    .map(|t| t.note());
                let logged = self.write_row(&row, received);
                if let Err(e) = &logged {
                    self.say(Level::Error, format!("NOT LOGGED: {e}"));
                } else if let Some(note) = tared {
                    self.say(Level::Info, format!("{note} (in the log)"));
                }
                if let Some(estimate) = estimate {
                    self.last = Some(Shown {
                        solve: estimate.elapsed,
                        estimate,
                        at: received,
                        logged: logged.is_ok(),
                        streamed: true,
                        applied_n: row.meta.applied_n.clone(),
                    });
                }
                self.keep_row(row);
            }
            SourceEvent::BadLine {
                received,
                line_no,
                bytes,
                error,
            } => {
                let csv = self.open_log(received).ok().map(|l| l.path().to_path_buf());
                if let Some(live) = &mut self.live {
                    live.bad_line(
                        csv.as_deref(),
                        received,
                        line_no,
                        &error.to_string(),
                        &bytes,
                    );
                }
            }
            SourceEvent::Connected(what) => {
                let again = matches!(live.link(), Link::Disconnected(_));
                live.set_link(Link::Connected);
                if again {
                    self.say(Level::Info, format!("{what}: connected again, streaming"));
                }
            }
            SourceEvent::Disconnected(why) => {
                live.set_link(Link::Disconnected(why.clone()));
                self.say(Level::Warning, why);
            }
            SourceEvent::Ended => {
                live.set_link(Link::Ended);
                let label = live.label();
                self.say(Level::Info, format!("{label}: the source has ended"));
            }
        }
    }

    /// The open log's file name.
    pub fn log_file_name(&self) -> Option<String> {
        self.log_path()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
    }

    /// The export path offered: beside the log, named after the session.
    fn export_path(&self) -> String {
        let stem = match self.log_path().and_then(|p| p.file_stem()) {
            Some(s) => s.to_string_lossy().into_owned(),
            None => session_stem(self.clock.now_utc()),
        };
        self.options
            .log_dir
            .join(format!("{stem}-export.csv"))
            .display()
            .to_string()
    }

    /// Writes the export; returns whether the prompt is done.
    fn export(&mut self, prompt: &ExportPrompt) -> bool {
        let typed = prompt.path.trim();
        if typed.is_empty() {
            self.say(Level::Error, "type a file path for the export");
            return false;
        }
        let path = expand_home(typed);
        let columns = Columns::for_profile(&self.profile);
        // A session longer than memory is exported from its log file, which has every row.
        let result = match (&self.log, self.rows_dropped) {
            (Some(log), dropped) if dropped > 0 => {
                export_log_file(log.path(), &path, prompt.filter)
            }
            _ => export_rows(&path, &columns, &self.rows, prompt.filter, &self.profile),
        };
        match result {
            Ok(n) => {
                let rows = if n == 1 { "row" } else { "rows" };
                self.say(
                    Level::Info,
                    format!(
                        "exported {n} {rows} ({}) to {}",
                        prompt.filter.label(),
                        path.display()
                    ),
                );
                true
            }
            Err(e) => {
                self.say(Level::Error, e.to_string());
                false
            }
        }
    }

    fn profile_picker(&self) -> Picker<ProfileSource> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&self.options.profiles_dir)
            .map(|dir| {
                dir.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                    .collect()
            })
            .unwrap_or_default();
        files.sort();
        let items: Vec<(String, ProfileSource)> = files
            .into_iter()
            .map(ProfileSource::File)
            .chain(
                BUILTIN_PROFILES
                    .iter()
                    .map(|(name, _)| ProfileSource::BuiltIn(name.to_string())),
            )
            .map(|s| (s.label(), s))
            .collect();
        Picker::new("Profile", items, &self.origin)
    }

    fn slack_picker(&self) -> Picker<SlackChoice> {
        let mut combos: Vec<Vec<usize>> = vec![Vec::new()];
        for segment in &self.robot().segments {
            combos = combos
                .iter()
                .flat_map(|c| {
                    segment.iter().map(move |&j| {
                        let mut next = c.clone();
                        next.push(j);
                        next
                    })
                })
                .collect();
        }
        let items: Vec<(String, SlackChoice)> = std::iter::once(SlackChoice::Auto)
            .chain(combos.into_iter().map(SlackChoice::Fixed))
            .map(|c| (slack_label(&c), c))
            .collect();
        Picker::new("Slack cables", items, &self.slack)
    }

    /// Loads another profile; a broken one leaves the current one in use.
    fn switch_profile(&mut self, source: ProfileSource) {
        let loaded = source
            .load()
            .map_err(|e| e.to_string())
            .and_then(|p| new_estimator(&p).map(|e| (p, e)).map_err(|e| e.to_string()));
        match loaded {
            Ok((profile, estimator)) => {
                // What the stream queued belongs to the old profile's log.
                self.process_source(None);
                self.fields = fields_for(&profile);
                self.profile = profile;
                self.estimator = estimator;
                self.origin = source;
                self.slack = SlackChoice::Auto;
                self.last = None;
                self.last_focus = 0;
                self.focus = Some(0);
                self.new_session();
                self.say(
                    Level::Info,
                    format!(
                        "profile {} loaded from {}; the next estimate starts a new log file",
                        self.profile.name,
                        self.origin.label()
                    ),
                );
                if let Some(spec) = self.live.as_ref().map(|l| l.spec().clone()) {
                    self.start_source(spec);
                }
            }
            Err(e) => self.say(
                Level::Error,
                format!("{e} (still using {})", self.profile.name),
            ),
        }
    }
}

fn move_in_picker<T>(picker: &mut Picker<T>, code: KeyCode) {
    match code {
        KeyCode::Up | KeyCode::Char('k') | KeyCode::BackTab => picker.up(),
        KeyCode::Down | KeyCode::Char('j') | KeyCode::Tab => picker.down(),
        _ => {}
    }
}

fn new_estimator(profile: &Profile) -> Result<Estimator, EstimateError> {
    Estimator::new(Robot::from_profile(profile), EstimatorOptions::default())
}

/// d1..dN, applied T1..Tr, note.
fn fields_for(profile: &Profile) -> Vec<Field> {
    (0..profile.sensing.len())
        .map(FieldKind::Displacement)
        .chain((0..profile.actuating.len()).map(FieldKind::Applied))
        .chain(std::iter::once(FieldKind::Note))
        .map(Field::new)
        .collect()
}

/// `automatic`, or the 1-based cable numbers: `cable 2`, `cables 2 and 5`.
pub fn slack_label(choice: &SlackChoice) -> String {
    match choice {
        SlackChoice::Auto => "automatic".to_string(),
        SlackChoice::Fixed(v) => {
            let numbers: Vec<String> = v.iter().map(|j| (j + 1).to_string()).collect();
            match numbers.as_slice() {
                [one] => format!("cable {one}"),
                _ => format!("cables {}", numbers.join(" and ")),
            }
        }
    }
}

/// `~/x` as `$HOME/x`.
fn expand_home(path: &str) -> PathBuf {
    match (path.strip_prefix("~/"), std::env::var_os("HOME")) {
        (Some(rest), Some(home)) => PathBuf::from(home).join(rest),
        _ => PathBuf::from(path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slack_labels_are_one_based() {
        assert_eq!(slack_label(&SlackChoice::Auto), "automatic");
        assert_eq!(slack_label(&SlackChoice::Fixed(vec![1])), "cable 2");
        assert_eq!(
            slack_label(&SlackChoice::Fixed(vec![1, 4])),
            "cables 2 and 5"
        );
    }
}
