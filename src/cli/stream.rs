//! `cablescope stream`: a source thread feeds the estimator (warm-started, slack found
//! automatically) and every sample becomes a row of the session log (written in batches, one
//! disk sync each); bad lines go to the errors log; a status line a second on stderr;
//! SIGINT/SIGTERM end it cleanly.

use super::globals::Globals;
use super::{profile, stop_on_signals};
use crate::model::Profile;
use crate::session::console::note;
use crate::session::{
    Columns, ErrorsLog, Feed, FeedCounts, FeedTarget, LogRow, MAX_LAG, Pipeline, SessionLog,
    StreamCounts, TareKind,
};
use crate::stream::demo::DEFAULT_RATE;
use crate::stream::ports::describe_all;
use crate::stream::settings::{Remember, settings_path};
use crate::stream::{SourceEvent, SourceHandle, SourceSpec};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// `cablescope stream`: estimate and log a live stream with no UI. The source (`--port` or
/// `--demo`, with `--baud` or `--rate`), `--profile` and `--log-dir` are the app's options,
/// taken here too.
#[derive(Debug, Clone, clap::Args)]
pub struct StreamArgs {
    /// The robot, the log folder and the source.
    #[command(flatten)]
    pub app: Globals,
    /// Stop after this many samples.
    #[arg(long, conflicts_with = "duration", allow_negative_numbers = true)]
    pub samples: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, allow_negative_numbers = true, value_parser = super::globals::parse_positive)]
    pub duration: Option<f64>,
    /// Take the first reading as the robot hanging unloaded (it stands for the model's
    /// zero-tension displacement).
    #[arg(long, conflicts_with = "tare_straight")]
    pub tare: bool,
    /// Take the first reading as the robot held straight (it stands for zero).
    #[arg(long)]
    pub tare_straight: bool,
    /// Send every row as it is made, one JSON object each (the keys of estimate --json): to
    /// udp://HOST:PORT, or - for JSON lines on stdout. A slow or absent receiver loses feed
    /// objects, counted at the end, never rows of the log.
    #[arg(long)]
    pub emit: Option<String>,
    /// The port's device: its format and, with a gauge per channel, the largest skew.
    #[command(flatten)]
    pub device: super::device_args::DeviceArgs,
    /// The noise, model error and driven cables of the fit.
    #[command(flatten)]
    pub fit: super::fit_args::FitArgs,
}

/// `cablescope stream`.
pub fn run(g: &Globals, args: &StreamArgs) -> Result<(), String> {
    let mut profile = profile(g.profile_or_default())?;
    // Checked whatever the source, so that a bad value is named before anything else.
    let options = args.device.port_options(g.baud)?;
    let source = match (g.port.first(), g.demo) {
        (Some(_), true) => return Err("give either --port or --demo, not both".into()),
        (None, false) => return Err("give the source: --port PATH or --demo".into()),
        (Some(_), false) if g.rate.is_some() => {
            return Err("--rate is the rate of --demo; a port streams at its own rate".into());
        }
        (Some(_), false) => args.device.port_source(&options, &g.port, &profile)?,
        (None, true) => {
            if g.baud.is_some() {
                return Err("--baud is the baud rate of --port, not of --demo".into());
            }
            if let Some(flag) = args.device.port_options_given().first() {
                return Err(format!("{flag} is of --port, not of --demo"));
            }
            SourceSpec::Demo {
                rate_hz: g.rate.unwrap_or(DEFAULT_RATE),
                seed: 1,
            }
        }
    };
    source.check()?;
    if args.duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
        return Err("--duration must be a positive number of seconds".into());
    }
    args.fit.apply_filter(&mut profile)?;
    let opts = StreamOptions {
        profile,
        source,
        log_dir: g.log_dir_or_default(),
        samples: args.samples,
        duration_s: args.duration,
        tare: match (args.tare, args.tare_straight) {
            (true, _) => Some(TareKind::Unloaded),
            (_, true) => Some(TareKind::Straight),
            _ => None,
        },
        status: true,
        estimator: args.fit.options()?,
        slack: args.fit.slack(None)?,
        emit: args.emit.as_deref().map(FeedTarget::parse).transpose()?,
        remember: settings_path(),
    };
    let summary = run_stream(&opts, &stop_on_signals()?)?;
    let incomplete = match summary.counts.incomplete {
        0 => String::new(),
        n => format!(", {n} without the reading of a gauge that was out"),
    };
    note(&format!(
        "cablescope: {} rows ({} not estimated in time{incomplete}, {} refused) in {:.1} s to {}; {} bad lines in {}",
        summary.counts.rows,
        summary
            .counts
            .not_estimated
            .saturating_sub(summary.counts.incomplete),
        summary.counts.refused,
        summary.seconds,
        summary.csv.display(),
        summary.counts.bad_lines,
        summary.errors_log.display()
    ));
    if let (Some(target), Some(feed)) = (&opts.emit, summary.feed) {
        note(&format!(
            "cablescope: feed to {}: {} sent, {} dropped",
            target.label(),
            feed.sent,
            feed.dropped
        ));
    }
    Ok(())
}

