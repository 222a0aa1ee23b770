//! A live stream in the app: which source runs, its link state, the samples waiting to be
//! estimated, the bad lines and the errors log. Built on the public stream library
//! (`crate::stream::source`, `crate::session::Pipeline`); no terminal and no threads here:
//! the main loop starts the source and hands its events over. A replay is no thread: its
//! rows are read here and fed by the app as they fall due (`crate::stream::replay`).

use super::error::AppError;
use crate::estimate::EstimatorOptions;
use crate::model::Profile;
use crate::session::Sample;
use crate::session::read_recording;
use crate::session::{ErrorsLog, MAX_LAG, Pipeline};
use crate::stream::SourceSpec;
use crate::stream::control::{ModemLine, PortCommand, escaped};
use crate::stream::gauges::GaugePort;
use crate::stream::ports::PortState;
use crate::stream::replay::Replay;
use crate::stream::settings::Remember;
use crate::stream::{SourceEvent, SourceHandle};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use time::OffsetDateTime;

/// Bad lines kept for the screen (every one goes to the errors log).
pub const RECENT_BAD_LINES: usize = 5;

/// Lines the line monitor (`L`) keeps, the newest.
pub const MONITOR_LINES: usize = 500;

/// How a received line was read, as the line monitor lists it.
#[derive(Debug, Clone, PartialEq)]
pub enum LineRead {
    /// A reading: its values as the source gave them (device units).
    Value(String),
    /// The device said it has no reading (`ERR3`, a Mitutoyo status).
    DeviceError(String),
    /// Sent to the device (`S`), as typed back (`1\r`).
    Sent(String),
    /// Not a reading: why, and the line's text.
    Bad {
        /// Why it is not a reading.
        error: String,
        /// The line as received (not UTF-8 shown replaced).
        text: String,
    },
}

/// A received line in the line monitor.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorLine {
    /// When it arrived.
    pub received: OffsetDateTime,
    /// Where from: the port, or a gauge's channel and port (`d2 /dev/ttyUSB1`).
    pub from: String,
    /// How it was read.
    pub read: LineRead,
}

/// The lines the header judges the stream by: when most of the last ones are bad, it says why.
pub const JUDGED_LINES: usize = 50;

/// Events taken off a source's channel ahead of the one being estimated, at most.
pub const LOOKAHEAD: usize = 4096;

/// What the app streams from.
#[derive(Debug, Clone, PartialEq)]
pub enum LiveSpec {
    /// The built-in demo.
    Demo {
        /// Samples per second.
        rate_hz: f64,
    },
    /// A serial port of every channel.
    Serial {
        /// The port's path.
        path: String,
        /// Its baud rate.
        baud: u32,
        /// The device's line format.
        format: crate::stream::formats::DeviceFormat,
        /// Data bits, parity and stop bits.
        framing: crate::stream::serial::Framing,
    },
    /// A gauge per channel (`--port d1=PATH --port d2=PATH`), their readings assembled
    /// into samples at most `max_skew` apart.
    Gauges {
        /// The gauges, in the profile's channel order.
        ports: Vec<GaugePort>,
        /// The widest spread of a sample's readings in time; a wider one is refused.
        max_skew: std::time::Duration,
    },
    /// A recorded session log, fed back by the app.
    Replay {
        /// The recorded log.
        log: PathBuf,
        /// Times the recorded pace.
        speed: f64,
    },
}

impl LiveSpec {
    /// The app's stream of the serial source `spec` (the demo at its rate).
    pub fn of_source(spec: SourceSpec) -> LiveSpec {
        match spec {
            SourceSpec::Serial {
                path,
                baud,
                format,
                framing,
            } => LiveSpec::Serial {
                path,
                baud,
                format,
                framing,
            },
            SourceSpec::Gauges { ports, max_skew } => LiveSpec::Gauges { ports, max_skew },
            SourceSpec::Demo { rate_hz, .. } => LiveSpec::Demo { rate_hz },
        }
    }

    /// The `source` column: `demo`, the port path or the replayed file.
    pub fn label(&self) -> String {
        match self {
            LiveSpec::Replay { log, .. } => log.display().to_string(),
            other => other.stream_spec().map(|s| s.label()).unwrap_or_default(),
        }
    }

