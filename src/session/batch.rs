//! Batch re-estimation of a CSV file (`cablescope estimate --input in.csv --output out.csv`,
//! and `replay --headless`).
//!
//! The input needs a header with `d1..dN` (mm). The output has the session log's one column
//! order (`Columns::header`), then any other input columns in their input order. What the
//! input said of a reading is kept (timestamp, elapsed_s, device_t_s, source, note, d*,
//! applied_T*, and each reading's reception time `t_d*_s` when the input has them all); the
//! result columns are the new estimate's; `profile` is the profile used. A
//! file of another robot is refused as a whole: its `profile` cells and its number of `d` and
//! `T` columns must be the profile's. Rows are warm-started along the file.
//!
//! Parsing goes line by line, so a broken row never takes later ones with it: a line with an
//! unbalanced quote is reported (with its file line number) and the next line is read as the
//! next row; a cell that is not UTF-8 text is reported as such (copied with U+FFFD; a `d` cell
//! that is not text makes its row refused). Every message names the file line.

use super::cells::{LineSplitter, LineWriter, write_line};
use super::input::{CsvError, read_line, skip_lf, too_long_message};
use super::reading::Units;
use super::row::{
    Cells, Columns, LogRow, RowMeta, SlackMode, is_filter_column, is_reception_column,
    reception_column,
};
use crate::estimate::{
    Estimate, Estimator, FilterSettings, Filtered, Quality, SlackChoice, TensionFilter, Tracker,
};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::time::Instant;
use time::OffsetDateTime;

/// Why a batch could not run at all.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The input cannot be read, or is refused as a whole (another robot, no `d` columns).
    #[error("input: {0}")]
    Input(#[from] CsvError),
    /// The output cannot be written.
    #[error("output: {0}")]
    Output(std::io::Error),
    /// A row cannot be recorded (a cell the log cannot hold).
    #[error("output: {0}")]
    Record(#[from] super::row::LogError),
}

/// Why a batch row has no estimate: the reason its output row and the summary give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum RowProblem {
    /// A reading's cell is not UTF-8.
    #[error("{0} is not UTF-8 text")]
    NotText(String),
    /// A reading's cell is empty.
    #[error("{0} is empty")]
    Empty(String),
    /// A reading's cell is not a finite number.
    #[error("{name} = '{text}' is not a number")]
    NotANumber {
        /// The reading's column.
        name: String,
        /// Its text.
        text: String,
    },
    /// The line is longer than a row may be \[bytes\].
    #[error("{}", too_long_message(*.0))]
    TooLong(u64),
    /// A quote opened and never closed.
    #[error("unbalanced quote: the row is skipped and the next line read as the next row")]
    UnbalancedQuote,
    /// The row names another robot.
    #[error("a row of profile {row}, not {profile}")]
    OtherProfile {
        /// The row's profile.
        row: String,
        /// The batch's.
        profile: String,
    },
    /// The estimator refused the readings.
    #[error("{0}")]
    Refused(crate::estimate::EstimateError),
}

/// Errors of the estimates against the applied tensions, per actuating cable \[N\].
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedErrors {
    /// Rows with every applied tension given and a fit.
    pub rows: usize,
    /// Mean |estimate - applied| per cable \[N\].
    pub mean_abs_n: Vec<f64>,
    /// Largest |estimate - applied| per cable \[N\].
    pub max_abs_n: Vec<f64>,
    /// RMS of estimate - applied per cable \[N\].
    pub rms_n: Vec<f64>,
    /// Rows where a cable with applied tension > 0 was taken as slack.
    pub driven_as_slack: usize,
}

/// What a batch did.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchSummary {
    /// Rows read (blank lines not counted), bad ones included.
    pub rows: usize,
    /// Rows `converged`: the fit passed the fit test, or could not be tested (`dof = 0`).
    pub converged: usize,
    /// Rows with a poor fit.
    pub poor: usize,
    /// Rows the estimator could not fit.
    pub failed: usize,
    /// Rows that could not be read or were refused as input: (file line number, reason).
    pub bad_rows: Vec<(usize, String)>,
    /// Rows that were estimated but had a cell to report (not UTF-8 text): (line, what).
    pub notes: Vec<(usize, String)>,
    /// Errors against the applied tensions, when rows gave them.
    pub applied: Option<AppliedErrors>,
    /// Wall time of the batch \[s\].
    pub seconds: f64,
}