/// Rows written with one disk sync, at most, and the longest a batch is gathered.
const BATCH: usize = 500;
const BATCH_TIME: Duration = Duration::from_millis(50);

/// Events taken off the channel ahead of the one in hand, at most.
const LOOKAHEAD: usize = 4096;

/// What `cablescope stream` was asked to do.
#[derive(Debug, Clone)]
pub struct StreamOptions {
    /// The robot.
    pub profile: Profile,
    /// Where the samples come from.
    pub source: SourceSpec,
    /// The folder the session log and errors log are written to.
    pub log_dir: PathBuf,
    /// Stop after this many rows.
    pub samples: Option<u64>,
    /// Stop after this long (s).
    pub duration_s: Option<f64>,
    /// Tare on the first sample.
    pub tare: Option<TareKind>,
    /// Print the status line once a second.
    pub status: bool,
    /// The estimator's settings (`--noise-mm`, `--model-error-mm`).
    pub estimator: crate::estimate::EstimatorOptions,
    /// Automatic, or the driven cables of `--driven`.
    pub slack: crate::estimate::SlackChoice,
    /// Where `--emit` sends each row, when it was given.
    pub emit: Option<FeedTarget>,
    /// The settings file the ports are remembered in once they give a whole sample (None:
    /// not remembered).
    pub remember: Option<PathBuf>,
}

/// How a stream ended.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSummary {
    /// The session log written.
    pub csv: PathBuf,
    /// Its errors log.
    pub errors_log: PathBuf,
    /// What the stream counted.
    pub counts: StreamCounts,
    /// How long it ran \[s\].
    pub seconds: f64,
    /// How the feed went, when there was one.
    pub feed: Option<FeedCounts>,
}

