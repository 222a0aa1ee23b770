//! The global options of the command line (accepted before or after the subcommand) and the
//! checked parsers of numbers the subcommands share.

use crate::stream::spec::{BAUD_RANGE, RATE_RANGE_HZ};
use clap::Args;
use std::path::PathBuf;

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
    /// Rate of the demo or of `fake-device` (Hz) (0.01 to 10000) [default: 50].
    #[arg(long, global = true, allow_hyphen_values = true, value_parser = parse_rate)]
    pub rate: Option<f64>,
    /// Stream from this serial port (a device path, or a link to one): in the app, or with
    /// `stream`. Given once per channel as `CH=PATH[,format=F][,baud=N]` (d1=/dev/ttyUSB0),
    /// a gauge per channel (stream only).
    #[arg(long, global = true)]
    pub port: Vec<String>,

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
        for &name in names {
            let given = match name {
                "--profile" => self.profile.is_some(),
                "--log-dir" => self.log_dir.is_some(),
                "--demo" => self.demo,
                "--rate" => self.rate.is_some(),
                "--port" => !self.port.is_empty(),
                "--baud" => self.baud.is_some(),
                other => {
                    debug_assert!(false, "refuse: no global option {other}");
                    false
                }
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
