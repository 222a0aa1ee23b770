//! `k`: calibrates the profile from the session's rows that have every applied tension,
//! shows the parameters before and after, and on Enter writes the calibrated profile next to
//! the session log and switches to it.

use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::ProfileSource;
use super::App;
use crate::estimate::calibrate::{CalibrateOptions, Calibration, RunRow, calibrate};
use std::path::PathBuf;

/// A calibration on screen and where its profile would be written.
#[derive(Debug, Clone)]
pub struct Calibrated {
    pub calibration: Calibration,
    pub path: PathBuf,
}

impl App {
    /// `k`: the calibration of the session's rows with every applied tension.
    pub(super) fn calibrate_session(&mut self) {
        self.process_source(None);
        let rows: Vec<RunRow> = self
            .rows
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                let applied: Option<Vec<f64>> = r.meta.applied_n.iter().copied().collect();
                Some(RunRow {
                    readings_mm: r.meta.measured_mm.clone(),
                    applied_n: applied?,
                    origin: format!("session row {}", i + 1 + self.rows_dropped),
                })
            })
            .collect();
        if rows.is_empty() {
            self.say(
                Level::Warning,
                "no row of this session has every applied tension: type them (or stream a \
                 source that sends them), then k calibrates",
            );
            return;
        }
        let n = self.profile.sensing.len();
        let options = CalibrateOptions {
            sigma_mm: self.noise_mm.map(|s| vec![s; n]),
            ..CalibrateOptions::default()
        };
        match calibrate(&self.profile, &rows, &options, &mut |_, _| {}) {
            Ok(calibration) => {
                let path = self.calibrated_path();
                self.calibrated = Some(Calibrated { calibration, path });
                self.mode = Mode::Calibration;
            }
            Err(e) => self.say(Level::Error, format!("no calibration: {e}")),
        }
    }

    /// `STEM.calibrated.toml` beside the session log (or in the log folder), at a free name.
    fn calibrated_path(&self) -> PathBuf {
        let (dir, stem) = match self.log_path() {
            Some(log) => (
                log.parent().map(PathBuf::from).unwrap_or_default(),
                log.file_stem()
                    .map_or_else(|| "session".into(), |s| s.to_string_lossy().to_string()),
            ),
            None => (self.options.log_dir.clone(), self.profile.name.clone()),
        };
        (1..)
            .map(|k| match k {
                1 => dir.join(format!("{stem}.calibrated.toml")),
                k => dir.join(format!("{stem}.calibrated-{k}.toml")),
            })
            .find(|p| !p.exists())
            .unwrap_or_else(|| dir.join(format!("{stem}.calibrated.toml")))
    }

    /// Enter in the calibration overlay: writes the profile (never over a file) and uses it.
    pub(super) fn write_calibrated(&mut self) {
        let Some(c) = self.calibrated.take() else {
            return;
        };
        let text = c.calibration.profile.to_toml_string();
        let written = crate::session::write_file_atomically(&c.path, text.as_bytes(), &[], false);
        match written {
            Ok(_) => {
                let path = c.path.clone();
                self.switch_profile(ProfileSource::File(path.clone()));
                if self.profile_source() == &ProfileSource::File(path.clone()) {
                    self.say(
                        Level::Info,
                        format!("calibrated profile written and in use: {}", path.display()),
                    );
                }
            }
            Err(e) => self.say(Level::Error, format!("calibrated profile not written: {e}")),
        }
    }

    /// The calibration on screen (`k`).
    pub fn calibrated(&self) -> Option<&Calibrated> {
        self.calibrated.as_ref()
    }
}
