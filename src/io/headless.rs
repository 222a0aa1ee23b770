//! The headless `stream` command: a source thread feeds the estimator (warm-started, slack
//! found automatically) and every sample becomes a row of the session log (written in
//! batches, one disk sync each); bad lines go to the errors log; a status line a second on
//! stderr; SIGINT/SIGTERM end it cleanly.

use crate::estimate::{Estimate, Estimator, EstimatorOptions, SlackChoice};
use crate::io::demo::{DemoGenerator, spawn_demo};
use crate::io::errors_log::ErrorsLog;
use crate::io::protocol::{Sample, Tare, TareKind, Units};
use crate::io::serial::spawn_serial;
use crate::io::source::{SourceEvent, SourceHandle};
use crate::io::{LogRow, RowMeta, SessionLog};
use crate::model::{Profile, Robot};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// A sample waiting longer than this while newer ones are queued is logged as not estimated.
pub const MAX_LAG: Duration = Duration::from_millis(250);

/// Rows written with one disk sync, at most, and the longest a batch is gathered.
const BATCH: usize = 500;
const BATCH_TIME: Duration = Duration::from_millis(50);

/// Events taken off the channel ahead of the one in hand, at most.
const LOOKAHEAD: usize = 4096;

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

/// What `cablescope stream` was asked to do.
#[derive(Debug, Clone)]
pub struct StreamOptions {
    pub profile: Profile,
    pub source: SourceSpec,
    pub log_dir: PathBuf,
    /// Stop after this many rows.
    pub samples: Option<u64>,
    /// Stop after this long [s].
    pub duration_s: Option<f64>,
    /// Tare on the first sample.
    pub tare: Option<TareKind>,
    /// Print the status line once a second.
    pub status: bool,
}

/// Running counts of a stream.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamCounts {
    /// Rows logged (estimated or not).
    pub rows: u64,
    /// Rows logged as not estimated (the estimator was behind, or the input was refused).
    pub not_estimated: u64,
    pub bad_lines: u64,
    pub disconnects: u64,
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
    warm: Option<Estimate>,
    /// The slack cables: automatic unless the operator fixed them.
    slack: SlackChoice,
    pub counts: StreamCounts,
}

impl Pipeline {
    pub fn new(
        profile: &Profile,
        source: &str,
        started: OffsetDateTime,
    ) -> Result<Pipeline, String> {
        let estimator = Estimator::new(Robot::from_profile(profile), EstimatorOptions::default())
            .map_err(|e| e.to_string())?;
        let rest_mm = estimator.rest().eval.sensing_mm();
        Ok(Pipeline {
            estimator,
            units: Units::for_profile(profile),
            profile_name: profile.name.clone(),
            source: source.to_string(),
            started,
            rest_mm,
            tare_request: None,
            tare: None,
            warm: None,
            slack: SlackChoice::Auto,
            counts: StreamCounts::default(),
        })
    }

    /// Estimates the following samples with these slack cables.
    pub fn set_slack(&mut self, slack: SlackChoice) {
        self.slack = slack;
    }

    /// The source sends mm already (a replay): no counts conversion.
    pub fn readings_in_mm(&mut self) {
        self.units = Units::mm(self.units.channels());
    }

    /// The next sample becomes the zero.
    pub fn request_tare(&mut self, kind: TareKind) {
        self.tare_request = Some(kind);
    }

    pub fn tare(&self) -> Option<&Tare> {
        self.tare.as_ref()
    }

