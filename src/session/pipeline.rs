//! Samples to log rows, shared by the headless stream and the app: device units to mm, the
//! tare, the warm-started estimate with the operator's slack cables, the filter over time
//! (when on), and the row's metadata.

use super::reading::{Sample, Tare, TareKind, Units};
use super::recorded::RecordedRow;
use super::row::{LogRow, RowMeta, SlackMode};
use crate::estimate::EstimateError;
use crate::estimate::{
    Estimate, Estimator, EstimatorOptions, FilterSettings, Filtered, SlackChoice, TensionFilter,
    Tracker,
};
use crate::model::{Profile, Robot};
use std::time::Duration;
use time::OffsetDateTime;

/// A sample waiting longer than this while newer ones are queued is logged as not estimated.
pub const MAX_LAG: Duration = Duration::from_millis(250);

/// Running counts of a stream.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamCounts {
    /// Rows logged (estimated or not).
    pub rows: u64,
    /// Rows logged as not estimated because the estimator was behind (or the logger stopped).
    pub not_estimated: u64,
    /// Rows of readings the estimator refused (a reading the robot cannot make, counted apart
    /// from those not estimated in time).
    pub refused: u64,
    /// Input lines that could not be read as a sample (each one in the errors log).
    pub bad_lines: u64,
    /// Times the source was lost.
    pub disconnects: u64,
    /// Rows logged without the reading of a gauge that was out (a gauge per channel, one
    /// unplugged): counted among `not_estimated` too.
    pub incomplete: u64,
}

/// Samples to log rows: units, tare, warm-started estimate. Shared by the headless command
/// and the app.
pub struct Pipeline {
    estimator: Estimator,
    units: Units,
    profile_name: String,
    source: String,
    started: OffsetDateTime,
    rest_mm: Vec<f64>,
    tare_request: Option<TareKind>,
    tare: Option<Tare>,
    /// A tare was cleared: the next row's note says so.
    tare_cleared: bool,
    /// The warm-started estimates of the stream (the last one that found a fit).
    tracker: Tracker,
    /// Whether the last row returned was estimated (its estimate is the tracker's warm one).
    last_estimated: bool,
    /// The slack cables: automatic unless the operator fixed them.
    slack: SlackChoice,
    /// The filter over time, when on (the profile's `[filter]`, or the app's key).
    filter: Option<TensionFilter>,
    /// The filter's output, its storage reused from sample to sample.
    filtered: Filtered,
    /// Running counts of the stream.
    pub counts: StreamCounts,
}

impl Pipeline {
    /// The pipeline with the default estimator settings.
    pub fn new(
        profile: &Profile,
        source: &str,
        started: OffsetDateTime,
    ) -> Result<Pipeline, EstimateError> {
        Pipeline::with_options(profile, source, started, EstimatorOptions::default())
    }

    /// The pipeline with estimator settings `options` (for example a `--noise-mm`).
    pub fn with_options(
        profile: &Profile,
        source: &str,
        started: OffsetDateTime,
        options: EstimatorOptions,
    ) -> Result<Pipeline, EstimateError> {
        let estimator = Estimator::new(Robot::from_profile(profile), options)?;
        // The model's zero-tension reading of every channel, for an unloaded tare.
        let rest_mm = estimator.rest().eval.readings.as_slice().to_vec();
        Ok(Pipeline {
            estimator,
            units: Units::for_profile(profile),
            profile_name: profile.name.clone(),
            source: source.to_string(),
            started,
            rest_mm,
            tare_request: None,
            tare: None,
            tare_cleared: false,
            tracker: Tracker::new(),
            last_estimated: false,
            slack: SlackChoice::Auto,
            filter: TensionFilter::settings_of(profile)
                .map(|f| TensionFilter::new(profile.actuating.len(), f)),
            filtered: Filtered::default(),
            counts: StreamCounts::default(),
        })
    }

