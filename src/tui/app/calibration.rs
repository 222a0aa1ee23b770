//! `k`: calibrates the profile from the session's rows that have every applied tension on
//! a thread the main loop runs (`calibration_job`), shows its progress (iteration, chi2,
//! folds) and then the parameters before and after; Esc cancels it (the result is
//! discarded); on Enter the calibrated profile is written next to the session log and used.

use super::super::calibration_job::{CalibrationReport, CalibrationRequest};
use super::super::components::fit_picker::FitPicker;
use super::super::effect::{Effect, Effects};
use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::ProfileSource;
use super::App;
use crate::estimate::calibrate::{CalibrateOptions, Calibration, RunRow};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A calibration on screen and where its profile would be written.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// The calibration's result.
    pub calibration: Calibration,
    /// Where Enter writes the calibrated profile.
    pub path: PathBuf,
    /// Enter asked whether to use it although a parameter is not determined: the next Enter
    /// (or y) writes it.
    pub confirm: bool,
}

impl Calibrated {
    /// The parameters the rows do not determine, by key.
    pub fn undetermined(&self) -> Vec<&str> {
        self.calibration
            .parameters
            .iter()
            .filter(|p| !p.determined)
            .map(|p| p.key.as_str())
            .collect()
    }
}

/// A calibration running on the main loop's thread, as its overlay shows it.
#[derive(Debug, Clone)]
pub struct Running {
    /// The run's number in this session: a report is taken only by the run it names.
    pub id: u64,
    /// Rows with every applied tension it fits.
    pub rows: usize,
    /// The last accepted step of the full fit: its number and chi2.
    pub step: Option<(usize, f64)>,
    /// Fits done of all (the full fit, then one per cross-validation fold).
    pub fits: Option<(usize, usize)>,
    /// Set by Esc: the run stops at its next step.
    pub cancel: Arc<AtomicBool>,
}

impl App {
    /// `k`: offers the parameters to fit to the session's rows with every applied tension
    /// (while a calibration runs, shows it instead).
    pub(super) fn calibrate_session(&mut self) {
        if self.calibrating.is_some() {
            self.mode = Mode::Calibration;
            return;
        }
        let rows = self.runs();
        if rows.is_empty() {
            self.say(
                Level::Warning,
                "no row of this session has every applied tension: type them (or stream a \
                 source that sends them), then k calibrates",
            );
            return;
        }
        let readings = rows.len() * self.profile.channels().len();
        self.mode = Mode::CalibrateSetup(FitPicker::new(
            &self.profile,
            &self.calibration_fit,
            rows.len(),
            readings,
        ));
    }

    /// The session's rows with every applied tension, as runs with known tensions.
    fn runs(&mut self) -> Vec<RunRow> {
        self.process_source(None);
        self.rows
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
            .collect()
    }

    /// Starts the calibration of the session's rows fitting `fit` (the main loop runs it on
    /// a thread: the [`Effect::RunCalibration`] returned); its overlay shows the progress and
    /// Esc cancels it.
    pub(super) fn start_calibration(
        &mut self,
        fit: Vec<crate::estimate::calibrate::FitItem>,
    ) -> Effects {
        let rows = self.runs();
        if rows.is_empty() {
            return Effects::none();
        }
        let n = self.profile.sensing.len();
        self.calibration_fit = fit.clone();
        let options = CalibrateOptions {
            fit,
            sigma_mm: self.noise_mm.map(|s| vec![s; n]),
            ..CalibrateOptions::default()
        };
        self.calibration_runs += 1;
        let cancel = Arc::new(AtomicBool::new(false));
        let count = rows.len();
        let request = CalibrationRequest {
            id: self.calibration_runs,
            profile: self.profile.clone(),
            rows,
            options,
            cancel: cancel.clone(),
        };
        self.calibrating = Some(Running {
            id: self.calibration_runs,
            rows: count,
            step: None,
            fits: None,
            cancel,
        });
        self.calibrated = None;
        self.mode = Mode::Calibration;
        self.say(
            Level::Info,
            format!(
                "calibrating from {}; Esc cancels",
                super::super::message::count(count, "row")
            ),
        );
        Effects::one(Effect::RunCalibration(Box::new(request)))
    }

    /// The calibration running, if one does (`k`).
    pub fn calibrating(&self) -> Option<&Running> {
        self.calibrating.as_ref()
    }

    /// A report of calibration `id`: progress for the overlay, or its end. Reports of a run
    /// cancelled meanwhile are dropped.
    pub fn calibration_report(&mut self, id: u64, report: CalibrationReport) {
        let Some(run) = self.calibrating.as_mut().filter(|r| r.id == id) else {
            return;
        };
        match report {
            CalibrationReport::Step { iteration, chi2 } => run.step = Some((iteration, chi2)),
            CalibrationReport::Fit { done, total } => run.fits = Some((done, total)),
            CalibrationReport::Done(result) => {
                self.calibrating = None;
                match *result {
                    Ok(calibration) => {
                        let path = self.calibrated_path();
                        self.calibrated = Some(Calibrated {
                            calibration,
                            path,
                            confirm: false,
                        });
                        self.say(
                            Level::Info,
                            "calibration done: Enter writes the profile and uses it",
                        );
                    }
                    Err(e) => {
                        if self.mode == Mode::Calibration {
                            self.mode = Mode::Normal;
                        }
                        self.say(Level::Error, format!("no calibration: {e}"));
                    }
                }
            }
        }
    }

    /// The calibration could not be started (no thread): said, and the overlay closed.
    pub fn calibration_failed(&mut self, why: &str) {
        self.calibrating = None;
        if self.mode == Mode::Calibration {
            self.mode = Mode::Normal;
        }
        self.say(Level::Error, format!("no calibration: {why}"));
    }

    /// Esc while calibrating: the run is told to stop and its result will be discarded.
    pub(super) fn cancel_calibration(&mut self) {
        if let Some(run) = self.calibrating.take() {
            run.cancel.store(true, Ordering::Relaxed);
            self.say(
                Level::Info,
                "calibration cancelled: its result is discarded, nothing written",
            );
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

    /// Enter in the calibration overlay: writes the profile (never over a file) and uses it;
    /// when a parameter is not determined, asks first (the next Enter or y writes it).
    pub(super) fn write_calibrated(&mut self) -> Effects {
        if let Some(c) = self.calibrated.as_mut().filter(|c| !c.confirm)
            && !c.undetermined().is_empty()
        {
            c.confirm = true;
            let which = c.undetermined().join(", ");
            self.mode = Mode::Calibration;
            self.say(
                Level::Warning,
                format!(
                    "{which} not determined by these rows: y or Enter uses the profile anyway, \
                     Esc closes (record the runs the overlay names, or fit fewer parameters)"
                ),
            );
            return Effects::none();
        }
        let Some(c) = self.calibrated.take() else {
            return Effects::none();
        };
        let text = c.calibration.profile.to_toml_string();
        let written = crate::session::write_file_atomically(&c.path, text.as_bytes(), &[], false);
        match written {
            Ok(_) => {
                let path = c.path.clone();
                let effects = self.switch_profile(ProfileSource::File(path.clone()));
                if self.profile_source() == &ProfileSource::File(path.clone()) {
                    self.say(
                        Level::Info,
                        format!("calibrated profile written and in use: {}", path.display()),
                    );
                }
                effects
            }
            Err(e) => {
                self.say(Level::Error, format!("calibrated profile not written: {e}"));
                Effects::none()
            }
        }
    }

    /// The calibration on screen (`k`).
    pub fn calibrated(&self) -> Option<&Calibrated> {
        self.calibrated.as_ref()
    }
}