    /// The last estimate that found a fit.
    pub fn last(&self) -> Option<&Estimate> {
        self.warm.as_ref()
    }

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
        let reading_mm = self.units.to_mm(&sample.values);
        let mut note = String::new();
        if let Some(kind) = self.tare_request.take() {
            let tare = Tare::new(kind, &reading_mm, &self.rest_mm);
            note = tare.note();
            self.tare = Some(tare);
        }
        let measured_mm = match &self.tare {
            Some(t) => t.apply(&reading_mm),
            None => reading_mm,
        };
        let actuating = self.estimator.robot().actuating.len();
        let meta = RowMeta {
            timestamp: received,
            elapsed_s: (received - self.started).as_seconds_f64(),
            source: self.source.clone(),
            profile: self.profile_name.clone(),
            note,
            applied_n: match applied_n {
                Some(a) if a.len() == actuating => a.iter().map(|&t| Some(t)).collect(),
                _ => vec![None; actuating],
            },
            measured_mm,
        };
        self.counts.rows += 1;
        if let Some(reason) = skip {
            self.counts.not_estimated += 1;
            return LogRow::not_estimated(meta, reason);
        }
        match self
            .estimator
            .estimate(&meta.measured_mm, &self.slack, self.warm.as_ref())
        {
            Ok(e) => {
                let row = LogRow::from_estimate(meta, &e, e.elapsed);
                if e.converged {
                    self.warm = Some(e);
                }
                row
            }
            Err(err) => {
                self.counts.not_estimated += 1;
                LogRow::not_estimated(meta, &format!("refused: {err}"))
            }
        }
    }
}

/// How a stream ended.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSummary {
    pub csv: PathBuf,
    pub errors_log: PathBuf,
    pub counts: StreamCounts,
    pub seconds: f64,
}

/// Runs the stream until `--samples`, `--duration`, the source's end, or `stop` (set by
/// SIGINT/SIGTERM): the row in hand is finished and every sample already received is logged.
pub fn run_stream(opts: &StreamOptions, stop: &Arc<AtomicBool>) -> Result<StreamSummary, String> {
    let started = OffsetDateTime::now_utc();
    let clock = Instant::now();
    let label = opts.source.label();
    let mut pipeline = Pipeline::new(&opts.profile, &label, started)?;
    if let Some(kind) = opts.tare {
        pipeline.request_tare(kind);
    }
    let mut log =
        SessionLog::create(&opts.log_dir, started, &opts.profile).map_err(|e| e.to_string())?;
    let mut errors = ErrorsLog::create(log.path()).map_err(|e| e.to_string())?;
    let source = opts
        .source
        .spawn(&opts.profile)
        .map_err(|e| format!("cannot start the source {label}: {e}"))?;
    eprintln!("cablescope: logging to {}", log.path().display());

    let mut pending: VecDeque<SourceEvent> = VecDeque::new();
    let mut status = StatusLine::new(opts.status);
    let limit_reached = |rows: u64| opts.samples.is_some_and(|n| rows >= n);
    let time_up = || {
        opts.duration_s
            .is_some_and(|s| clock.elapsed().as_secs_f64() >= s)
    };
    let mut ended = false;
    let mut rows: Vec<LogRow> = Vec::with_capacity(BATCH);
    while !ended
        && !stop.load(Ordering::Relaxed)
        && !limit_reached(pipeline.counts.rows)
        && !time_up()
    {
        if pending.is_empty() {
            match source.events().recv_timeout(Duration::from_millis(100)) {
                Ok(e) => pending.push_back(e),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => ended = true,
            }
        }
        while pending.len() < LOOKAHEAD {
            match source.events().try_recv() {
                Ok(e) => pending.push_back(e),
                Err(_) => break,
            }
        }
        // One batch: what is queued (up to BATCH rows or BATCH_TIME), one disk sync for all.
        let batch_started = Instant::now();
        while rows.len() < BATCH
            && batch_started.elapsed() < BATCH_TIME
            && !ended
            && !limit_reached(pipeline.counts.rows)
        {
            let Some(event) = pending.pop_front() else {
                break;
            };
            let behind = |received: OffsetDateTime| {
                let lag = OffsetDateTime::now_utc() - received;
                lag > MAX_LAG
                    && pending
                        .iter()
                        .any(|e| matches!(e, SourceEvent::Sample { .. }))
            };
            let skip = match &event {
                SourceEvent::Sample { received, .. } if behind(*received) => {
                    Some("the estimator was behind the stream")
                }
                _ => None,
            };
            ended = handle(&event, skip, &mut pipeline, &mut rows, &mut errors)?;
        }
        log.append_all(&rows).map_err(|e| e.to_string())?;
        rows.clear();
        status.tick(&pipeline, clock.elapsed().as_secs_f64(), &label);
    }
    source.stop();
    // A stop by signal: what was received is still logged, not estimated (no silent drop).
    if stop.load(Ordering::Relaxed) {
        pending.extend(source.events().try_iter());
        for event in pending.drain(..) {
            handle(
                &event,
                Some("the logger was stopped"),
                &mut pipeline,
                &mut rows,
                &mut errors,
            )?;
        }
        log.append_all(&rows).map_err(|e| e.to_string())?;
    }
    status.tick(&pipeline, f64::INFINITY, &label);
    Ok(StreamSummary {
        csv: log.path().to_path_buf(),
        errors_log: errors.path().to_path_buf(),
        counts: pipeline.counts.clone(),
        seconds: clock.elapsed().as_secs_f64(),
    })
}