    /// Filters the following samples with `settings` (a filter started afresh), or not (None).
    pub fn set_filter(&mut self, settings: Option<FilterSettings>) {
        let r = self.estimator.robot().actuating.len();
        self.filter = settings.map(|f| TensionFilter::new(r, f));
    }

    /// The filter's settings, when it is on.
    pub fn filter(&self) -> Option<FilterSettings> {
        self.filter.as_ref().map(TensionFilter::settings)
    }

    /// Estimates the following samples with these slack cables.
    pub fn set_slack(&mut self, slack: SlackChoice) {
        self.slack = slack;
    }

    /// The source sends mm already (a replay): no counts conversion, the gain and offset
    /// correction still applies (the log holds the readings as received).
    pub fn readings_in_mm(&mut self) {
        self.units = self.units.without_counts();
    }

    /// The next sample becomes the zero.
    pub fn request_tare(&mut self, kind: TareKind) {
        self.tare_request = Some(kind);
    }

    /// Clears the tare in force (and one asked for): the next samples are untared, and the
    /// next row's note says `tare cleared`. The tare that was in force, if one was.
    pub fn clear_tare(&mut self) -> Option<Tare> {
        self.tare_request = None;
        let was = self.tare.take();
        self.tare_cleared |= was.is_some();
        was
    }

    /// The tare in force, if one is.
    pub fn tare(&self) -> Option<&Tare> {
        self.tare.as_ref()
    }

    /// The last estimate that found a fit.
    pub fn last(&self) -> Option<&Estimate> {
        self.tracker.warm()
    }

    /// The estimate of the row [`Pipeline::row`] returned last, when that row has one.
    pub fn estimate_of_last_row(&self) -> Option<&Estimate> {
        self.tracker.warm().filter(|_| self.last_estimated)
    }

    /// Estimates the following samples with `estimator` (the same robot with other settings,
    /// such as the app's noise): the tare and the warm start are kept.
    pub fn set_estimator(&mut self, estimator: Estimator) {
        self.estimator = estimator;
    }

    /// The estimator of the samples.
    pub fn estimator(&self) -> &Estimator {
        &self.estimator
    }

    /// The row of one sample: estimated, or, with `skip = Some(reason)`, logged as not
    /// estimated. A tare asked for is taken on this sample and written in its note.
    pub fn row(
        &mut self,
        received: OffsetDateTime,
        sample: &Sample,
        applied_n: Option<&[f64]>,
        skip: Option<&str>,
    ) -> LogRow {
        let mut row = self.make_row(received, sample, applied_n, skip, true);
        self.filter_row(&mut row);
        row
    }

    /// The row of a recorded row replayed (received now, at `received`): estimated anew, with
    /// what the recording said of the reading kept (its timestamp, elapsed and device times,
    /// source, note and applied tensions, as `replay --headless` keeps them). With
    /// `counted = false` the row is only shown (a replay seeking back over rows it logged
    /// already): the counts of logged rows do not change.
    pub fn recorded_row(
        &mut self,
        received: OffsetDateTime,
        recorded: &RecordedRow,
        counted: bool,
    ) -> LogRow {
        let sample = Sample::of_line(recorded.device_t_s, recorded.readings_mm.clone());
        let mut row = self.make_row(received, &sample, None, None, counted);
        recorded.keep_in(&mut row.meta);
        self.filter_row(&mut row);
        row
    }

    /// Gives `row` the filter's tensions at its time (the device's when it sent one, else
    /// the elapsed time). A row without a fit restarts the filter (its gap is not filtered
    /// over); a row not estimated in time leaves it as it was.
    fn filter_row(&mut self, row: &mut LogRow) {
        let Some(filter) = &mut self.filter else {
            return;
        };
        match self.tracker.warm().filter(|_| self.last_estimated) {
            Some(e) => {
                let t_s = row.meta.device_t_s.unwrap_or(row.meta.elapsed_s);
                row.filtered = filter.update_row(t_s, e, &mut self.filtered);
            }
            None if row.solve_us.is_some() || row.status == "refused" => filter.reset(),
            None => {}
        }
    }

