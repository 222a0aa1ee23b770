//! The live source on the app: starting one, taking its events, estimating and logging each
//! sample (on disk before the screen shows it), link changes, bad lines and taring.

use super::super::components::send::{SendAction, SendPrompt};
use super::super::components::tare;
use super::super::effect::{Effect, Effects};
use super::super::live::{Link, Live, LiveSpec};
use super::super::message::Level;
use super::super::mode::Mode;
use super::App;
use super::Shown;
use crate::estimate::{Estimate, EstimatorOptions};
use crate::session::{LogRow, TareKind};
use crate::stream::SourceEvent;
use crate::stream::control::PortCommand;
use crate::stream::ports::{Link as PortLink, PortState};
use crate::stream::protocol::LineError;
use crate::stream::settings::{Remember, load};
use crate::tui::message::count;
use std::time::Instant;
use time::OffsetDateTime;

impl App {
    /// The live stream shown, if any.
    pub fn live(&self) -> Option<&Live> {
        self.live.as_ref()
    }

    /// Since when the streamed estimate on screen is stale: the device went away after its
    /// reading and has not come back (None: live, or not from the stream).
    pub fn stale_since(&self) -> Option<OffsetDateTime> {
        self.last
            .as_ref()
            .filter(|s| s.streamed)
            .and(self.live.as_ref())
            .and_then(Live::disconnected_since)
    }

    /// Streams from `spec` from now on; what the previous source had queued is logged first.
    /// Keys then go to the commands, not the fields. A source with a thread is started by
    /// the main loop: the [`Effect::StartSource`] returned (a replay is fed by the app).
    pub fn start_source(&mut self, spec: LiveSpec) -> Effects {
        self.process_source(None);
        match Live::new(
            spec.clone(),
            &self.profile,
            self.clock.now_utc(),
            EstimatorOptions::with_readings(self.noise_mm, self.model_error_mm),
        ) {
            Ok(mut live) => {
                live.pipeline.set_slack(self.slack.clone());
                live.remember = Remember::to(self.options.settings.clone());
                let unreadable = std::mem::take(&mut live.unreadable);
                let threaded = spec.threaded();
                match live.replay() {
                    Some(r) => {
                        let n = r.len();
                        self.say(
                            Level::Info,
                            format!("replaying {} ({})", live.label(), count(n, "row")),
                        );
                        live.set_link(Link::Connected);
                    }
                    None => self.say(Level::Info, format!("streaming from {}", live.label())),
                }
                for (line, why) in unreadable {
                    self.say(
                        Level::Warning,
                        format!("{}: line {line} not replayed: {why}", live.label()),
                    );
                }
                self.live = Some(live);
                self.alerts.reset_rate();
                if let Some(i) = self.focus.take() {
                    self.leave_field(i);
                }
                if threaded {
                    return Effects::one(Effect::StartSource(spec));
                }
            }
            Err(e) => {
                // A replay that cannot start (a recording of another robot after `p`) leaves
                // no stream of the old profile running.
                if !spec.threaded() {
                    self.live = None;
                }
                self.say(Level::Error, e)
            }
        }
        Effects::none()
    }

    /// `space`: pauses the panes on the estimate they show (rows go on being logged), or
    /// resumes them on the newest.
    pub(super) fn toggle_pause(&mut self) {
        let Some(live) = &self.live else {
            self.say(Level::Info, "nothing to pause: no stream runs");
            return;
        };
        // A replay pauses its feeding; panes held on an old row (`r`) are resumed first.
        if live.replay().is_some() && !self.paused {
            self.toggle_replay_pause();
            return;
        }
        let label = live.label();
        self.paused = !self.paused;
        if self.paused {
            self.say(
                Level::Info,
                format!("paused: {label} goes on being logged; space resumes"),
            );
        } else {
            if let Some(shown) = self.held.take() {
                self.last = Some(shown);
            }
            self.history_inspect = Default::default();
            self.say(Level::Info, format!("resumed: showing {label}"));
        }
    }