/// Columns a batch copies from its input: what the input said of each reading (a replay in
/// the app keeps the same, `super::recorded`).
pub(super) fn copied_from_input(name: &str) -> bool {
    matches!(
        name,
        "timestamp" | "elapsed_s" | "device_t_s" | "source" | "note"
    ) || ["d", "a", "f", "applied_T"]
        .iter()
        .any(|prefix| numbered(name, prefix).is_some())
        || matches!(name, "tracker_x_mm" | "tracker_y_mm" | "tracker_z_mm")
        || is_reception_column(name)
}

/// `d12` with prefix `d` -> Some(12).
fn numbered(name: &str, prefix: &str) -> Option<usize> {
    let rest = name.strip_prefix(prefix)?;
    if rest.is_empty() || !rest.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    rest.parse().ok()
}

/// The count of columns `prefix1..` a header has (by name).
fn count_numbered(header: &[String], prefix: &str) -> usize {
    header
        .iter()
        .filter(|h| numbered(h, prefix).is_some())
        .count()
}

/// Whether a line's quotes are balanced (CSV quotes come in pairs, `""` included).
pub(super) fn quotes_balanced(line: &[u8]) -> bool {
    line.iter().filter(|&&b| b == b'"').count() % 2 == 0
}

/// The cells of one CSV line (quotes balanced), trimmed, as bytes.
fn split_line(line: &[u8]) -> Vec<Vec<u8>> {
    LineSplitter::new().cells(line)
}

/// The lines of a CSV input one at a time, numbered from 1, without their line ends (LF,
/// CR LF or CR), into a buffer the caller reuses: a file is never held whole, nor a line
/// longer than [`super::input::MAX_LINE_BYTES`] (see [`Lines::too_long`]).
pub(super) struct Lines<R> {
    reader: R,
    number: usize,
    /// Bytes read so far, line ends included.
    bytes: u64,
    /// The last line's length when it was over the bound.
    too_long: Option<u64>,
}

impl<R: BufRead> Lines<R> {
    pub(super) fn new(reader: R) -> Self {
        Lines {
            reader,
            number: 0,
            bytes: 0,
            too_long: None,
        }
    }

    /// Reads the next line into `line` and returns its number; None at the end of the input.
    pub(super) fn next_into(&mut self, line: &mut Vec<u8>) -> std::io::Result<Option<usize>> {
        let Some(read) = read_line(&mut self.reader, line)? else {
            line.clear();
            self.too_long = None;
            return Ok(None);
        };
        self.bytes += read.consumed;
        if read.ended_by_cr {
            // A file: looking at the next byte never waits.
            self.bytes += skip_lf(&mut self.reader)?;
        }
        self.number += 1;
        self.too_long = read.too_long;
        Ok(Some(self.number))
    }

    /// The length of the line last read when it was longer than the bound (only
    /// its start is in the buffer): a bad line.
    pub(super) fn too_long(&self) -> Option<u64> {
        self.too_long
    }

    /// Bytes read so far, line ends included: the offset of the next line.
    pub(super) fn bytes(&self) -> u64 {
        self.bytes
    }
}

/// Drops a line's end (`\n`, `\r\n`, stray `\r`).
pub(super) fn trim_line_end(line: &mut Vec<u8>) {
    while line.last().is_some_and(|&b| b == b'\n' || b == b'\r') {
        line.pop();
    }
}

/// Whether a line is blank (no row: skipped, not counted).
pub(super) fn blank(line: &[u8]) -> bool {
    line.iter().all(u8::is_ascii_whitespace)
}

/// What a first pass over a batch input finds before any row is estimated.
struct Survey {
    header: Vec<String>,
    /// The robot the rows name: the first non-empty `profile` cell.
    file_profile: Option<String>,
    /// Rows (non-blank lines after the header).
    rows: usize,
    /// The input's length [bytes] as surveyed: the second pass reads no further.
    bytes: u64,
}