    fn make_row(
        &mut self,
        received: OffsetDateTime,
        sample: &Sample,
        applied_n: Option<&[f64]>,
        skip: Option<&str>,
        counted: bool,
    ) -> LogRow {
        // A sample without the reading of a gauge that is out is logged, never estimated, and
        // never taken as a tare (the tare waits for a whole one).
        let missing = sample.missing();
        let skip = match (skip, missing.is_empty()) {
            (Some(reason), _) => Some(reason.to_string()),
            (None, true) => None,
            (None, false) => Some(self.missing_reason(&missing)),
        };
        // As received in mm, corrected for gain and offset, then tared (docs/model.md).
        let reading_mm = self.units.to_mm(&sample.values);
        let corrected_mm = self.units.correct(&reading_mm);
        let mut note = String::new();
        if std::mem::take(&mut self.tare_cleared) {
            note = "tare cleared".to_string();
        }
        if missing.is_empty()
            && let Some(kind) = self.tare_request.take()
        {
            let tare = Tare::of_channels(kind, &corrected_mm, &self.rest_mm, self.units.kinds());
            note = tare.note();
            self.tare = Some(tare);
        }
        self.last_estimated = false;
        // The estimator sees the tared, corrected displacement; the log keeps the reading as
        // received (tared readings as the reading that corrects to the tared value, so that a
        // replay through the same profile sees what the estimator saw).
        let (input_mm, logged_mm) = match &self.tare {
            Some(t) => {
                let tared = t.apply(&corrected_mm);
                let logged = self.units.uncorrect(&tared);
                (tared, logged)
            }
            None => (corrected_mm, reading_mm),
        };
        let actuating = self.estimator.robot().actuating.len();
        let meta = RowMeta {
            timestamp: received,
            elapsed_s: (received - self.started).as_seconds_f64(),
            device_t_s: sample.device_time.filter(|t| t.is_finite()),
            slack_mode: SlackMode::of(&self.slack),
            source: self.source.clone(),
            profile: self.profile_name.clone(),
            note,
            applied_n: match applied_n {
                Some(a) if a.len() == actuating => a.iter().map(|&t| Some(t)).collect(),
                _ => vec![None; actuating],
            },
            measured_mm: logged_mm,
            model_error_mm: self.estimator.model_error_mm().to_vec(),
        };
        if counted {
            self.counts.rows += 1;
            self.counts.incomplete += u64::from(!missing.is_empty());
        }
        let received_s: Vec<Option<f64>> = sample
            .received_each
            .iter()
            .map(|t| t.map(|t| (t - self.started).as_seconds_f64()))
            .collect();
        if let Some(reason) = skip {
            self.counts.not_estimated += 1;
            let mut row = LogRow::not_estimated(meta, &reason);
            row.received_s = received_s;
            return row;
        }
        match self
            .tracker
            .estimate(&self.estimator, &input_mm, &self.slack)
        {
            Ok(e) => {
                let mut row = LogRow::from_estimate(meta, e, e.elapsed);
                if e.converged() {
                    self.last_estimated = row.values.is_some();
                }
                row.received_s = received_s;
                row
            }
            Err(err) => {
                self.counts.refused += u64::from(counted);
                let mut row = LogRow::refused(meta, &err.to_string());
                row.received_s = received_s;
                row
            }
        }
    }

    /// Why a sample without the readings of channels `missing` (0-based) is not estimated.
    fn missing_reason(&self, missing: &[usize]) -> String {
        let names: Vec<String> = missing
            .iter()
            .map(|&j| {
                self.units
                    .kinds()
                    .get(j)
                    .map_or_else(|| format!("reading {}", j + 1), |k| k.name())
            })
            .collect();
        format!(
            "no reading of {}: its gauge is out (unplugged or not answering)",
            names.join(", ")
        )
    }
}
