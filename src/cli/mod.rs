//! The command line: one file per subcommand, each returning a one-line error for the user
//! (main turns it into exit status 2), and the text/JSON printing in `report`. Uses every
//! layer below (model, estimate, session, stream); nothing below knows the command line.

pub mod app;
pub mod args;
pub mod calibrate;
pub mod estimate;
pub mod fake_device;
pub mod fit_args;
pub mod globals;
pub mod plot;
pub mod replay;
pub mod report;
pub mod simulate;
pub mod stream;

use crate::estimate::SlackChoice;
use crate::model::Profile;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Parses `5,0,0` (commas, optional spaces) into numbers, naming the bad field.
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, f)| {
            let f = f.trim();
            if f.is_empty() {
                return Err(format!("{what} {} is empty", i + 1));
            }
            f.parse::<f64>()
                .map_err(|_| format!("{what} {}: '{f}' is not a number", i + 1))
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

/// A flag set by SIGINT and SIGTERM.
pub fn stop_on_signals() -> Result<Arc<AtomicBool>, String> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())
            .map_err(|e| format!("cannot handle signal {sig}: {e}"))?;
    }
    Ok(stop)
}
