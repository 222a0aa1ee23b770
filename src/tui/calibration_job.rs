//! `k`'s calibration off the main loop: the app asks for one ([`CalibrationRequest`], in an
//! `Effect::RunCalibration`), the main loop runs it on a thread
//! ([`CalibrationRequest::spawn`]) and hands its reports back to the app over a channel, as it
//! does a source's events; a shared flag cancels it.

use crate::estimate::calibrate::{
    CalibrateError, CalibrateOptions, Calibration, Observer, RunRow, calibrate_observed,
};
use crate::model::Profile;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

/// A calibration the app wants run: what to fit and the flag that stops it.
#[derive(Debug)]
pub struct CalibrationRequest {
    /// Tells this run's reports from those of a run cancelled before it.
    pub id: u64,
    /// The profile to calibrate.
    pub profile: Profile,
    /// The session's rows with every applied tension.
    pub rows: Vec<RunRow>,
    /// What to fit, and how.
    pub options: CalibrateOptions,
    /// Set to stop the calibration.
    pub cancel: Arc<AtomicBool>,
}

/// What a running calibration reports.
#[derive(Debug)]
pub enum CalibrationReport {
    /// The full fit's chi2 at its start (iteration 0) or after accepted step `iteration`.
    Step {
        /// The iteration: 0 at the start.
        iteration: usize,
        /// The full fit's `chi2` there.
        chi2: f64,
    },
    /// A fit done (the full fit, then one per cross-validation fold).
    Fit {
        /// Fits done.
        done: usize,
        /// Fits in all.
        total: usize,
    },
    /// The end: the calibration, or why there is none.
    Done(Box<Result<Calibration, CalibrateError>>),
}

/// A calibration running on its thread; its reports come over [`CalibrationJob::reports`].
pub struct CalibrationJob {
    reports: Receiver<(u64, CalibrationReport)>,
    _thread: JoinHandle<()>,
}

impl CalibrationJob {
    /// The reports, each with the id of the request it is for.
    pub fn reports(&self) -> &Receiver<(u64, CalibrationReport)> {
        &self.reports
    }
}

/// Sends every report to the app and looks at the cancel flag.
struct Reporter {
    id: u64,
    tx: Sender<(u64, CalibrationReport)>,
    cancel: Arc<AtomicBool>,
}

impl Observer for Reporter {
    fn fit_done(&mut self, done: usize, total: usize) {
        let _ = self
            .tx
            .send((self.id, CalibrationReport::Fit { done, total }));
    }

    fn step(&mut self, iteration: usize, chi2: f64) {
        let _ = self
            .tx
            .send((self.id, CalibrationReport::Step { iteration, chi2 }));
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

impl CalibrationRequest {
    /// Runs the calibration on a thread of its own.
    pub fn spawn(self) -> std::io::Result<CalibrationJob> {
        let (tx, reports) = channel();
        let thread = std::thread::Builder::new()
            .name("calibration".into())
            .spawn(move || self.run(tx))?;
        Ok(CalibrationJob {
            reports,
            _thread: thread,
        })
    }

    /// Runs the calibration here, sending its reports to `tx` (the thread's body).
    pub fn run(self, tx: Sender<(u64, CalibrationReport)>) {
        let mut reporter = Reporter {
            id: self.id,
            tx,
            cancel: self.cancel,
        };
        let result = calibrate_observed(&self.profile, &self.rows, &self.options, &mut reporter);
        let _ = reporter
            .tx
            .send((self.id, CalibrationReport::Done(Box::new(result))));
    }
}
