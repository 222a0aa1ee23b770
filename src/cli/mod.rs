//! The command line: one file per subcommand, each returning a one-line error for the user
//! (main turns it into exit status 2), and the text/JSON printing in `report`. Uses every
//! layer below (model, estimate, session, stream); nothing below knows the command line.

pub mod app;
pub mod args;
pub mod batch_file;
pub mod batch_many;
pub mod calibrate;
pub mod device_args;
pub mod errors;
pub mod estimate;
pub mod fake_device;
pub mod fit_args;
pub mod globals;
pub mod plot;
pub mod replay;
pub mod report;
pub mod run;
pub mod simulate;
pub mod stream;

pub use run::{catch_print_failures, exit_code, run_args};

use crate::estimate::SlackChoice;
use crate::model::Profile;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The largest magnitude of a number in a list (`--tensions`, `--displacements`): far past
/// any robot's, and short enough to say in a message.
pub const MAX_LIST_VALUE: f64 = 1e9;

/// Parses `5,0,0` (commas, optional spaces) into numbers, naming the bad field. A finite
/// number beyond [`MAX_LIST_VALUE`] is refused here (infinity and NaN are the caller's).
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, f)| {
            let f = f.trim();
            let shown: String = f.chars().take(40).collect();
            if f.is_empty() {
                return Err(format!("{what} {} is empty", i + 1));
            }
            let x = f
                .parse::<f64>()
                .map_err(|_| format!("{what} {}: '{shown}' is not a number", i + 1))?;
            if x.is_finite() && x.abs() > MAX_LIST_VALUE {
                return Err(format!(
                    "{what} {}: '{shown}' is out of range (|value| up to {MAX_LIST_VALUE:e})",
                    i + 1
                ));
            }
            Ok(x)
        })
        .collect()
}

/// The profile named by `spec` (a file or a built-in name).
pub fn profile(spec: &str) -> Result<Profile, String> {
    Profile::resolve(spec)
        .map(|(p, _)| p)
        .map_err(|e| e.to_string())
}

/// `--slack 2` or `--slack 3,4` (1-based cable numbers) into a choice.
pub fn parse_slack(text: Option<&str>) -> Result<SlackChoice, String> {
    let Some(text) = text else {
        return Ok(SlackChoice::Auto);
    };
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(SlackChoice::Auto);
    }
    text.split([',', ';'])
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(format!("slack cable '{}' is not a cable number", f.trim())),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(SlackChoice::Fixed)
}

/// The signals that end a command cleanly: Ctrl-C, `kill`, and the terminal going away.
const STOP_SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
];

/// A flag set by SIGINT, SIGTERM and SIGHUP (a stream finishes its log and exits 0).
pub fn stop_on_signals() -> Result<Arc<AtomicBool>, String> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in STOP_SIGNALS {
        signal_hook::flag::register(sig, stop.clone())
            .map_err(|e| format!("cannot handle signal {sig}: {e}"))?;
    }
    Ok(stop)
}

/// On SIGINT, SIGTERM or SIGHUP: removes every temporary output file and ends the process as
/// the signal would (a batch, a replay, a calibration or a plot leaves the earlier output as
/// it was). A thread waits for the signals.
pub fn clean_up_on_signals() -> Result<(), String> {
    static INSTALLED: std::sync::Mutex<bool> = std::sync::Mutex::new(false);
    let mut installed = INSTALLED.lock().unwrap_or_else(|e| e.into_inner());
    if *installed {
        return Ok(());
    }
    *installed = true;
    let mut signals = signal_hook::iterator::Signals::new(STOP_SIGNALS)
        .map_err(|e| format!("cannot handle signals: {e}"))?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let _held = crate::session::output::remove_temporary_files();
                let _ = signal_hook::low_level::emulate_default_handler(sig);
                std::process::exit(128 + sig);
            }
        })
        .map(|_| ())
        .map_err(|e| format!("cannot handle signals: {e}"))
}
