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
    /// What the port's device sends: csv (the line protocol, default), mitutoyo
    /// (01A+0000.123), sylvac (+12.345), plotter (label:value pairs).
    #[arg(long, global = true)]
    pub format: Option<String>,
    /// With a gauge per channel: the largest spread (ms) of the readings of one sample; a
    /// sample spread wider is refused, never mixed [default: 100].
    #[arg(long, global = true, allow_hyphen_values = true)]
    pub max_skew_ms: Option<f64>,
    /// Baud rate of `--port` (50 to 4000000) [default: 115200].
    #[arg(long, global = true, allow_hyphen_values = true, value_parser = parse_baud)]
    pub baud: Option<u32>,
}

impl Globals {
    /// `--format` (csv when not given), refused naming the known ones.
    pub fn device_format(&self) -> Result<crate::stream::formats::DeviceFormat, String> {
        self.format.as_deref().map_or(
            Ok(Default::default()),
            crate::stream::formats::DeviceFormat::parse,
        )
    }

    /// `--max-skew-ms` (100 when not given), refused outside its range.
    pub fn max_skew(&self) -> Result<std::time::Duration, String> {
        use crate::stream::gauges::{DEFAULT_MAX_SKEW_MS, MAX_SKEW_RANGE_MS};
        let ms = self.max_skew_ms.unwrap_or(DEFAULT_MAX_SKEW_MS);
        let (lo, hi) = MAX_SKEW_RANGE_MS;
        if ms.is_finite() && (lo..=hi).contains(&ms) {
            Ok(std::time::Duration::from_secs_f64(ms / 1e3))
        } else {
            Err(format!(
                "--max-skew-ms must be from {lo} to {hi} ms (got {ms})"
            ))
        }
    }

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
    /// `--port` stands for its companions `--format` and `--max-skew-ms` too.
    pub fn refuse(&self, names: &[&str], what: &str) -> Result<(), String> {
        let expanded = names.iter().flat_map(|n| match *n {
            "--port" => vec!["--port", "--format", "--max-skew-ms"],
            other => vec![other],
        });
        for name in expanded {
            let given = match name {
                "--profile" => self.profile.is_some(),
                "--log-dir" => self.log_dir.is_some(),
                "--demo" => self.demo,
                "--rate" => self.rate.is_some(),
                "--port" => !self.port.is_empty(),
                "--format" => self.format.is_some(),
                "--max-skew-ms" => self.max_skew_ms.is_some(),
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