/// Reads the whole input once, holding one line at a time.
fn survey(input: impl Read) -> Result<Survey, CsvError> {
    let mut lines = Lines::new(BufReader::new(input));
    let mut line = Vec::new();
    if lines.next_into(&mut line)?.is_none() {
        return Err(CsvError::Content("the file is empty (no header)".into()));
    }
    if let Some(length) = lines.too_long() {
        return Err(CsvError::Content(format!(
            "line 1 (the header): {}",
            too_long_message(length)
        )));
    }
    let header = header_of(&line)?;
    let profile_col = header.iter().position(|h| h == "profile");
    let mut file_profile = None;
    let mut rows = 0;
    while lines.next_into(&mut line)?.is_some() {
        if blank(&line) {
            continue;
        }
        rows += 1;
        if file_profile.is_none()
            && lines.too_long().is_none()
            && let Some(col) = profile_col
            && quotes_balanced(&line)
        {
            let cells = split_line(&line);
            file_profile = cells
                .get(col)
                .and_then(|c| std::str::from_utf8(c).ok())
                .map(|c| c.trim().to_string())
                .filter(|c| !c.is_empty());
        }
    }
    Ok(Survey {
        header,
        file_profile,
        rows,
        bytes: lines.bytes(),
    })
}

/// The header of a CSV input: its names (errors name line 1).
pub(super) fn header_of(line: &[u8]) -> Result<Vec<String>, CsvError> {
    if !quotes_balanced(line) {
        return Err(CsvError::Content(
            "line 1 (the header): unbalanced quote".into(),
        ));
    }
    split_line(line)
        .into_iter()
        .enumerate()
        .map(|(i, cell)| {
            String::from_utf8(cell).map_err(|_| {
                CsvError::Content(format!(
                    "line 1 (the header): column {} is not UTF-8 text",
                    i + 1
                ))
            })
        })
        .collect()
}

/// The `profile` a CSV file's rows name (the first non-empty cell), if it has that column.
pub fn profile_named_in(path: &Path) -> Option<String> {
    let file = super::input::open_input(path).ok()?;
    let mut lines = Lines::new(BufReader::new(file));
    let mut line = Vec::new();
    lines.next_into(&mut line).ok()??;
    if lines.too_long().is_some() {
        return None;
    }
    let header = header_of(&line).ok()?;
    let col = header.iter().position(|h| h == "profile")?;
    for _ in 0..1000 {
        lines.next_into(&mut line).ok()??;
        if lines.too_long().is_some() || !quotes_balanced(&line) {
            continue;
        }
        let cells = split_line(&line);
        if let Some(name) = cells.get(col).and_then(|c| std::str::from_utf8(c).ok())
            && !name.trim().is_empty()
        {
            return Some(name.trim().to_string());
        }
    }
    None
}

/// Why a file without column `name` cannot be read with profile `profile`: a sensing cable's
/// column, or a reading of another channel the profile declares (an encoder, a load cell, the
/// tracker), which a log written without that channel does not have.
pub(super) fn missing_reading(name: &str, profile: &str, sensing: usize) -> String {
    let profile = if profile.is_empty() {
        "the profile".to_string()
    } else {
        format!("the profile {profile}")
    };
    if name.starts_with('d') {
        format!("the header has no column {name} ({profile} has {sensing} sensing cables)")
    } else {
        format!(
            "the header has no column {name}, a reading {profile} declares (a log \
             recorded without that sensor needs a profile without it)"
        )
    }
}

/// Refuses a file whose robot is not the profile's: its `d`/`T` column counts or its rows'
/// `profile` name.
fn check_robot(
    header: &[String],
    file_profile: Option<&str>,
    profile: &str,
    columns: &Columns,
) -> Result<(), CsvError> {
    let (d, t) = (count_numbered(header, "d"), count_numbered(header, "T"));
    let counts_differ = d != columns.sensing() || (t != 0 && t != columns.actuating);
    let name_differs = file_profile.is_some_and(|p| p != profile);
    if !counts_differ && !name_differs {
        return Ok(());
    }
    let robot = match file_profile {
        Some(p) => format!("profile {p}, "),
        None => String::new(),
    };
    Err(CsvError::Content(format!(
        "the file is of another robot ({robot}{d} d columns, {t} T columns) than the profile \
         {profile} ({} sensing, {} actuating cables): give the file's profile with --profile",
        columns.sensing(),
        columns.actuating
    )))
}

