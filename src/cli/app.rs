//! `cablescope` with no subcommand, and `replay` without `--headless`: the bench app, started
//! on a live source when one is asked for.

use super::args::Cli;
use crate::tui::LiveSpec;
use std::path::Path;

/// The bench app with the global options' profile, log folder and source.
pub fn run(cli: &Cli) -> Result<(), String> {
    let live = match (cli.demo, &cli.port) {
        (true, _) if !(cli.rate.is_finite() && cli.rate > 0.0) => {
            return Err("--rate must be a positive number of readings a second".into());
        }
        (true, _) => Some(LiveSpec::Demo { rate_hz: cli.rate }),
        (false, Some(path)) => Some(LiveSpec::Serial {
            path: path.clone(),
            baud: cli.baud,
        }),
        (false, None) => None,
    };
    crate::tui::run(&cli.profile, &cli.log_dir, live)
}

/// A recorded session log replayed into the app at `speed`.
pub fn replay(log: &Path, profile: Option<&str>, speed: f64, log_dir: &Path) -> Result<(), String> {
    crate::tui::run_replay(log, profile, speed, log_dir)
}
