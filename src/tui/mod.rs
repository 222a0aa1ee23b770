//! The bench terminal app (ratatui on crossterm): the operator types or streams sensing-cable
//! displacements, sees tensions and shape, and every estimate goes to the session log.
//! It may use every layer below (model, estimate, session, stream); nothing below uses it.
//!
//! [`App`] holds the state and handles keys without a terminal (`app/`); each overlay and
//! pane is a component of its own file (`components/`: its state, its key table and what
//! each key does, its drawing); [`draw`] renders the app (`ui.rs`, reading only); [`layout`]
//! places the panes for both. [`App::handle`] returns the [`Effects`] the loop in
//! [`run_loop`] carries out (a source's thread, a calibration's, quitting); the loop is
//! generic over the ratatui backend and fed by one channel of [`Event`]s. This module is the
//! only part of cablescope that touches the terminal.

pub mod alerts;
pub mod app;
pub mod calibration_job;
pub mod clock;
pub mod components;
pub mod effect;
pub mod error;
pub mod event;
pub mod fields;
pub mod keys;
pub mod layout;
pub mod live;
pub mod message;
pub mod mode;
pub mod profiles;
pub mod scale;
pub mod ui;
pub mod view;

pub use app::{App, AppOptions, commands};
pub use clock::{Clock, SteppingClock, SystemClock};
pub use effect::{Effect, Effects};
pub use event::Event;
pub use live::LiveSpec;
pub use profiles::ProfileSource;
pub use ui::draw;

use crate::model::Profile;
use crate::stream::SourceHandle;
use calibration_job::CalibrationJob;
use crossterm::execute;
use crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, SetTitle, disable_raw_mode, enable_raw_mode,
};
use error::AppError;
use ratatui::Terminal;
use ratatui::backend::{Backend, CrosstermBackend};
use std::collections::VecDeque;
use std::io::{IsTerminal, stdout};
use std::path::Path;
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// How often the screen is redrawn without input.
const TICK: Duration = Duration::from_millis(500);

/// The shortest time between two redraws (about 30 a second).
pub const FRAME: Duration = Duration::from_millis(33);

/// How often a running source's channel is looked at when nothing else happens.
const SOURCE_POLL: Duration = Duration::from_millis(10);

/// What the app starts with besides its profile, log folder and source.
#[derive(Debug, Clone, Default)]
pub struct StartOptions {
    /// The tension bars' full scale \[N\] (None: the profile's).
    pub max_tension_n: Option<f64>,
    /// The live feed out (`--emit`).
    pub emit: Option<crate::session::FeedTarget>,
    /// How the port prompt (`s`) opens ports unless told otherwise (`--format`, `--baud`,
    /// `--data-bits`, `--parity`, `--stop-bits`, `--poll`, `--max-skew-ms`).
    pub ports: crate::stream::spec::PortOptions,
}

/// Starts the app on the profile `profile_spec` (a file or a built-in name), logging to
/// `log_dir`, streaming from `live` when given, with `start`'s full scale of the tension bars,
/// feed and port settings. Returns when the operator quits; the terminal is restored on every
/// exit, including a panic.
pub fn run(
    profile_spec: &str,
    log_dir: &Path,
    live: Option<LiveSpec>,
    start: StartOptions,
) -> Result<(), AppError> {
    let (profile, path) = Profile::resolve(profile_spec)?;
    let origin = match path {
        Some(p) => ProfileSource::File(p),
        None => ProfileSource::BuiltIn(profile.name.clone()),
    };
    run_with(profile, origin, log_dir, live, start)
}

/// `cablescope replay LOG` in the app: the log's rows fed back at `speed` times their pace,
/// with `profile_spec` or the profile copy beside the log.
pub fn run_replay<E: std::fmt::Display>(
    log: &Path,
    profile_spec: Option<&str>,
    speed: f64,
    log_dir: &Path,
    adjust: impl FnOnce(&mut Profile) -> Result<(), E>,
) -> Result<(), AppError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(AppError::Option("--speed must be a positive number".into()));
    }
    let mut profile = crate::session::replay_profile(log, profile_spec)?;
    adjust(&mut profile).map_err(|e| AppError::Option(e.to_string()))?;
    let origin = match profile_spec {
        Some(spec) => match Profile::resolve(spec)? {
            (_, Some(p)) => ProfileSource::File(p),
            (p, None) => ProfileSource::BuiltIn(p.name),
        },
        None => {
            let beside = crate::session::profile_beside(log);
            if beside.is_file() {
                ProfileSource::File(beside)
            } else {
                ProfileSource::BuiltIn(profile.name.clone())
            }
        }
    };
    let spec = LiveSpec::Replay {
        log: log.to_path_buf(),
        speed,
    };
    run_with(
        profile,
        origin,
        log_dir,
        Some(spec),
        StartOptions::default(),
    )
}