/// Runs the batch. The `d1..dN` cells are readings in mm as recorded; `units` corrects them
/// for the profile's gains and offsets before the estimate (the output keeps them as read).
/// `progress(done, total)` is called after every row. Nothing is written to `output` when the
/// input is refused as a whole.
///
/// The input is read twice, one line at a time (memory does not grow with its length): once
/// for the header, the robot its rows name and their count, then from where it started, as
/// far as the first pass read, for the rows. A read error in the second pass is an input
/// error after some rows were written.
///
/// With `extras.filter`, the rows are filtered over time in file order (docs/model.md,
/// "Filtering a stream over time") at each row's `device_t_s`, else its `elapsed_s`; an input
/// with neither column is refused, and a row without a time or a fit restarts the filter.
/// With `extras.feed`, every row goes to the live feed as it is made.
pub fn run_batch<R: Read + Seek, W: Write>(
    estimator: &Estimator,
    units: &Units,
    slack: &SlackChoice,
    extras: BatchExtras,
    input: R,
    output: W,
    mut progress: impl FnMut(usize, usize),
) -> Result<BatchSummary, BatchError> {
    let started = Instant::now();
    let BatchExtras { filter, mut feed } = extras;
    let robot = estimator.robot();
    let columns = Columns::for_robot(robot).with_filter(filter.is_some());
    let mut input = input;
    let in_err = |e: std::io::Error| BatchError::Input(CsvError::Read(e));
    let start = input.stream_position().map_err(in_err)?;
    let Survey {
        header,
        file_profile,
        rows: total,
        bytes,
    } = survey(&mut input)?;
    input.seek(SeekFrom::Start(start)).map_err(in_err)?;
    // A log of a gauge per channel keeps each reading's reception time where the log had it.
    let received = columns
        .readings
        .iter()
        .all(|&k| header.contains(&reception_column(k)));
    let columns = columns.with_received(received);
    let mut lines = Lines::new(BufReader::new(input.take(bytes)));
    let mut line = Vec::new();
    // The header again.
    lines.next_into(&mut line).map_err(in_err)?;
    let index = |name: &str| header.iter().position(|h| h == name);
    let profile_col = index("profile");
    let d_names = columns.reading_names();
    let d_idx: Vec<usize> = d_names
        .iter()
        .map(|name| {
            index(name).ok_or_else(|| {
                BatchError::Input(CsvError::Content(missing_reading(
                    name,
                    &robot.name,
                    columns.sensing(),
                )))
            })
        })
        .collect::<Result<_, _>>()?;
    check_robot(&header, file_profile.as_deref(), &robot.name, &columns)?;
    let time_idx = [index("device_t_s"), index("elapsed_s")];
    if filter.is_some() && time_idx.iter().all(Option::is_none) {
        return Err(BatchError::Input(CsvError::Content(
            "the filter needs each row's time: the file has no device_t_s or elapsed_s column"
                .into(),
        )));
    }
    let mut tension_filter = filter.map(|f| TensionFilter::new(columns.actuating, f));
    let mut filtered = Filtered::default();
    let applied_idx: Vec<Option<usize>> = (1..=columns.actuating)
        .map(|j| index(&format!("applied_T{j}")))
        .collect();

    let log_header = columns.header();
    let mut out_header = log_header.clone();
    out_header.extend(
        header
            .iter()
            .filter(|h| !h.is_empty() && !log_header.contains(h) && !is_filter_column(h))
            .cloned(),
    );
    // Where each output column comes from: the input (Some(Some(index))), nowhere (an input
    // column the input does not have: Some(None)), or the new estimate (None).
    let source: Vec<Option<Option<usize>>> = out_header
        .iter()
        .enumerate()
        .map(|(k, name)| {
            if k >= log_header.len() || copied_from_input(name) {
                Some(index(name))
            } else {
                None
            }
        })
        .collect();
    let mut writer = output;
    let out_err = BatchError::Output;
    let mut line_writer = LineWriter::new();
    write_line(&mut line_writer, &mut writer, &out_header).map_err(out_err)?;

    let mut summary = BatchSummary {
        rows: total,
        converged: 0,
        poor: 0,
        failed: 0,
        bad_rows: Vec::new(),
        notes: Vec::new(),
        applied: None,
        seconds: 0.0,
    };
    let mut errs = ErrorAccumulator::new(columns.actuating);
    let mut tracker = Tracker::new();
    let slack_mode = SlackMode::of(slack);
    let mut splitter = LineSplitter::new();
    let mut produced = Cells::new();
    let applied_names: Vec<String> = (1..=columns.actuating)
        .map(|j| format!("applied_T{j}"))
        .collect();
    let mut done = 0;
    while let Some(line_no) = lines.next_into(&mut line).map_err(in_err)? {
        if blank(&line) {
            continue;
        }
        done += 1;
        let too_long = lines.too_long();
        let balanced = too_long.is_none() && quotes_balanced(&line);
        let raw = if balanced {
            splitter.cells(&line)
        } else {
            Vec::new()
        };
        let mut cells: Vec<String> = Vec::with_capacity(raw.len());
        let mut not_text: Vec<usize> = Vec::new();
        for (i, c) in raw.into_iter().enumerate() {
            match String::from_utf8(c) {
                Ok(t) => cells.push(t),
                Err(e) => {
                    not_text.push(i);
                    cells.push(String::from_utf8_lossy(e.as_bytes()).into_owned());
                }
            }
        }
        let cell_name = |i: usize| {
            header
                .get(i)
                .map_or_else(|| format!("column {}", i + 1), Clone::clone)
        };
        let number = |i: usize, name: &str| -> Result<f64, RowProblem> {
            if not_text.contains(&i) {
                return Err(RowProblem::NotText(name.to_string()));
            }
            let text = cells.get(i).map_or("", |c| c.trim());
            if text.is_empty() {
                return Err(RowProblem::Empty(name.to_string()));
            }
            text.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| RowProblem::NotANumber {
                    name: name.to_string(),
                    text: text.to_string(),
                })
        };
        let row_profile = profile_col
            .and_then(|c| cells.get(c))
            .map(|p| p.trim())
            .filter(|p| !p.is_empty());
        let measured: Result<Vec<f64>, RowProblem> = if let Some(length) = too_long {
            Err(RowProblem::TooLong(length))
        } else if !balanced {
            Err(RowProblem::UnbalancedQuote)
        } else if let Some(p) = row_profile.filter(|p| *p != robot.name) {
            Err(RowProblem::OtherProfile {
                row: p.to_string(),
                profile: robot.name.clone(),
            })
        } else {
            d_idx
                .iter()
                .zip(&d_names)
                .map(|(&k, name)| number(k, name))
                .collect()
        };
        for &i in &not_text {
            if !d_idx.contains(&i) {
                summary.notes.push((
                    line_no,
                    format!("{} is not UTF-8 text (copied with U+FFFD)", cell_name(i)),
                ));
            }
        }
        let applied: Vec<Option<f64>> = applied_idx
            .iter()
            .enumerate()
            .map(|(j, k)| k.and_then(|k| number(k, &applied_names[j]).ok()))
            .collect();
        let meta = |measured_mm: Vec<f64>| RowMeta {
            timestamp: OffsetDateTime::UNIX_EPOCH,
            elapsed_s: 0.0,
            device_t_s: None,
            slack_mode,
            source: String::new(),
            profile: robot.name.clone(),
            note: String::new(),
            measured_mm,
            applied_n: applied.clone(),
            model_error_mm: estimator.model_error_mm().to_vec(),
        };
        let outcome = measured.and_then(|m| {
            let t0 = Instant::now();
            tracker
                .estimate(estimator, &units.correct(&m), slack)
                .map(|e| (m, e, t0.elapsed()))
                .map_err(RowProblem::Refused)
        });
        let row_time =
            row_time_of(&cells, time_idx[0]).or_else(|| row_time_of(&cells, time_idx[1]));
        let row = match outcome {
            Ok((measured_mm, estimate, solve)) => {
                match &estimate.quality {
                    Quality::Good | Quality::Untested => summary.converged += 1,
                    Quality::Poor(_) => summary.poor += 1,
                    Quality::Failed(_) => summary.failed += 1,
                }
                let mut row = LogRow::from_estimate(meta(measured_mm), estimate, solve);
                if estimate.converged() {
                    errs.add(estimate, &applied);
                }
                if let Some(f) = &mut tension_filter {
                    match row_time.filter(|_| row.values.is_some()) {
                        Some(t_s) => row.filtered = f.update_row(t_s, estimate, &mut filtered),
                        None => f.reset(),
                    }
                }
                row
            }
            Err(reason) => {
                if let Some(f) = &mut tension_filter {
                    f.reset();
                }
                let reason = reason.to_string();
                summary.bad_rows.push((line_no, reason.clone()));
                LogRow::refused(
                    meta(vec![f64::NAN; columns.readings.len()]),
                    &format!("line {line_no}: {reason}"),
                )
            }
        };
        row.record_into(&columns, &mut produced)?;
        if let Some(feed) = feed.as_deref_mut() {
            // The row as written: its times are the input's (the new row keeps them).
            let mut sent = row.clone();
            sent.meta.elapsed_s = row_time_of(&cells, time_idx[1]).unwrap_or(0.0);
            sent.meta.device_t_s = row_time_of(&cells, time_idx[0]);
            let estimate = tracker
                .warm()
                .filter(|_| sent.values.is_some())
                .map(|e| (estimator, e));
            feed.send(&sent, estimate);
        }
        let out = source.iter().enumerate().map(|(k, from)| match from {
            Some(Some(i)) => cells.get(*i).map_or("", String::as_str),
            Some(None) => "",
            None => produced.get(k).unwrap_or(""),
        });
        write_line(&mut line_writer, &mut writer, out).map_err(out_err)?;
        progress(done, total.max(done));
    }
    writer.flush().map_err(out_err)?;
    summary.rows = done;
    summary.applied = errs.finish();
    summary.seconds = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// What a batch may do besides estimating: filter over time, send each row to a live feed.
