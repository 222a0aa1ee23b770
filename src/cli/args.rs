//! The command line's grammar: global options and the subcommands (clap derive).
//!
//! The global options (`--profile`, `--log-dir`, `--demo`, `--rate`, `--port`, `--baud`) may
//! stand before or after the subcommand; a subcommand for which one has no meaning refuses
//! it ([`Globals::refuse`]), it is never ignored. Numbers are checked here (rates and bauds
//! within [`crate::stream::spec`]'s bounds) and may be negative where that is meaningful.

use crate::stream::spec::{BAUD_RANGE, RATE_RANGE_HZ};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "cablescope",
    version,
    about = "Shape and tension estimation for cable-driven continuum robots"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub globals: Globals,
}

/// Options of the app and of several subcommands, accepted before or after the subcommand.
#[derive(Debug, Clone, Default, Args)]
pub struct Globals {
    /// A profile file, or a built-in name (single-3, single-4, two-6). Default: single-3, or
    /// for a file given to re-process, the profile copy beside it.
    #[arg(long, global = true)]
    pub profile: Option<String>,
    /// Where session logs are written (the app, `stream`) [default: logs].
    #[arg(long, global = true)]
    pub log_dir: Option<PathBuf>,
    /// Stream the built-in demo (model displacements of a slow tension sweep around all
    /// sectors, 0.02 mm noise): in the app, or with `stream`.
    #[arg(long, global = true)]
    pub demo: bool,
    /// Rate of the demo or of `fake-device` [Hz] (0.01 to 10000) [default: 50].
    #[arg(long, global = true, allow_hyphen_values = true, value_parser = parse_rate)]
    pub rate: Option<f64>,
    /// Stream from this serial port (a device path, or a link to one): in the app, or with
    /// `stream`.
    #[arg(long, global = true)]
    pub port: Option<String>,
    /// Baud rate of `--port` (50 to 4000000) [default: 115200].
    #[arg(long, global = true, allow_hyphen_values = true, value_parser = parse_baud)]
    pub baud: Option<u32>,
}

impl Globals {
    /// The profile to use: `--profile`, or the default built-in.
    pub fn profile_or_default(&self) -> &str {
        self.profile.as_deref().unwrap_or("single-3")
    }

    /// The log folder: `--log-dir`, or `logs`.
    pub fn log_dir_or_default(&self) -> PathBuf {
        self.log_dir
            .clone()
            .unwrap_or_else(|| PathBuf::from("logs"))
    }

    /// Refuses the global options `names` (e.g. `["--log-dir"]`) when given: they have no
    /// meaning for `what`.
    pub fn refuse(&self, names: &[&str], what: &str) -> Result<(), String> {
        for name in names {
            let given = match *name {
                "--profile" => self.profile.is_some(),
                "--log-dir" => self.log_dir.is_some(),
                "--demo" => self.demo,
                "--rate" => self.rate.is_some(),
                "--port" => self.port.is_some(),
                "--baud" => self.baud.is_some(),
                _ => false,
            };
            if given {
                return Err(format!("{name} has no meaning for {what}"));
            }
        }
        Ok(())
    }
}

/// `--rate`: a finite number of Hz within [`RATE_RANGE_HZ`].
pub fn parse_rate(text: &str) -> Result<f64, String> {
    let (lo, hi) = RATE_RANGE_HZ;
    match text.trim().parse::<f64>() {
        Ok(r) if r.is_finite() && (lo..=hi).contains(&r) => Ok(r),
        _ => Err(format!("must be a number of Hz from {lo} to {hi}")),
    }
}

/// `--baud`: a whole number within [`BAUD_RANGE`].
pub fn parse_baud(text: &str) -> Result<u32, String> {
    let (lo, hi) = BAUD_RANGE;
    match text.trim().parse::<u32>() {
        Ok(b) if (lo..=hi).contains(&b) => Ok(b),
        _ => Err(format!("must be a whole number from {lo} to {hi}")),
    }
}

/// A positive, finite number (seconds, a speed factor).
pub fn parse_positive(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err("must be a positive number".to_string()),
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Solve the static model for given tensions: displacements, tip and disk angles.
    Simulate {
        /// Actuating cable tensions in N, comma-separated (one per actuating cable).
        #[arg(long, allow_hyphen_values = true)]
        tensions: String,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Estimate tensions and shape from measured sensing-cable displacements: one reading,
    /// or a CSV file of them.
    Estimate {
        /// Measured sensing displacements in mm, comma-separated (one per sensing cable).
        #[arg(long, allow_hyphen_values = true)]
        displacements: Option<String>,
        /// Slack cables, 1-based, one per segment (e.g. 2, or 3,4); automatic when omitted.
        #[arg(long)]
        slack: Option<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// A CSV file with columns d1..dN (mm) to estimate row by row (its robot: --profile,
        /// or the profile copy beside it).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Where the batch writes its results (CSV, with the profile copy beside it).
        #[arg(long)]
        output: Option<PathBuf>,
        /// Replace an existing --output file.
        #[arg(long)]
        force: bool,
    },
    /// Estimate and log a live stream (a serial port, or the demo) with no UI.
    Stream(super::stream::StreamArgs),
    /// Create a pseudo-terminal that streams the demo readings as a device would.
    FakeDevice(super::fake_device::FakeDeviceArgs),
    /// Feed a recorded session log back through the estimator.
    Replay(super::replay::ReplayArgs),
}