    /// `x`: asks the main loop to stop the stream ([`Effect::StopSource`]: it hands over what
    /// the source still had and calls [`App::stop_source`]).
    pub(super) fn request_stop(&mut self) -> Effects {
        if self.live.is_some() {
            Effects::one(Effect::StopSource)
        } else {
            self.say(Level::Info, "no stream to stop");
            Effects::none()
        }
    }

    /// Ends the stream: what it queued is estimated and logged; keyboard entry goes on in the
    /// same log. The keys stay where they were (after `x`, the commands: a `q` next quits, it
    /// is never typed into a reading), and the message says how to type readings.
    pub fn stop_source(&mut self) {
        self.process_source(None);
        let Some(live) = self.live.take() else {
            return;
        };
        if let Some(shown) = self.held.take() {
            self.last = Some(shown);
        }
        self.paused = false;
        if let Some(note) = self.pending_note.take() {
            self.say(
                Level::Warning,
                format!(
                    "the stream stopped before note '{note}' found a row; it is in the note field"
                ),
            );
            self.restore_note(note);
            self.move_focus(self.last_focus);
        } else {
            self.say(
                Level::Info,
                format!(
                    "{} stopped after {}; keyboard entry (Tab or i to type readings)",
                    live.label(),
                    count(live.rows() as usize, "row")
                ),
            );
        }
    }

    /// `S`: the send prompt for the stream's ports, at the port and text last sent (the demo
    /// and a replay have none: said in one line).
    pub(super) fn open_send(&mut self) {
        let ports = self
            .live
            .as_ref()
            .map(Live::command_ports)
            .unwrap_or_default();
        if ports.is_empty() {
            let why = match &self.live {
                None => "no port to send to: stream from one first (s, or --port)",
                Some(_) => "this stream has no port to send to (only a serial port takes commands)",
            };
            return self.say(Level::Info, why);
        }
        let (port, text) = &self.send_to;
        self.mode = Mode::Send(SendPrompt::new(ports, *port, text));
    }

    /// What a key of the send prompt asks for: bytes for a port, or one of its lines
    /// toggled, handed to the main loop ([`Effect::PortCommand`]).
    pub(super) fn send_key(
        &mut self,
        mut prompt: SendPrompt,
        key: crossterm::event::KeyEvent,
    ) -> Effects {
        let (port, command) = match prompt.key(key) {
            SendAction::Stay => {
                self.mode = Mode::Send(prompt);
                return Effects::none();
            }
            SendAction::Cancel => {
                self.say(Level::Info, "nothing sent");
                return Effects::none();
            }
            SendAction::CloseThen(key) => return self.closed_then(key),
            SendAction::Send { port, bytes } => {
                self.send_to = (port, prompt.text.clone());
                (port, PortCommand::Send(bytes))
            }
            SendAction::Toggle { port, line } => {
                self.send_to.0 = port;
                let Some(live) = &mut self.live else {
                    self.say(Level::Warning, "no stream runs: no port to set");
                    return Effects::none();
                };
                let on = live.toggle_line(port, line);
                self.mode = Mode::Send(prompt);
                (port, PortCommand::Set(line, on))
            }
        };
        Effects::one(Effect::PortCommand { port, command })
    }

    /// Reads the settings file (its ports offered by `s`): a broken one is one line in the
    /// message log, and is then neither used nor written.
    pub(super) fn load_settings(&mut self) {
        let Some(path) = &self.options.settings else {
            return;
        };
        match load(path) {
            Ok(settings) => self.remembered = settings,
            Err(e) => {
                self.options.settings = None;
                self.say(Level::Warning, e.to_string());
            }
        }
    }

    /// What each gauge's port is doing now (the source's [`crate::stream::SourceHandle::ports`]):
    /// a port going out, and one coming back, is a message (the rows made without it are
    /// logged not estimated, with the reason).
    pub fn set_ports(&mut self, states: Vec<PortState>) {
        let Some(live) = &mut self.live else {
            return;
        };
        for (was_out, state) in live.set_ports(states) {
            match &state.link {
                PortLink::Out {
                    reconnected: false, ..
                } => self.say(
                    Level::Warning,
                    format!(
                        "{} ({}): its rows are logged not estimated until it reads again",
                        state.describe(),
                        state.path
                    ),
                ),
                PortLink::Silent { .. } => self.say(
                    Level::Warning,
                    format!(
                        "{} ({}): nothing received; the samples wait for its next reading",
                        state.describe(),
                        state.path
                    ),
                ),
                PortLink::Live if was_out => self.say(
                    Level::Info,
                    format!("{} ({}) reads again", state.describe(), state.path),
                ),
                _ => {}
            }
        }
    }