    fn stream_spec(&self) -> Option<SourceSpec> {
        match self {
            LiveSpec::Demo { rate_hz } => Some(SourceSpec::Demo {
                rate_hz: *rate_hz,
                seed: 1,
            }),
            LiveSpec::Serial {
                path,
                baud,
                format,
                framing,
            } => Some(SourceSpec::Serial {
                path: path.clone(),
                baud: *baud,
                format: *format,
                framing: *framing,
            }),
            LiveSpec::Gauges { ports, max_skew } => Some(SourceSpec::Gauges {
                ports: ports.clone(),
                max_skew: *max_skew,
            }),
            LiveSpec::Replay { .. } => None,
        }
    }

    /// The source as `stream` would open it (None: a replay).
    pub fn source_spec(&self) -> Option<SourceSpec> {
        self.stream_spec()
    }

    /// Starts the source thread for `profile` (a replay has none: the app feeds its rows).
    pub fn spawn(&self, profile: &Profile) -> Result<SourceHandle, AppError> {
        match self.stream_spec() {
            Some(spec) => spec.spawn(profile).map_err(|source| AppError::Source {
                label: self.label(),
                source,
            }),
            None => Err(AppError::NotThreaded(self.label())),
        }
    }

    /// Whether the source runs on a thread the main loop starts (not a replay).
    pub fn threaded(&self) -> bool {
        self.stream_spec().is_some()
    }
}

/// The link to the source, as the header shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Link {
    /// Started, nothing heard yet.
    Starting,
    /// Samples are arriving.
    Connected,
    /// The device went away (the serial source retries every second); why.
    Disconnected(String),
    /// The source has nothing more (a replay at its end).
    Ended,
}

/// A bad line as the screen lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct BadLine {
    /// The line's number since the source started, 1-based.
    pub line_no: u64,
    /// Why it is not a sample.
    pub error: String,
}

/// The state of the stream the app is showing.
pub struct Live {
    spec: LiveSpec,
    pub(crate) pipeline: Pipeline,
    link: Link,
    /// When the link was last found disconnected (None while it is not).
    disconnected_at: Option<OffsetDateTime>,
    queue: VecDeque<SourceEvent>,
    recent_bad: VecDeque<BadLine>,
    errors: Option<ErrorsLog>,
    errors_error: Option<String>,
    /// Reception times of the samples of the last second, for the rate.
    recent: VecDeque<OffsetDateTime>,
    /// Whether each of the last [`JUDGED_LINES`] lines was good.
    judged: VecDeque<bool>,
    /// What the last bad line had wrong, in words for the header.
    last_wrong: Option<String>,
    /// The recorded rows of a replay and where it is.
    pub(crate) replay: Option<Replay>,
    /// A replay's lines that could not be replayed (line, why), said once at the start.
    pub(crate) unreadable: Vec<(usize, String)>,
    /// What each gauge's port is doing, with a gauge per channel (empty otherwise).
    ports: Vec<PortState>,
    /// The ports remembered in the settings file once they gave a whole sample.
    pub(crate) remember: Remember,
    /// The last [`MONITOR_LINES`] lines received, oldest first.
    monitor: VecDeque<MonitorLine>,
    /// The profile's channels' names, in its order (`d1`).
    names: Vec<String>,
    /// Each port's DTR and RTS: as set (confirmed by its reader), and as last asked for.
    modem: Vec<Modem>,
}

/// A port's DTR and RTS (in that order) as the operator set them (None: as the port opened
/// them) and as last asked for (None: no toggle on its way).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Modem {
    set: [Option<bool>; 2],
    asked: [Option<bool>; 2],
}

fn line_index(line: ModemLine) -> usize {
    match line {
        ModemLine::Dtr => 0,
        ModemLine::Rts => 1,
    }
}