/// Runs the stream until `--samples`, `--duration`, the source's end, or `stop` (set by
/// SIGINT/SIGTERM): the row in hand is finished and every sample already received is logged.
pub fn run_stream(opts: &StreamOptions, stop: &Arc<AtomicBool>) -> Result<StreamSummary, String> {
    let started = OffsetDateTime::now_utc();
    let clock = Instant::now();
    let label = opts.source.label();
    let mut pipeline =
        Pipeline::with_options(&opts.profile, &label, started, opts.estimator.clone())?;
    pipeline
        .estimator()
        .check_slack(&opts.slack)
        .map_err(|e| e.to_string())?;
    pipeline.set_slack(opts.slack.clone());
    if let Some(kind) = opts.tare {
        pipeline.request_tare(kind);
    }
    // A sample assembled from a gauge per channel keeps each reading's reception time.
    let columns = Columns::for_profile(&opts.profile)
        .with_received(matches!(opts.source, SourceSpec::Gauges { .. }));
    let mut log = SessionLog::create_with(&opts.log_dir, started, &opts.profile, columns)
        .map_err(|e| e.to_string())?;
    let mut errors = ErrorsLog::create(log.path()).map_err(|e| e.to_string())?;
    let mut feed = opts.emit.as_ref().map(Feed::open).transpose()?;
    let source = opts
        .source
        .spawn(&opts.profile)
        .map_err(|e| format!("cannot start the source {label}: {e}"))?;
    note(&format!("cablescope: logging to {}", log.path().display()));

    let mut pending: VecDeque<SourceEvent> = VecDeque::new();
    let mut status = StatusLine::new(opts.status);
    let limit_reached = |rows: u64| opts.samples.is_some_and(|n| rows >= n);
    let time_up = || {
        opts.duration_s
            .is_some_and(|s| clock.elapsed().as_secs_f64() >= s)
    };
    let mut ended = false;
    let mut remember = Remember::to(opts.remember.clone());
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
            if let SourceEvent::Sample { sample, .. } = &event
                && remember.waiting()
                && let Err(e) = remember.sample(sample, || Some(opts.source.clone()))
            {
                note(&format!("cablescope: {e}"));
            }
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
            ended = handle(
                &event,
                skip,
                &mut pipeline,
                &mut rows,
                &mut errors,
                feed.as_mut(),
            )?;
        }
        log.append_all(&rows).map_err(|e| e.to_string())?;
        rows.clear();
        status.tick(&pipeline, clock.elapsed().as_secs_f64(), &label, &source);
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
                feed.as_mut(),
            )?;
        }
        log.append_all(&rows).map_err(|e| e.to_string())?;
    }
    status.tick(&pipeline, f64::INFINITY, &label, &source);
    Ok(StreamSummary {
        csv: log.path().to_path_buf(),
        errors_log: errors.path().to_path_buf(),
        counts: pipeline.counts.clone(),
        seconds: clock.elapsed().as_secs_f64(),
        feed: feed.map(Feed::finish),
    })
}

/// Turns one event into a row for `rows` (or an errors-log line), sent to the feed as soon as
/// it is made; true when the source has ended.
fn handle(
    event: &SourceEvent,
    skip: Option<&str>,
    pipeline: &mut Pipeline,
    rows: &mut Vec<LogRow>,
    errors: &mut ErrorsLog,
    feed: Option<&mut Feed>,
) -> Result<bool, String> {
    match event {
        SourceEvent::Sample {
            received,
            sample,
            applied_n,
            ..
        } => {
            let row = pipeline.row(*received, sample, applied_n.as_deref(), skip);
            if let Some(feed) = feed {
                let estimate = pipeline
                    .estimate_of_last_row()
                    .map(|e| (pipeline.estimator(), e));
                feed.send(&row, estimate);
            }
            rows.push(row);
        }
        SourceEvent::BadLine {
            received,
            line_no,
            bytes,
            error,
            channel,
        } => {
            pipeline.counts.bad_lines += 1;
            let from = channel.map(|c| c.name());
            errors
                .write_from(
                    *received,
                    from.as_deref(),
                    *line_no,
                    &error.to_string(),
                    bytes,
                )
                .map_err(|e| format!("{}: {e}", errors.path().display()))?;
        }
        SourceEvent::Connected(what) => note(&format!("cablescope: {what}: connected")),
        SourceEvent::Disconnected(why) => {
            pipeline.counts.disconnects += 1;
            note(&format!("cablescope: disconnected: {why}"));
        }
        // Nothing sends commands to the ports of a stream with no UI.
        SourceEvent::Command { .. } => {}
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

    /// Prints when a second has passed (and once more at the end, `now_s` infinite), with
    /// what each port of a gauge per channel is doing.
    fn tick(&mut self, pipeline: &Pipeline, now_s: f64, label: &str, source: &SourceHandle) {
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
        let ports = source
            .ports()
            .map_or_else(String::new, |p| format!("; ports {}", describe_all(&p)));
        note(&format!(
            "{label}: {} samples{}, {} bad lines, {} not estimated, {} refused, T = {tensions} N{ports}",
            c.rows,
            if final_line {
                " (end)".to_string()
            } else {
                format!(" ({rate:.0}/s)")
            },
            c.bad_lines,
            c.not_estimated,
            c.refused,
        ));
        if !final_line {
            self.last_rows = c.rows;
            self.last_s = now_s;
            self.next_s = now_s.floor() + 1.0;
        }
    }
}