fn run_with(
    profile: Profile,
    origin: ProfileSource,
    log_dir: &Path,
    live: Option<LiveSpec>,
    start: StartOptions,
) -> Result<(), AppError> {
    let StartOptions {
        max_tension_n,
        emit,
        ports,
    } = start;
    let options = AppOptions {
        log_dir: log_dir.to_path_buf(),
        max_tension_n,
        settings: crate::stream::settings::settings_path(),
        ports,
        ..AppOptions::default()
    };
    let mut app = App::new(profile, origin, options, Box::new(SystemClock::new()))?;
    if !stdout().is_terminal() {
        return Err(AppError::NoTerminal);
    }
    if let Some(target) = &emit {
        app.set_feed(crate::session::Feed::open(target)?);
    }
    let effects = match live {
        Some(spec) => app.start_source(spec),
        None => Effects::none(),
    };

    let mut terminal = TerminalGuard::enter().map_err(AppError::Terminal)?;
    let (tx, rx) = channel();
    event::spawn_terminal_reader(tx.clone());
    event::spawn_ticker(tx, TICK);
    let result = run_loop_with(&mut terminal.terminal, &mut app, &rx, effects);
    drop(terminal);
    result.map(|_| ()).map_err(AppError::Terminal)
}

/// What a run of the loop did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopStats {
    /// Screens drawn.
    pub draws: usize,
    /// Events handled (terminal, ticks and source events).
    pub events: usize,
    /// When the loop stopped handling events (before what was still queued was logged).
    pub stopped: Option<Instant>,
}

/// Draws, then handles events from `events` until the app quits or the channel closes,
/// carrying out the effects of each (a source, a calibration). Every turn takes all that is
/// pending; keys are handled as they come, samples are estimated for at most half a frame
/// before the next look at the keys, and the screen is redrawn at most once per [`FRAME`].
pub fn run_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &Receiver<Event>,
) -> Result<LoopStats, B::Error> {
    run_loop_with(terminal, app, events, Effects::none())
}

/// [`run_loop`], first carrying out `effects`: those of what the app did before the loop
/// (the source `cablescope --demo` starts with, a test's keys).
pub fn run_loop_with<B: Backend>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &Receiver<Event>,
    effects: Effects,
) -> Result<LoopStats, B::Error> {
    let mut stats = LoopStats::default();
    let mut work = Work::default();
    if let Ok(size) = terminal.size() {
        let resized = app.handle(Event::Resize(size.width, size.height));
        work.carry_out(app, resized);
    }
    work.carry_out(app, effects);
    terminal.draw(|f| draw(f, app))?;
    stats.draws += 1;
    let mut last_draw = Instant::now();
    let mut dirty = false;
    while !work.quit {
        let wait = if app.source_pending() > 0 {
            Duration::ZERO
        } else if dirty {
            FRAME.saturating_sub(last_draw.elapsed())
        } else if work.source.is_some() || work.calibration.is_some() {
            SOURCE_POLL
        } else if let Some(due) = app.replay_wait() {
            due.min(TICK)
        } else {
            TICK
        };
        match events.recv_timeout(wait) {
            Ok(event) => {
                let effects = app.handle(event);
                work.carry_out(app, effects);
                stats.events += 1;
                dirty = true;
            }
            Err(RecvTimeoutError::Timeout) => {}
            // Without input the loop still runs a source, a replay or a calibration to its end.
            Err(RecvTimeoutError::Disconnected)
                if work.source.is_some()
                    || work.calibration.is_some()
                    || app.replay_wait().is_some() =>
            {
                std::thread::sleep(wait.min(SOURCE_POLL));
            }
            Err(RecvTimeoutError::Disconnected) => {
                if app.source_pending() == 0 {
                    break;
                }
            }
        }
        // Take what queued up meanwhile (fast typing, a paste, a burst of samples).
        while !work.quit {
            match events.try_recv() {
                Ok(e) => {
                    let effects = app.handle(e);
                    work.carry_out(app, effects);
                    stats.events += 1;
                    dirty = true;
                }
                Err(_) => break,
            }
        }
        if let Some(handle) = &work.source {
            if let Some(states) = handle.ports()
                && app.live().is_some_and(|l| l.ports() != states.as_slice())
            {
                app.set_ports(states);
                dirty = true;
            }
            while app.source_wants_more() {
                match handle.events().try_recv() {
                    Ok(e) => {
                        // A source's event asks for nothing.
                        let _ = app.handle(Event::Source(e));
                        stats.events += 1;
                    }
                    Err(_) => break,
                }
            }
        }
        if let Some(job) = &work.calibration {
            while let Ok((id, report)) = job.reports().try_recv() {
                app.calibration_report(id, report);
                dirty = true;
            }
            if app.calibrating().is_none() {
                // Done or cancelled (a cancelled thread stops at its next step).
                work.calibration = None;
            }
        }
        if work.quit {
            break;
        }
        if app.source_pending() > 0 {
            app.process_source(Some(Instant::now() + FRAME / 2));
            dirty = true;
        }
        if dirty && last_draw.elapsed() >= FRAME {
            terminal.draw(|f| draw(f, app))?;
            stats.draws += 1;
            last_draw = Instant::now();
            dirty = false;
        }
    }
    stats.stopped = Some(Instant::now());
    // Nothing received is dropped: what is still queued is logged, marked not estimated.
    if let Some(handle) = work.source.take() {
        hand_over(handle, app);
    }
    app.finish_source("the app was quit before it was estimated");
    Ok(stats)
}