impl Live {
    /// The stream of `spec` estimated with `options` (the noise set with `n`).
    pub fn new(
        spec: LiveSpec,
        profile: &Profile,
        started: OffsetDateTime,
        options: EstimatorOptions,
    ) -> Result<Live, AppError> {
        let mut pipeline = Pipeline::with_options(profile, &spec.label(), started, options)?;
        let (mut replay, mut unreadable) = (None, Vec::new());
        if let LiveSpec::Replay { log, speed } = &spec {
            pipeline.readings_in_mm();
            let recording = read_recording(log, &crate::session::Columns::for_profile(profile))?;
            if recording.is_empty() {
                return Err(AppError::NothingToReplay(log.clone()));
            }
            unreadable = recording.unreadable.clone();
            replay = Some(Replay::new(recording, *speed));
        }
        Ok(Live {
            spec,
            pipeline,
            link: Link::Starting,
            disconnected_at: None,
            queue: VecDeque::new(),
            recent_bad: VecDeque::new(),
            errors: None,
            errors_error: None,
            recent: VecDeque::new(),
            judged: VecDeque::new(),
            last_wrong: None,
            replay,
            unreadable,
            ports: Vec::new(),
            remember: Remember::default(),
            monitor: VecDeque::new(),
            names: profile.channels().iter().map(|k| k.name()).collect(),
            modem: Vec::new(),
        })
    }

    /// The replay, when this stream is one: its position, pause and what it logged.
    pub fn replay(&self) -> Option<&Replay> {
        self.replay.as_ref()
    }

    /// What the stream is from.
    pub fn spec(&self) -> &LiveSpec {
        &self.spec
    }

    /// The `source` column: `demo`, the port path or the replayed file.
    pub fn label(&self) -> String {
        self.spec.label()
    }

    /// The link to the source.
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The link as it is now; a new disconnection is counted.
    pub fn set_link(&mut self, link: Link) {
        if matches!(link, Link::Disconnected(_)) && !matches!(self.link, Link::Disconnected(_)) {
            self.pipeline.counts.disconnects += 1;
        }
        if !matches!(link, Link::Disconnected(_)) {
            self.disconnected_at = None;
        }
        self.link = link;
    }

    /// The link found disconnected at `at` (`why`): counted, and the time kept while it
    /// lasts (the first time, when the source says so again while retrying).
    pub fn disconnect(&mut self, why: String, at: OffsetDateTime) {
        self.set_link(Link::Disconnected(why));
        self.disconnected_at.get_or_insert(at);
    }

