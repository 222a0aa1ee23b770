//! Which live source to start, and starting it: a serial port or the demo generator.

use super::demo::{DemoGenerator, spawn_demo};
use super::formats::DeviceFormat;
use super::gauges::{DEFAULT_MAX_SKEW_MS, GaugePort, PortDefaults, gauge_ports, spawn_gauges};
use super::protocol::LineLayout;
use super::serial::{Buffered, Framing, Link, spawn_serial_as};
use super::source::SourceHandle;
use super::source_error::SourceError;
use crate::model::{Profile, Robot};
use crate::session::Units;

pub use super::demo::RATE_RANGE_HZ;
pub use super::serial::{BAUD_RANGE, check_baud};

/// An error naming `--rate` unless `rate_hz` is within [`RATE_RANGE_HZ`].
pub fn check_rate(rate_hz: f64) -> Result<(), SourceError> {
    let (lo, hi) = RATE_RANGE_HZ;
    if rate_hz.is_finite() && (lo..=hi).contains(&rate_hz) {
        Ok(())
    } else {
        Err(SourceError::Rate {
            rate_hz,
            range: RATE_RANGE_HZ,
        })
    }
}

/// How the ports of `--port` are opened, as the command line (or the app's port prompt)
/// says: each port's settings unless it gives its own, and the largest skew of a gauge per
/// channel's sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortOptions {
    /// Every port's format, baud, framing and poll unless it gives its own.
    pub defaults: PortDefaults,
    /// The widest spread of a sample's readings in time; a wider one is refused.
    pub max_skew: std::time::Duration,
}

impl Default for PortOptions {
    fn default() -> PortOptions {
        PortOptions {
            defaults: PortDefaults::default(),
            max_skew: std::time::Duration::from_secs_f64(DEFAULT_MAX_SKEW_MS / 1e3),
        }
    }
}

impl PortOptions {
    /// The serial source of `specs` (`--port` as given, at least one) for `profile`: a
    /// gauge per channel (`d1=PATH`, or several), else one port of every channel at the
    /// defaults' baud and framing (their format's where they say none).
    pub fn source(&self, specs: &[String], profile: &Profile) -> Result<SourceSpec, SourceError> {
        let gauges = specs.len() > 1 || specs.iter().any(|p| p.contains('='));
        let path = match specs {
            _ if gauges => {
                return Ok(SourceSpec::Gauges {
                    ports: gauge_ports(specs, profile, self.defaults)?,
                    max_skew: self.max_skew,
                });
            }
            [path] => path.trim().to_string(),
            _ => return Err(SourceError::NoPort),
        };
        let format = self.defaults.format;
        if format.one_reading() && profile.channels().len() > 1 {
            return Err(SourceError::OneReading(format.name()));
        }
        let (baud, framing) = self.defaults.serial();
        Ok(SourceSpec::Serial {
            path,
            baud,
            format,
            framing,
        })
    }
}

/// Where the samples come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    /// One port sending every channel of a sample, in `format`.
    Serial {
        /// The port's path (`/dev/ttyUSB0`).
        path: String,
        /// Its baud rate.
        baud: u32,
        /// The device's line format.
        format: DeviceFormat,
        /// Data bits, parity and stop bits.
        framing: Framing,
    },
    /// A gauge per channel, assembled into samples (readings at most `max_skew` apart).
    Gauges {
        /// The gauges, one per channel.
        ports: Vec<GaugePort>,
        /// The widest spread of a sample's readings in time; a wider one is refused.
        max_skew: std::time::Duration,
    },
    /// The built-in demo: the model's readings of a sweep, with noise.
    Demo {
        /// Samples per second.
        rate_hz: f64,
        /// The seed of the noise.
        seed: u64,
    },
}

impl SourceSpec {
    /// The `source` column of the log.
    pub fn label(&self) -> String {
        match self {
            SourceSpec::Serial { path, .. } => path.clone(),
            SourceSpec::Gauges { ports, .. } => ports
                .iter()
                .map(GaugePort::label)
                .collect::<Vec<_>>()
                .join(" "),
            SourceSpec::Demo { .. } => "demo".into(),
        }
    }

    /// Refuses a rate or baud outside the sane bounds.
    pub fn check(&self) -> Result<(), SourceError> {
        match self {
            SourceSpec::Serial { baud, .. } => check_baud(*baud),
            SourceSpec::Gauges { ports, .. } => ports.iter().try_for_each(|p| check_baud(p.baud)),
            SourceSpec::Demo { rate_hz, .. } => check_rate(*rate_hz),
        }
    }

    /// Starts the source for `profile`.
    pub fn spawn(&self, profile: &Profile) -> std::io::Result<SourceHandle> {
        self.check().map_err(std::io::Error::other)?;
        match self {
            SourceSpec::Serial {
                path,
                baud,
                format,
                framing,
            } => {
                let layout = LineLayout::for_profile(profile);
                let link = Link {
                    baud: *baud,
                    framing: *framing,
                    buffered: Buffered::Keep,
                    poll: None,
                };
                spawn_serial_as(path, link, layout, *format)
            }
            SourceSpec::Gauges { ports, max_skew } => spawn_gauges(ports.clone(), *max_skew),
            SourceSpec::Demo { rate_hz, seed } => {
                let units = Units::for_profile(profile);
                let generator = DemoGenerator::new(Robot::from_profile(profile), *seed);
                spawn_demo(generator, *rate_hz, move |mm| units.from_mm(mm))
            }
        }
    }
}