/// What the loop runs for the app: the source's thread, the calibration's, and whether the
/// app has quit.
#[derive(Default)]
struct Work {
    source: Option<SourceHandle>,
    calibration: Option<CalibrationJob>,
    quit: bool,
}

impl Work {
    /// Carries out `effects` in order (and what carrying them out asks for in turn).
    fn carry_out(&mut self, app: &mut App, effects: Effects) {
        let mut queue: VecDeque<Effect> = effects.into_iter().collect();
        while let Some(effect) = queue.pop_front() {
            match effect {
                Effect::StartSource(spec) => {
                    // The old source (if any) stops when dropped.
                    self.source = None;
                    match spec.spawn(app.profile()) {
                        Ok(handle) => self.source = Some(handle),
                        Err(e) => queue.extend(app.handle(Event::SourceFailed(e.to_string()))),
                    }
                }
                Effect::StopSource => {
                    // What the source still had is handed over, then estimated and logged.
                    if let Some(handle) = self.source.take() {
                        hand_over(handle, app);
                    }
                    app.stop_source();
                }
                Effect::PortCommand { port, command } => {
                    let refused = match &self.source {
                        Some(handle) => handle.command(port, command).err().map(|e| e.to_string()),
                        None => Some("no stream runs: nothing sent to a port".to_string()),
                    };
                    if let Some(why) = refused {
                        queue.extend(app.handle(Event::CommandRefused(why)));
                    }
                }
                Effect::RunCalibration(request) => match request.spawn() {
                    Ok(job) => self.calibration = Some(job),
                    Err(e) => app.calibration_failed(&e.to_string()),
                },
                Effect::Quit => self.quit = true,
            }
        }
    }
}

/// Stops the source and hands the app what it had sent and the app has not taken yet.
fn hand_over(handle: SourceHandle, app: &mut App) {
    handle.stop();
    while app.source_wants_more() {
        match handle.events().try_recv() {
            // A source's event asks for nothing.
            Ok(e) => {
                let _ = app.handle(Event::Source(e));
            }
            Err(_) => break,
        }
    }
}

/// The terminal in raw mode on the alternate screen; restored when dropped and on a panic.
struct TerminalGuard {
    terminal: Terminal<CrosstermBackend<std::io::Stdout>>,
}

impl TerminalGuard {
    fn enter() -> std::io::Result<TerminalGuard> {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore_terminal();
            previous(info);
        }));
        enable_raw_mode()?;
        let entered = execute!(stdout(), EnterAlternateScreen, SetTitle("cablescope"))
            .and_then(|()| Terminal::new(CrosstermBackend::new(stdout())));
        match entered {
            Ok(mut terminal) => {
                terminal.hide_cursor()?;
                terminal.clear()?;
                Ok(TerminalGuard { terminal })
            }
            Err(e) => {
                restore_terminal();
                Err(e)
            }
        }
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        let _ = self.terminal.show_cursor();
        restore_terminal();
    }
}

/// Leaves raw mode and the alternate screen; safe to call more than once.
fn restore_terminal() {
    let _ = disable_raw_mode();
    let _ = execute!(stdout(), LeaveAlternateScreen, crossterm::cursor::Show);
}