    /// Since when the link is disconnected, or a gauge out (the first of them), while it is:
    /// no estimate is made meanwhile.
    pub fn disconnected_since(&self) -> Option<OffsetDateTime> {
        let out = self
            .ports
            .iter()
            .filter_map(|p| match p.link {
                crate::stream::ports::Link::Out { since, .. } => Some(since),
                _ => None,
            })
            .min();
        match (self.disconnected_at, out) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// What each gauge's port is doing, in the profile's channel order (empty but with a
    /// gauge per channel).
    pub fn ports(&self) -> &[PortState] {
        &self.ports
    }

    /// The ports' states as the source says they are now; the ports whose state changed,
    /// each with whether it was out before.
    pub fn set_ports(&mut self, states: Vec<PortState>) -> Vec<(bool, PortState)> {
        let changed = states
            .iter()
            .filter(|s| !self.ports.contains(s))
            .map(|s| {
                let was_out = self
                    .ports
                    .iter()
                    .any(|old| old.channel == s.channel && !old.link.waited_for());
                (was_out, s.clone())
            })
            .collect();
        self.ports = states;
        changed
    }

    /// The last lines received, oldest first (at most [`MONITOR_LINES`]).
    pub fn monitor(&self) -> &VecDeque<MonitorLine> {
        &self.monitor
    }

    /// Lists a received line in the monitor, the oldest dropped past [`MONITOR_LINES`].
    fn monitored(&mut self, line: MonitorLine) {
        if self.monitor.len() == MONITOR_LINES {
            self.monitor.pop_front();
        }
        self.monitor.push_back(line);
    }

    /// Lists a sample's lines: one of a port of every channel, or each gauge's reading in
    /// it (at its own reception time) with a gauge per channel.
    pub fn monitor_sample(&mut self, received: OffsetDateTime, sample: &Sample) {
        let value = |v: f64| format!("{v}");
        if sample.received_each.is_empty() {
            let text = sample
                .values
                .iter()
                .zip(&self.names)
                .map(|(v, n)| format!("{n}={}", value(*v)))
                .collect::<Vec<_>>()
                .join(" ");
            let from = self.label();
            self.monitored(MonitorLine {
                received,
                from,
                read: LineRead::Value(text),
            });
            return;
        }
        let mut readings: Vec<(OffsetDateTime, usize)> = sample
            .received_each
            .iter()
            .enumerate()
            .filter_map(|(j, t)| t.map(|t| (t, j)))
            .collect();
        readings.sort();
        for (at, j) in readings {
            let name = self.names.get(j).cloned().unwrap_or_default();
            let from = self.gauge_from(&name);
            self.monitored(MonitorLine {
                received: at,
                from,
                read: LineRead::Value(value(sample.values[j])),
            });
        }
    }

    /// Where a gauge's line came from, as the monitor lists it: `d2 /dev/ttyUSB1`.
    fn gauge_from(&self, name: &str) -> String {
        if let Some(p) = self.ports.iter().find(|p| p.channel == name) {
            return format!("{name} {}", p.path);
        }
        let listed = self.command_ports().into_iter().find(|p| {
            p.split_once(' ')
                .is_some_and(|(channel, _)| channel == name)
        });
        listed.unwrap_or_else(|| name.to_string())
    }

    /// Lists a line that is not a reading (`device` when the device said so), of the gauge
    /// of channel `channel` when it is one of several.
    pub fn monitor_bad(
        &mut self,
        received: OffsetDateTime,
        channel: Option<&str>,
        error: &str,
        bytes: &[u8],
        device: bool,
    ) {
        let text = String::from_utf8_lossy(bytes).into_owned();
        let from = match channel {
            Some(name) => self.gauge_from(name),
            None => self.label(),
        };
        let read = if device {
            LineRead::DeviceError(error.to_string())
        } else {
            LineRead::Bad {
                error: error.to_string(),
                text,
            }
        };
        self.monitored(MonitorLine {
            received,
            from,
            read,
        });
    }

    /// The ports that take commands (`S`), as the monitor names them: the port of every
    /// channel, or each gauge's channel and port (`d2 /dev/ttyUSB1`); none for the demo and
    /// a replay.
    pub fn command_ports(&self) -> Vec<String> {
        match &self.spec {
            LiveSpec::Serial { path, .. } => vec![path.clone()],
            LiveSpec::Gauges { ports, .. } => ports
                .iter()
                .map(|p| format!("{} {}", p.channel.name(), p.path))
                .collect(),
            LiveSpec::Demo { .. } | LiveSpec::Replay { .. } => Vec::new(),
        }
    }

    /// Port `port`'s DTR and RTS as set (None: as the port opened them).
    pub fn modem_lines(&self, port: usize) -> [Option<bool>; 2] {
        self.modem.get(port).map_or([None, None], |m| m.set)
    }

    fn modem_mut(&mut self, port: usize) -> &mut Modem {
        if self.modem.len() <= port {
            self.modem.resize(port + 1, Modem::default());
        }
        &mut self.modem[port]
    }

    /// The level a toggle of port `port`'s `line` asks for: the other one than the last
    /// asked or set (a port opens with both raised, on most systems), noted as asked.
    pub fn toggle_line(&mut self, port: usize, line: ModemLine) -> bool {
        let m = self.modem_mut(port);
        let j = line_index(line);
        let on = !m.asked[j].or(m.set[j]).unwrap_or(true);
        m.asked[j] = Some(on);
        on
    }

    /// Port `port`'s reader carried out `command` at `at` (`done`) or refused it: a line
    /// set is noted, bytes sent are listed in the monitor. The port's name, for the message.
    pub fn command_outcome(
        &mut self,
        at: OffsetDateTime,
        port: usize,
        command: &PortCommand,
        done: bool,
    ) -> String {
        let from = self
            .command_ports()
            .get(port)
            .cloned()
            .unwrap_or_else(|| self.label());
        match command {
            PortCommand::Set(line, on) => {
                let m = self.modem_mut(port);
                let j = line_index(*line);
                m.asked[j] = None;
                if done {
                    m.set[j] = Some(*on);
                }
            }
            PortCommand::Send(bytes) if done => self.monitored(MonitorLine {
                received: at,
                from: from.clone(),
                read: LineRead::Sent(escaped(bytes)),
            }),
            PortCommand::Send(_) => {}
        }
        from
    }

    /// Rows logged from this stream, not estimated ones included.
    pub fn rows(&self) -> u64 {
        self.pipeline.counts.rows
    }

    /// Rows logged as not estimated (the estimator was behind, or the reading was refused).
    pub fn not_estimated(&self) -> u64 {
        self.pipeline.counts.not_estimated
    }

    /// Lines that were not samples, all of them.
    pub fn bad_lines(&self) -> u64 {
        self.pipeline.counts.bad_lines
    }

    /// The last few bad lines, oldest first.
    pub fn recent_bad(&self) -> impl Iterator<Item = &BadLine> {
        self.recent_bad.iter()
    }

    /// Why the errors log could not be written, if it could not.
    pub fn errors_log_error(&self) -> Option<&str> {
        self.errors_error.as_deref()
    }

    /// The errors log, once the first bad line opened it.
    pub fn errors_log_path(&self) -> Option<&Path> {
        self.errors.as_ref().map(|e| e.path())
    }

    /// Events waiting to be handled.
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    /// Whether the queue can take more events off the source's channel.
    pub fn wants_more(&self) -> bool {
        self.queue.len() < LOOKAHEAD
    }

    /// Queues an event from the source.
    pub fn push(&mut self, event: SourceEvent) {
        self.queue.push_back(event);
    }

    /// The oldest event waiting.
    pub fn pop(&mut self) -> Option<SourceEvent> {
        self.queue.pop_front()
    }

    /// Whether a sample received at `received` is to be logged unestimated: it waited longer
    /// than [`MAX_LAG`] and newer samples are queued behind it (the rule of the headless
    /// logger).
    pub fn behind(&self, received: OffsetDateTime, now: OffsetDateTime) -> bool {
        now - received > MAX_LAG
            && self
                .queue
                .iter()
                .any(|e| matches!(e, SourceEvent::Sample { .. }))
    }

    fn judge(&mut self, good: bool) {
        if self.judged.len() == JUDGED_LINES {
            self.judged.pop_front();
        }
        self.judged.push_back(good);
    }

    /// Why the stream is not usable, when most of the last [`JUDGED_LINES`] lines were bad
    /// (at least 10 seen): `every line has 3 values; two-6 needs 6`.
    pub fn mostly_bad(&self) -> Option<&str> {
        let bad = self.judged.iter().filter(|g| !**g).count();
        (self.judged.len() >= 10 && 2 * bad > self.judged.len())
            .then_some(self.last_wrong.as_deref())
            .flatten()
    }

    /// Notes what a bad line had wrong (`wrong`, in words) for the header.
    pub fn judge_bad(&mut self, wrong: String) {
        self.judge(false);
        self.last_wrong = Some(wrong);
    }

    /// Counts a sample for the rate.
    pub fn count_sample(&mut self, received: OffsetDateTime) {
        self.judge(true);
        self.recent.push_back(received);
        while self
            .recent
            .front()
            .is_some_and(|&t| received - t > time::Duration::SECOND)
        {
            self.recent.pop_front();
        }
    }

    /// Samples received in the last second of the stream.
    pub fn rate_hz(&self) -> usize {
        self.recent.len()
    }

    /// Records a bad line (`line`: the channel of the gauge that sent it when it is one of
    /// several, and its number): counted, listed, and written to the errors log beside
    /// `csv`.
    pub fn bad_line(
        &mut self,
        csv: Option<&Path>,
        received: OffsetDateTime,
        line: (Option<&str>, u64),
        error: &str,
        bytes: &[u8],
    ) {
        let (from, line_no) = line;
        self.pipeline.counts.bad_lines += 1;
        self.recent_bad.push_back(BadLine {
            line_no,
            error: error.to_string(),
        });
        while self.recent_bad.len() > RECENT_BAD_LINES {
            self.recent_bad.pop_front();
        }
        if self.errors.is_none()
            && let Some(csv) = csv
        {
            match ErrorsLog::create(csv) {
                Ok(log) => self.errors = Some(log),
                Err(e) => self.errors_error = Some(e.to_string()),
            }
        }
        if let Some(log) = &mut self.errors {
            self.errors_error = log
                .write_from(received, from, line_no, error, bytes)
                .err()
                .map(|e| format!("{}: {e}", log.path().display()));
        }
    }

    /// A new session log: the next bad line opens a new errors log beside it.
    pub fn new_session(&mut self) {
        self.errors = None;
        self.errors_error = None;
    }
}