    /// Source events waiting to be estimated and logged (a replay's row due now counts).
    pub fn source_pending(&self) -> usize {
        let due = self.replay_wait().is_some_and(|w| w.is_zero());
        self.live.as_ref().map_or(0, Live::pending) + usize::from(due)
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
        if until.is_some() {
            n += self.feed_replay(until);
        }
        self.solve_filtered_shape();
        n
    }

    /// The shape of the filtered estimate on screen: the equilibrium at its filtered tensions,
    /// solved from the sample's own (once per estimate shown, not per sample). Left without
    /// one when it does not solve: the pane then draws the sample's own shape.
    fn solve_filtered_shape(&mut self) {
        let Some(shown) = self.last.as_mut() else {
            return;
        };
        let (Some(f), None) = (&shown.filtered, &shown.filtered_shape) else {
            return;
        };
        let robot = self.estimator.robot();
        shown.filtered_shape = crate::model::solve_equilibrium(
            robot,
            &f.tensions_n,
            shown.estimate.equilibrium.as_ref(),
            &self.estimator.options().solver,
        )
        .ok();
    }

    /// Logs what is still queued as not estimated because of `reason` (quitting): nothing
    /// received is dropped silently.
    pub fn finish_source(&mut self, reason: &str) {
        while let Some(event) = self.live.as_mut().and_then(Live::pop) {
            self.source_event(event, Some(reason));
        }
    }

    /// `f`: the filter over time on (with the profile's `[filter]` setting) or off, for the
    /// following samples of the stream.
    pub(super) fn toggle_filter(&mut self) {
        let Some(live) = &mut self.live else {
            return self.say(
                Level::Warning,
                "the filter works over a stream: start cablescope with --demo or --port, or press s",
            );
        };
        if live.pipeline.filter().is_some() {
            live.pipeline.set_filter(None);
            return self.say(
                Level::Info,
                "filter off: the tensions shown are each sample's own",
            );
        }
        match crate::estimate::TensionFilter::settings_of(&self.profile) {
            Some(settings) => {
                live.pipeline.set_filter(Some(settings));
                self.say(
                    Level::Info,
                    format!(
                        "filter on (a = {} N/s^2): the tensions shown are filtered, logged as Tf1.. beside each sample's own",
                        settings.accel_n_per_s2
                    ),
                );
            }
            None => self.say(
                Level::Warning,
                format!(
                    "the profile {} has no [filter]: add accel_n_per_s2 = A under [filter] (how fast a tension's rate may change, N/s^2) and load it again",
                    self.profile.name
                ),
            ),
        }
    }

    /// `z` or `Z`: the next reading becomes the zero, after a question when the newest
    /// streamed estimate has a cable clearly pulling (`tare::far_from_rest`).
    pub(super) fn request_tare(&mut self, kind: TareKind) {
        let newest = self.held.as_ref().or(self.last.as_ref());
        let far = newest
            .filter(|s| s.streamed && self.live.is_some())
            .and_then(|s| tare::far_from_rest(&s.estimate));
        match far {
            Some(why) => {
                self.say(Level::Warning, tare::question(kind, &why));
                self.mode = Mode::ConfirmTare(kind, why);
            }
            None => self.take_tare(kind),
        }
    }

