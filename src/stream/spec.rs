//! Which live source to start, and starting it: a serial port or the demo generator.

use super::demo::{DemoGenerator, spawn_demo};
use super::serial::spawn_serial;
use super::source::SourceHandle;
use crate::model::{Profile, Robot};
use crate::session::Units;

/// Where the samples come from.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    Serial { path: String, baud: u32 },
    Demo { rate_hz: f64, seed: u64 },
}

impl SourceSpec {
    /// The `source` column of the log.
    pub fn label(&self) -> String {
        match self {
            SourceSpec::Serial { path, .. } => path.clone(),
            SourceSpec::Demo { .. } => "demo".into(),
        }
    }

    /// Starts the source for `profile`.
    pub fn spawn(&self, profile: &Profile) -> std::io::Result<SourceHandle> {
        match self {
            SourceSpec::Serial { path, baud } => spawn_serial(path, *baud, profile.sensing.len()),
            SourceSpec::Demo { rate_hz, seed } => {
                let units = Units::for_profile(profile);
                let generator = DemoGenerator::new(Robot::from_profile(profile), *seed);
                spawn_demo(generator, *rate_hz, move |mm| units.from_mm(mm))
            }
        }
    }
}
