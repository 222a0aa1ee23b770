//! The live-stream subcommands behind `src/main.rs`: `stream`, `fake-device` and `replay`
//! (their arguments, signal handling, and the hand-over to the library).

use crate::io::demo::DEFAULT_RATE;
use crate::io::fake_device::{FakeDeviceOptions, run_fake_device};
use crate::io::headless::{SourceSpec, StreamOptions, run_stream};
use crate::io::protocol::TareKind;
use crate::io::replay::{replay_headless, replay_profile};
use crate::io::serial::DEFAULT_BAUD;
use crate::model::Profile;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// `cablescope stream`: estimate and log a live stream with no UI.
#[derive(Debug, Clone, clap::Args)]
pub struct StreamArgs {
    /// The serial port (a device path, or a link to one).
    #[arg(long, required_unless_present = "demo", conflicts_with = "demo")]
    pub port: Option<String>,
    /// Baud rate of the port.
    #[arg(long, default_value_t = DEFAULT_BAUD)]
    pub baud: u32,
    /// Stream the built-in demo (model displacements of a tension sweep) instead of a port.
    #[arg(long)]
    pub demo: bool,
    /// Rate of the demo [Hz].
    #[arg(long, default_value_t = DEFAULT_RATE)]
    pub rate: f64,
    /// A profile file, or a built-in name (single-3, single-4, two-6).
    #[arg(long, default_value = "single-3")]
    pub profile: String,
    /// Where the session log is written.
    #[arg(long, default_value = "logs")]
    pub log_dir: PathBuf,
    /// Stop after this many samples.
    #[arg(long, conflicts_with = "duration")]
    pub samples: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Take the first reading as the robot hanging unloaded (it stands for the model's
    /// zero-tension displacement).
    #[arg(long, conflicts_with = "tare_straight")]
    pub tare: bool,
    /// Take the first reading as the robot held straight (it stands for zero).
    #[arg(long)]
    pub tare_straight: bool,
}

/// `cablescope fake-device`: a pseudo-terminal streaming the demo as a device would.
#[derive(Debug, Clone, clap::Args)]
pub struct FakeDeviceArgs {
    /// A profile file, or a built-in name.
    #[arg(long, default_value = "single-3")]
    pub profile: String,
    /// Lines a second.
    #[arg(long, default_value_t = DEFAULT_RATE)]
    pub rate: f64,
    /// After every N good lines, write one bad line.
    #[arg(long)]
    pub garbage_every: Option<u64>,
    /// Keep a symlink here pointing at the pseudo-terminal.
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// Stop after this many good lines (default: run until killed).
    #[arg(long)]
    pub lines: Option<u64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// `cablescope replay`: feed a recorded session log back through the estimator.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The session log (CSV).
    pub log: PathBuf,
    /// A profile file or built-in name (default: the profile copy beside the log).
    #[arg(long)]
    pub profile: Option<String>,
    /// Replay speed in the app (2 = twice as fast as recorded).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Write the re-estimated log instead of showing it in the app.
    #[arg(long, requires = "output")]
    pub headless: bool,
    /// Where `--headless` writes the re-estimated log (a new file).
    #[arg(long)]
    pub output: Option<PathBuf>,
}

/// A flag set by SIGINT and SIGTERM.
fn stop_on_signals() -> Result<Arc<AtomicBool>, String> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())
            .map_err(|e| format!("cannot handle signal {sig}: {e}"))?;
    }
    Ok(stop)
}

fn profile(spec: &str) -> Result<Profile, String> {
    Profile::resolve(spec)
        .map(|(p, _)| p)
        .map_err(|e| e.to_string())
}

/// `cablescope stream`.
pub fn stream(args: &StreamArgs) -> Result<(), String> {
    let source = match &args.port {
        Some(path) => SourceSpec::Serial {
            path: path.clone(),
            baud: args.baud,
        },
        None => SourceSpec::Demo {
            rate_hz: args.rate,
            seed: 1,
        },
    };
    if args.duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err("--duration must be a positive number of seconds".into());
    }
    let opts = StreamOptions {
        profile: profile(&args.profile)?,
        source,
        log_dir: args.log_dir.clone(),
        samples: args.samples,
        duration_s: args.duration,
        tare: match (args.tare, args.tare_straight) {
            (true, _) => Some(TareKind::Unloaded),
            (_, true) => Some(TareKind::Straight),
            _ => None,
        },
        status: true,
    };
    let summary = run_stream(&opts, &stop_on_signals()?)?;
    eprintln!(
        "cablescope: {} rows ({} not estimated) in {:.1} s to {}; {} bad lines in {}",
        summary.counts.rows,
        summary.counts.not_estimated,
        summary.seconds,
        summary.csv.display(),
        summary.counts.bad_lines,
        summary.errors_log.display()
    );
    Ok(())
}

/// `cablescope fake-device`.
pub fn fake_device(args: &FakeDeviceArgs) -> Result<(), String> {
    if !(args.rate.is_finite() && args.rate > 0.0) {
        return Err("--rate must be a positive number of lines a second".into());
    }
    let opts = FakeDeviceOptions {
        profile: profile(&args.profile)?,
        rate_hz: args.rate,
        garbage_every: args.garbage_every,
        link: args.link.clone(),
        lines: args.lines,
        seed: args.seed,
    };
    let stop = stop_on_signals()?;
    let written = run_fake_device(&opts, &stop)?;
    eprintln!(
        "cablescope: wrote {} lines and {} bad lines",
        written.good, written.bad
    );
    Ok(())
}

/// `cablescope replay`.
pub fn replay(args: &ReplayArgs) -> Result<(), String> {
    let profile = replay_profile(&args.log, args.profile.as_deref())?;
    match (&args.output, args.headless) {
        (Some(output), true) => {
            let summary = replay_headless(&args.log, &profile, output)?;
            print!("{}", summary.to_text());
            Ok(())
        }
        _ => Err("replay in the app is not available yet: use --headless --output OUT.csv".into()),
    }
}
