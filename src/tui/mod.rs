//! The bench terminal app (ratatui on crossterm): the operator types sensing-cable
//! displacements, gets tensions and shape, and every estimate goes to the session log.
//!
//! [`App`] holds the state and handles keys without a terminal; [`draw`] renders it; the
//! loop in [`run_loop`] is generic over the ratatui backend and fed by one channel of
//! [`Event`]s. This module is the only part of cablescope that touches the terminal.

pub mod app;
pub mod clock;
pub mod event;
pub mod export;
pub mod fields;
pub mod keys;
pub mod picker;
pub mod scale;
pub mod ui;

pub use app::{App, AppOptions, ProfileSource};
pub use clock::{Clock, SteppingClock, SystemClock};
pub use event::Event;
pub use ui::draw;

use crate::model::Profile;
use crossterm::execute;
use crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, SetTitle, disable_raw_mode, enable_raw_mode,
};
use ratatui::Terminal;
use ratatui::backend::{Backend, CrosstermBackend};
use std::io::{IsTerminal, stdout};
use std::path::Path;
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

/// How often the screen is redrawn without input.
const TICK: Duration = Duration::from_millis(500);

/// Starts the app on the profile `profile_spec` (a file or a built-in name), logging to
/// `log_dir`. Returns when the operator quits; the terminal is restored on every exit,
/// including a panic.
pub fn run(profile_spec: &str, log_dir: &Path) -> Result<(), String> {
    let (profile, path) = Profile::resolve(profile_spec).map_err(|e| e.to_string())?;
    let origin = match path {
        Some(p) => ProfileSource::File(p),
        None => ProfileSource::BuiltIn(profile.name.clone()),
    };
    let options = AppOptions {
        log_dir: log_dir.to_path_buf(),
        ..AppOptions::default()
    };
    let mut app = App::new(profile, origin, options, Box::new(SystemClock::new()))
        .map_err(|e| e.to_string())?;
    if !stdout().is_terminal() {
        return Err("the bench app needs a terminal (use a subcommand for batch work)".into());
    }

    let mut terminal = TerminalGuard::enter().map_err(|e| format!("terminal: {e}"))?;
    let (tx, rx) = channel();
    event::spawn_terminal_reader(tx.clone());
    event::spawn_ticker(tx, TICK);
    let result = run_loop(&mut terminal.terminal, &mut app, &rx);
    drop(terminal);
    result.map_err(|e| format!("terminal: {e}"))
}

/// Draws, then handles events from `events` until the app quits or the channel closes.
pub fn run_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &Receiver<Event>,
) -> Result<(), B::Error> {
    if let Ok(size) = terminal.size() {
        app.handle(Event::Resize(size.width, size.height));
    }
    terminal.draw(|f| draw(f, app))?;
    while !app.should_quit() {
        let Ok(event) = events.recv() else {
            break;
        };
        app.handle(event);
        // Drain what queued up meanwhile (fast typing, a paste) before drawing once.
        while !app.should_quit() {
            match events.try_recv() {
                Ok(e) => app.handle(e),
                Err(_) => break,
            }
        }
        if app.should_quit() {
            break;
        }
        terminal.draw(|f| draw(f, app))?;
    }
    Ok(())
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
