//! The app's options (`--profile`, `--log-dir` and the live source), the part of them each
//! subcommand takes as its own, and the checked parsers of numbers the subcommands share.
//!
//! Each subcommand declares only the options it uses, so its `--help` lists those and clap
//! refuses any other after it. Given before the subcommand (`cablescope --profile two-6
//! simulate ...`), an option is the subcommand's when it takes it, and refused otherwise.

use crate::stream::spec::{BAUD_RANGE, RATE_RANGE_HZ};
use clap::Args;
use std::path::PathBuf;

/// The app's options by name, as a subcommand says which it takes.
pub const APP_OPTIONS: [&str; 6] = [
    "--profile",
    "--log-dir",
    "--demo",
    "--rate",
    "--port",
    "--baud",
];

/// The app's options; `stream` takes them all after the subcommand too.
#[derive(Debug, Clone, Default, Args)]
pub struct Globals {
    /// A profile file, or a built-in name (single-3, single-4, two-6). Default: single-3, or
    /// for a file given to re-process, the profile copy beside it.
    #[arg(long)]
    pub profile: Option<String>,
    /// Where session logs are written (the app, `stream`) [default: logs].
    #[arg(long)]
    pub log_dir: Option<PathBuf>,
    /// Stream the built-in demo (model displacements of a slow tension sweep around all
    /// sectors, 0.02 mm noise): in the app, or with `stream`.
    #[arg(long)]
    pub demo: bool,
    /// Rate of the demo or of `fake-device` (Hz) (0.01 to 10000) [default: 50].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_rate)]
    pub rate: Option<f64>,
    /// Stream from this serial port (a device path, or a link to one): in the app, or with
    /// `stream`. Given once per channel as `CH=PATH[,format=F][,baud=N][,bits=B]
    /// [,parity=P][,stop=S][,poll=MS][,request=dtr]` (d1=/dev/ttyUSB0), a gauge per channel
    /// (stream only).
    #[arg(long)]
    pub port: Vec<String>,

    /// Baud rate of `--port` (50 to 4000000) [default: 115200; a gauge per channel: its
    /// format's, mitutoyo 9600, sylvac 4800].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_baud)]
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

    /// The options of a subcommand that takes `takes` (e.g. `["--profile"]`): its `own`,
    /// each completed by the same option given before the subcommand (`self`). An option
    /// given before the subcommand that it does not take is refused: it has no meaning for
    /// `what`, and is never ignored.
    pub fn for_subcommand(
        &self,
        own: Globals,
        takes: &[&str],
        what: &str,
    ) -> Result<Globals, String> {
        let given = [
            ("--profile", self.profile.is_some()),
            ("--log-dir", self.log_dir.is_some()),
            ("--demo", self.demo),
            ("--rate", self.rate.is_some()),
            ("--port", !self.port.is_empty()),
            ("--baud", self.baud.is_some()),
        ];
        if let Some((name, _)) = given
            .iter()
            .find(|(name, given)| *given && !takes.contains(name))
        {
            return Err(format!("{name} has no meaning for {what}"));
        }
        Ok(Globals {
            profile: own.profile.or_else(|| self.profile.clone()),
            log_dir: own.log_dir.or_else(|| self.log_dir.clone()),
            demo: own.demo || self.demo,
            rate: own.rate.or(self.rate),
            port: if own.port.is_empty() {
                self.port.clone()
            } else {
                own.port
            },
            baud: own.baud.or(self.baud),
        })
    }
}

/// `--profile`, the one option of the app a subcommand like `simulate` takes.
#[derive(Debug, Clone, Default, Args)]
pub struct ProfileOpt {
    /// A profile file, or a built-in name (single-3, single-4, two-6). Default: single-3, or
    /// for a file given to re-process, the profile copy beside it.
    #[arg(long)]
    pub profile: Option<String>,
}

impl ProfileOpt {
    /// As the app's options, the others not given.
    pub fn globals(&self) -> Globals {
        Globals {
            profile: self.profile.clone(),
            ..Globals::default()
        }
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