/// Turns one event into a row for `rows` (or an errors-log line); true when the source has
/// ended.
fn handle(
    event: &SourceEvent,
    skip: Option<&str>,
    pipeline: &mut Pipeline,
    rows: &mut Vec<LogRow>,
    errors: &mut ErrorsLog,
) -> Result<bool, String> {
    match event {
        SourceEvent::Sample {
            received,
            sample,
            applied_n,
            ..
        } => {
            rows.push(pipeline.row(*received, sample, applied_n.as_deref(), skip));
        }
        SourceEvent::BadLine {
            received,
            line_no,
            bytes,
            error,
        } => {
            pipeline.counts.bad_lines += 1;
            errors
                .write(*received, *line_no, &error.to_string(), bytes)
                .map_err(|e| format!("{}: {e}", errors.path().display()))?;
        }
        SourceEvent::Connected(what) => eprintln!("cablescope: {what}: connected"),
        SourceEvent::Disconnected(why) => {
            pipeline.counts.disconnects += 1;
            eprintln!("cablescope: disconnected: {why}");
        }
        SourceEvent::Ended => return Ok(true),
    }
    Ok(false)
}

/// The once-a-second status line on stderr.
struct StatusLine {
    enabled: bool,
    next_s: f64,
    last_rows: u64,
    last_s: f64,
}

impl StatusLine {
    fn new(enabled: bool) -> StatusLine {
        StatusLine {
            enabled,
            next_s: 1.0,
            last_rows: 0,
            last_s: 0.0,
        }
    }

    /// Prints when a second has passed (and once more at the end, `now_s` infinite).
    fn tick(&mut self, pipeline: &Pipeline, now_s: f64, label: &str) {
        if !self.enabled || now_s < self.next_s {
            return;
        }
        let c = &pipeline.counts;
        let final_line = !now_s.is_finite();
        let rate = if final_line {
            0.0
        } else {
            (c.rows - self.last_rows) as f64 / (now_s - self.last_s).max(1e-9)
        };
        let tensions = pipeline.last().map_or_else(
            || "-".to_string(),
            |e| {
                e.tensions_n
                    .iter()
                    .map(|t| format!("{t:.3}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            },
        );
        eprintln!(
            "{label}: {} samples{}, {} bad lines, {} not estimated, T = {tensions} N",
            c.rows,
            if final_line {
                " (end)".to_string()
            } else {
                format!(" ({rate:.0}/s)")
            },
            c.bad_lines,
            c.not_estimated,
        );
        if !final_line {
            self.last_rows = c.rows;
            self.last_s = now_s;
            self.next_s = now_s.floor() + 1.0;
        }
    }
}
