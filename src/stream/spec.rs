//! Which live source to start, and starting it: a serial port or the demo generator.

use super::demo::{DemoGenerator, spawn_demo};
use super::formats::DeviceFormat;
use super::gauges::{GaugePort, spawn_gauges};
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
            SourceSpec::Serial { path, baud, format } => {
                let layout = LineLayout::for_profile(profile);
                let link = Link {
                    baud: *baud,
                    framing: Framing::EIGHT_N_ONE,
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
