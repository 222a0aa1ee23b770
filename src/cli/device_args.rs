//! The options of a port's device that only `stream` reads: its line format and, with a gauge
//! per channel, how far apart one sample's readings may be.

use crate::stream::formats::DeviceFormat;
use crate::stream::gauges::{DEFAULT_MAX_SKEW_MS, MAX_SKEW_RANGE_MS};
use std::time::Duration;

/// `--format`, `--max-skew-ms`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct DeviceArgs {
    /// What the port's device sends: csv (the line protocol, default), mitutoyo
    /// (01A+0000.123), sylvac (+12.345), plotter (label:value pairs).
    #[arg(long)]
    pub format: Option<String>,
    /// With a gauge per channel: the largest spread (ms) of the readings of one sample; a
    /// sample spread wider is refused, never mixed (default: 100).
    #[arg(long, allow_hyphen_values = true)]
    pub max_skew_ms: Option<f64>,
    /// With a gauge per channel: ask every gauge for a reading each MS milliseconds (1 to
    /// 60000), for gauges that send only when asked (Mitutoyo in virtual-COM mode, Sylvac);
    /// a port's own poll=MS overrides it.
    #[arg(long, allow_hyphen_values = true)]
    pub poll: Option<String>,
}

impl DeviceArgs {
    /// `--format` (csv when not given), refused naming the known ones.
    pub fn device_format(&self) -> Result<DeviceFormat, String> {
        self.format
            .as_deref()
            .map_or(Ok(DeviceFormat::default()), DeviceFormat::parse)
            .map_err(String::from)
    }

    /// `--poll` (None when not given), refused outside its range.
    pub fn poll(&self) -> Result<Option<Duration>, String> {
        self.poll
            .as_deref()
            .map(|ms| {
                crate::stream::gauges::parse_poll_ms(ms).ok_or_else(|| {
                    format!("--poll must be a number of ms from 1 to 60000 (got {ms})")
                })
            })
            .transpose()
    }

    /// `--max-skew-ms` (100 when not given), refused outside its range.
    pub fn max_skew(&self) -> Result<Duration, String> {
        let ms = self.max_skew_ms.unwrap_or(DEFAULT_MAX_SKEW_MS);
        let (lo, hi) = MAX_SKEW_RANGE_MS;
        if ms.is_finite() && (lo..=hi).contains(&ms) {
            Ok(Duration::from_secs_f64(ms / 1e3))
        } else {
            Err(format!(
                "--max-skew-ms must be from {lo} to {hi} ms (got {ms})"
            ))
        }
    }
}
