//! The options of a port's device that `stream` and the app both take (one definition,
//! flattened in both): its line format, framing and poll and, with a gauge per channel, how
//! far apart one sample's readings may be.

use crate::model::Profile;
use crate::stream::SourceSpec;
use crate::stream::formats::DeviceFormat;
use crate::stream::gauges::{DEFAULT_MAX_SKEW_MS, MAX_SKEW_RANGE_MS, PortDefaults};
use crate::stream::serial::{Parity, parse_data_bits, parse_stop_bits};
use crate::stream::spec::PortOptions;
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
    /// Data bits of the port, or of every gauge's, 5 to 8 (default: the format's, a sylvac
    /// gauge 7, any other 8); a gauge's own bits=N overrides it.
    #[arg(long, allow_hyphen_values = true)]
    pub data_bits: Option<String>,
    /// Parity of the port, or of every gauge's, none, even or odd (default: the format's, a
    /// sylvac gauge even, any other none); a gauge's own parity=P overrides it.
    #[arg(long, allow_hyphen_values = true)]
    pub parity: Option<String>,
    /// Stop bits of the port, or of every gauge's, 1 or 2 (default: the format's, a sylvac
    /// gauge 2, any other 1); a gauge's own stop=N overrides it.
    #[arg(long, allow_hyphen_values = true)]
    pub stop_bits: Option<String>,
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

    /// The options given that only a gauge per channel takes, by name.
    pub fn gauge_options_given(&self) -> Vec<&'static str> {
        [
            (self.max_skew_ms.is_some(), "--max-skew-ms"),
            (self.poll.is_some(), "--poll"),
        ]
        .into_iter()
        .filter_map(|(given, name)| given.then_some(name))
        .collect()
    }

    /// The options given that only a port takes (none of them the demo), by name.
    pub fn port_options_given(&self) -> Vec<&'static str> {
        let framing = [
            (self.data_bits.is_some(), "--data-bits"),
            (self.parity.is_some(), "--parity"),
            (self.stop_bits.is_some(), "--stop-bits"),
        ];
        [(self.format.is_some(), "--format")]
            .into_iter()
            .chain(framing)
            .filter_map(|(given, name)| given.then_some(name))
            .chain(self.gauge_options_given())
            .collect()
    }

    /// Every gauge's settings unless its port gives its own: `format`, `baud` and
    /// `--poll`, `--data-bits`, `--parity`, `--stop-bits` (None where not given), each
    /// refused in one line naming it.
    pub fn port_defaults(
        &self,
        format: DeviceFormat,
        baud: Option<u32>,
    ) -> Result<PortDefaults, String> {
        let data_bits = self
            .data_bits
            .as_deref()
            .map(|b| {
                parse_data_bits(b).ok_or(format!("--data-bits must be 5, 6, 7 or 8 (got {b})"))
            })
            .transpose()?;
        let parity = self
            .parity
            .as_deref()
            .map(|p| {
                Parity::parse(p).ok_or(format!("--parity must be none, even or odd (got {p})"))
            })
            .transpose()?;
        let stop_bits = self
            .stop_bits
            .as_deref()
            .map(|b| parse_stop_bits(b).ok_or(format!("--stop-bits must be 1 or 2 (got {b})")))
            .transpose()?;
        Ok(PortDefaults {
            format,
            baud,
            poll: self.poll()?,
            data_bits,
            parity,
            stop_bits,
        })
    }

    /// How `--port` is opened: every port's settings ([`DeviceArgs::port_defaults`] of
    /// `--format` and `baud`) and `--max-skew-ms`, each refused in one line naming it.
    pub fn port_options(&self, baud: Option<u32>) -> Result<PortOptions, String> {
        Ok(PortOptions {
            defaults: self.port_defaults(self.device_format()?, baud)?,
            max_skew: self.max_skew()?,
        })
    }

    /// The serial source of `ports` (`--port` as given, at least one) for `profile`, opened
    /// as `options` say; the options of a gauge per channel given for one port of every
    /// channel are refused.
    pub fn port_source(
        &self,
        options: &PortOptions,
        ports: &[String],
        profile: &Profile,
    ) -> Result<SourceSpec, String> {
        let gauges = ports.len() > 1 || ports.iter().any(|p| p.contains('='));
        if !gauges && let Some(flag) = self.gauge_options_given().first() {
            return Err(format!(
                "{flag} is for a gauge per channel (--port CH=PATH ...), not a port of every \
                 channel"
            ));
        }
        Ok(options.source(ports, profile)?)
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
