//! `cablescope fake-device`: a pseudo-terminal streaming the demo readings as a device would.

use super::globals::Globals;
use super::{profile, stop_on_signals};
use crate::session::console::note;
use crate::stream::demo::DEFAULT_RATE;
use crate::stream::fake_device::{FakeDeviceOptions, run_fake_device};
use std::path::PathBuf;

/// `cablescope fake-device`: a pseudo-terminal streaming the demo as a device would (its
/// `--profile` and `--rate`, lines a second, are its own options).
#[derive(Debug, Clone, clap::Args)]
pub struct FakeDeviceArgs {
    /// The robot whose readings are sent (default: single-3).
    #[arg(long)]
    pub profile: Option<String>,
    /// Lines per second (Hz) (0.01 to 10000) [default: 50].
    #[arg(long, allow_hyphen_values = true, value_parser = super::globals::parse_rate)]
    pub rate: Option<f64>,
    /// After every N good lines, write one bad line.
    #[arg(long, allow_negative_numbers = true)]
    pub garbage_every: Option<u64>,
    /// Keep a symlink here pointing at the pseudo-terminal (never replacing a file that is
    /// not such a link).
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// Stop after this many good lines (default: run until killed).
    #[arg(long, allow_negative_numbers = true)]
    pub lines: Option<u64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Send only this reading (d2, a1, f1, px...), as one gauge of several would.
    #[arg(long)]
    pub channel: Option<String>,
    /// Send lines as this device would: csv (the line protocol, default), mitutoyo, sylvac,
    /// plotter.
    #[arg(long)]
    pub format: Option<String>,
    /// Send a reading only when asked, as a gauge in virtual-COM mode does (mitutoyo: `1`
    /// CR, sylvac: `?` CR); --rate is then ignored.
    #[arg(long)]
    pub polled: bool,
}

/// `cablescope fake-device`.
pub fn run(g: &Globals, args: &FakeDeviceArgs) -> Result<(), String> {
    let rate_hz = g.rate.unwrap_or(DEFAULT_RATE);
    crate::stream::spec::check_rate(rate_hz)?;
    let profile = profile(g.profile_or_default())?;
    let format = args.format.as_deref().map_or(
        Ok(Default::default()),
        crate::stream::formats::DeviceFormat::parse,
    )?;
    let names: Vec<String> = profile.channels().iter().map(|k| k.name()).collect();
    let channel = match &args.channel {
        Some(c) => Some(
            names
                .iter()
                .position(|n| n.eq_ignore_ascii_case(c.trim()))
                .ok_or_else(|| {
                    format!(
                        "--channel {c}: not a reading of the profile {} ({})",
                        profile.name,
                        names.join(", ")
                    )
                })?,
        ),
        None => None,
    };
    if format.one_reading() && channel.is_none() && names.len() > 1 {
        return Err(format!(
            "--format {} sends one reading a line: add --channel (d1, d2, ...)",
            format.name()
        ));
    }
    if args.polled && format.request().is_none() {
        return Err(format!(
            "--polled: a {} device sends on its own; polled gauges are mitutoyo and sylvac",
            format.name()
        ));
    }
    let opts = FakeDeviceOptions {
        speaks: crate::stream::fake_device::Speaks { format, channel },
        polled: args.polled,
        profile,
        rate_hz,
        garbage_every: args.garbage_every,
        link: args.link.clone(),
        lines: args.lines,
        seed: args.seed,
    };
    let stop = stop_on_signals()?;
    let written = run_fake_device(&opts, &stop)?;
    note(&format!(
        "cablescope: wrote {} lines and {} bad lines",
        written.good, written.bad
    ));
    Ok(())
}
