//! `cablescope fake-device`: a pseudo-terminal streaming the demo readings as a device would.

use super::{profile, stop_on_signals};
use crate::stream::demo::DEFAULT_RATE;
use crate::stream::fake_device::{FakeDeviceOptions, run_fake_device};
use std::path::PathBuf;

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

/// `cablescope fake-device`.
pub fn run(args: &FakeDeviceArgs) -> Result<(), String> {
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