    /// The next reading becomes the zero (a stream runs), said.
    pub(super) fn take_tare(&mut self, kind: TareKind) {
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

    /// A streamed row made by the pipeline: the note waiting for it added, logged (on disk
    /// before the screen shows it), its estimate shown (or held while paused) and kept.
    pub(super) fn take_streamed_row(&mut self, mut row: LogRow, received: OffsetDateTime) {
        let Some(live) = &self.live else {
            return;
        };
        let marked = self.pending_note.take();
        if let Some(note) = &marked {
            row.meta.note = match row.meta.note.as_str() {
                "" => note.clone(),
                tare => format!("{tare}; {note}"),
            };
        }
        let estimate = live.pipeline.estimate_of_last_row().cloned();
        // The row the tare was taken on ends its note with the tare's (a replayed row's
        // recorded note comes first).
        let tared = live
            .pipeline
            .tare()
            .map(|t| t.note())
            .filter(|n| marked.is_none() && row.meta.note.ends_with(n.as_str()));
        let logged = self.write_row(&row, received);
        self.emit(&row, estimate.as_ref());
        if let Err(e) = &logged {
            self.say(Level::Error, format!("NOT LOGGED: {e}"));
        } else if let Some(note) = &marked {
            let n = self.log_rows();
            self.say(Level::Info, format!("note '{note}' logged on row {n}"));
        } else if let Some(note) = tared {
            self.say(Level::Info, format!("{note} (in the log)"));
        }
        if let Some(estimate) = estimate {
            self.show_streamed(estimate, received, logged.is_ok(), &row);
        }
        self.keep_row(row);
    }

    /// Puts a streamed estimate on screen (or holds it while the panes are paused).
    pub(super) fn show_streamed(
        &mut self,
        estimate: Estimate,
        at: OffsetDateTime,
        logged: bool,
        row: &LogRow,
    ) {
        let shown = if self.paused {
            &mut self.held
        } else {
            &mut self.last
        };
        *shown = Some(Shown {
            solve: estimate.elapsed,
            estimate,
            at,
            logged,
            streamed: true,
            applied_n: row.meta.applied_n.clone(),
            old_row: None,
            filtered: row.filtered.clone(),
            filtered_shape: None,
        });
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
                let remembered = if live.remember.waiting() {
                    let spec = live.spec().clone();
                    live.remember.sample(&sample, || spec.source_spec())
                } else {
                    Ok(None)
                };
                live.monitor_sample(received, &sample);
                live.count_sample(received);
                let rate = live.rate_hz();
                let behind = live.behind(received, self.clock.now_utc());
                let skip = skip.or(behind.then_some("the estimator was behind the stream"));
                let row = live
                    .pipeline
                    .row(received, &sample, applied_n.as_deref(), skip);
                let changes = self.alerts.on_rate(rate);
                self.log_alerts(changes);
                self.take_streamed_row(row, received);
                match remembered {
                    Ok(Some(settings)) => self.remembered = Some(settings),
                    Ok(None) => {}
                    Err(e) => self.say(Level::Warning, e.to_string()),
                }
            }
            SourceEvent::BadLine {
                received,
                line_no,
                bytes,
                error,
                channel,
            } => {
                let csv = self.open_log(received).ok().map(|l| l.path().to_path_buf());
                let wrong = match &error {
                    LineError::FieldCount { expected, got, .. } => format!(
                        "lines have {got} values; {} needs {expected}",
                        self.profile.name
                    ),
                    other => format!("bad lines: {other}"),
                };
                if let Some(live) = &mut self.live {
                    let device = matches!(error, LineError::Device(_));
                    let from = channel.map(|c| c.name());
                    live.monitor_bad(
                        received,
                        from.as_deref(),
                        &error.to_string(),
                        &bytes,
                        device,
                    );
                    live.judge_bad(wrong);
                    let line = (from.as_deref(), line_no);
                    live.bad_line(csv.as_deref(), received, line, &error.to_string(), &bytes);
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
                live.disconnect(why.clone(), self.clock.now_utc());
                self.say(Level::Warning, why);
            }
            SourceEvent::Command {
                at,
                port,
                command,
                outcome,
            } => {
                let from = live.command_outcome(at, port, &command, outcome.is_ok());
                match outcome {
                    Ok(()) => self.say(Level::Info, format!("{from}: {}", command.describe())),
                    Err(e) => self.say(Level::Warning, e.to_string()),
                }
            }
            SourceEvent::Ended => {
                live.set_link(Link::Ended);
                let label = live.label();
                self.say(Level::Info, format!("{label}: the source has ended"));
            }
        }
    }
}