#[derive(Default)]
pub struct BatchExtras<'a> {
    /// The filter over time, when it is to run.
    pub filter: Option<FilterSettings>,
    /// The live feed every row goes to, when there is one.
    pub feed: Option<&'a mut super::feed::Feed>,
}

/// The number in cell `k` of a row, when there is one.
fn row_time_of(cells: &[String], k: Option<usize>) -> Option<f64> {
    k.and_then(|k| cells.get(k)?.trim().parse::<f64>().ok())
        .filter(|t| t.is_finite())
}

/// Running sums of the tension errors against the applied tensions.
struct ErrorAccumulator {
    rows: usize,
    sum_abs: Vec<f64>,
    max_abs: Vec<f64>,
    sum_sq: Vec<f64>,
    driven_as_slack: usize,
}

impl ErrorAccumulator {
    fn new(r: usize) -> Self {
        ErrorAccumulator {
            rows: 0,
            sum_abs: vec![0.0; r],
            max_abs: vec![0.0; r],
            sum_sq: vec![0.0; r],
            driven_as_slack: 0,
        }
    }

    fn add(&mut self, e: &Estimate, applied: &[Option<f64>]) {
        let Some(applied): Option<Vec<f64>> = applied.iter().copied().collect() else {
            return;
        };
        self.rows += 1;
        for (j, (t, a)) in e.tensions_n.iter().zip(&applied).enumerate() {
            let err = (t - a).abs();
            self.sum_abs[j] += err;
            self.max_abs[j] = self.max_abs[j].max(err);
            self.sum_sq[j] += err * err;
        }
        if e.slack.iter().any(|&s| applied[s] > 0.0) {
            self.driven_as_slack += 1;
        }
    }

    fn finish(self) -> Option<AppliedErrors> {
        if self.rows == 0 {
            return None;
        }
        let n = self.rows as f64;
        Some(AppliedErrors {
            rows: self.rows,
            mean_abs_n: self.sum_abs.iter().map(|s| s / n).collect(),
            max_abs_n: self.max_abs,
            rms_n: self.sum_sq.iter().map(|s| (s / n).sqrt()).collect(),
            driven_as_slack: self.driven_as_slack,
        })
    }
}
