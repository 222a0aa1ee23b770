//! Batch re-estimation of a CSV file (`cablescope estimate --input in.csv --output out.csv`).
//!
//! The input needs a header with `d1..dN` (mm); every other column is copied through. A session
//! log of the app is a valid input: its result columns are replaced by the new ones. Rows are
//! warm-started along the file. A bad row is reported with its row number and written with
//! `converged=false` and the reason; the batch goes on.

use super::reading::Units;
use super::row::{Columns, LogRow, RowMeta};
use crate::estimate::{Estimate, Estimator, Quality, SlackChoice};
use std::io::{Read, Write};
use std::time::Instant;
use time::OffsetDateTime;

/// Why a batch could not run at all.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("input: {0}")]
    Input(String),
    #[error("output: {0}")]
    Output(String),
}

/// Errors of the estimates against the applied tensions, per actuating cable [N].
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedErrors {
    /// Rows with every applied tension given and a fit.
    pub rows: usize,
    pub mean_abs_n: Vec<f64>,
    pub max_abs_n: Vec<f64>,
    pub rms_n: Vec<f64>,
    /// Rows where a cable with applied tension > 0 was taken as slack.
    pub driven_as_slack: usize,
}

/// What a batch did.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchSummary {
    pub rows: usize,
    pub converged: usize,
    pub poor: usize,
    /// Rows the estimator could not fit.
    pub failed: usize,
    /// Rows that could not be read or were refused as input: (row number, 1-based, reason).
    pub bad_rows: Vec<(usize, String)>,
    pub applied: Option<AppliedErrors>,
    pub seconds: f64,
}

/// The result columns a batch writes (a session log's result columns, plus `converged` and
/// `reason`).
fn result_columns(c: &Columns) -> Vec<String> {
    let mut v: Vec<String> = (1..=c.actuating).map(|j| format!("T{j}")).collect();
    v.extend((1..=c.actuating).map(|j| format!("T{j}_sd")));
    v.extend(
        [
            "slack",
            "rms_mm",
            "chi2",
            "dof",
            "p_value",
            "status",
            "converged",
            "reason",
        ]
        .map(String::from),
    );
    v.extend(
        [
            "tip_x_mm",
            "tip_y_mm",
            "tip_z_mm",
            "tip_x_sd_mm",
            "tip_y_sd_mm",
            "tip_z_sd_mm",
        ]
        .map(String::from),
    );
    for prefix in ["bend_deg_", "plane_deg_", "twist_deg_"] {
        v.extend((1..=c.disks).map(|i| format!("{prefix}{i}")));
    }
    v.push("solve_us".into());
    v
}

fn column_index(header: &csv::StringRecord, name: &str) -> Option<usize> {
    header.iter().position(|h| h.trim() == name)
}

/// Parses a cell as a number, naming the column in the error.
fn cell(record: &csv::StringRecord, idx: usize, name: &str) -> Result<f64, String> {
    let text = record.get(idx).unwrap_or("").trim();
    if text.is_empty() {
        return Err(format!("{name} is empty"));
    }
    text.parse::<f64>()
        .map_err(|_| format!("{name} = '{text}' is not a number"))
}

/// Runs the batch. The `d1..dN` cells are readings in mm as recorded; `units` corrects them
/// for the profile's gains and offsets before the estimate (the output keeps them as read).
/// `progress(done, total)` is called after every row.
pub fn run_batch<R: Read, W: Write>(
    estimator: &Estimator,
    units: &Units,
    slack: &SlackChoice,
    input: R,
    output: W,
    mut progress: impl FnMut(usize, usize),
) -> Result<BatchSummary, BatchError> {
    let started = Instant::now();
    let robot = estimator.robot();
    let columns = Columns {
        sensing: robot.sensing.len(),
        actuating: robot.actuating.len(),
        disks: robot.n,
    };
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(input);
    let header = reader
        .headers()
        .map_err(|e| BatchError::Input(e.to_string()))?
        .clone();
    let d_idx: Vec<usize> = (1..=columns.sensing)
        .map(|j| {
            column_index(&header, &format!("d{j}")).ok_or_else(|| {
                BatchError::Input(format!(
                    "the header has no column d{j} (the profile has {} sensing cables)",
                    columns.sensing
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let applied_idx: Option<Vec<usize>> = (1..=columns.actuating)
        .map(|j| column_index(&header, &format!("applied_T{j}")))
        .collect();

    let produced = result_columns(&columns);
    let log_header = columns.header();
    let kept: Vec<usize> = (0..header.len())
        .filter(|&i| !produced.iter().any(|p| p == header[i].trim()))
        .collect();
    let mut writer = csv::Writer::from_writer(output);
    let out_err = |e: csv::Error| BatchError::Output(e.to_string());
    let mut out_header: Vec<String> = kept.iter().map(|&i| header[i].to_string()).collect();
    out_header.extend(produced.iter().cloned());
    writer.write_record(&out_header).map_err(out_err)?;

    let records: Vec<Result<csv::StringRecord, csv::Error>> = reader.records().collect();
    let total = records.len();
    let mut summary = BatchSummary {
        rows: total,
        converged: 0,
        poor: 0,
        failed: 0,
        bad_rows: Vec::new(),
        applied: None,
        seconds: 0.0,
    };
    let mut errs = ErrorAccumulator::new(columns.actuating);
    let mut warm: Option<Estimate> = None;
    for (i, record) in records.into_iter().enumerate() {
        let row_no = i + 1;
        let record = record.unwrap_or_else(|e| {
            summary
                .bad_rows
                .push((row_no, format!("unreadable CSV: {e}")));
            csv::StringRecord::new()
        });
        let mut out: Vec<String> = kept
            .iter()
            .map(|&k| record.get(k).unwrap_or("").to_string())
            .collect();
        let measured: Result<Vec<f64>, String> = d_idx
            .iter()
            .enumerate()
            .map(|(j, &k)| cell(&record, k, &format!("d{}", j + 1)))
            .collect();
        let applied: Vec<Option<f64>> = match &applied_idx {
            Some(idx) => idx
                .iter()
                .enumerate()
                .map(|(j, &k)| cell(&record, k, &format!("applied_T{}", j + 1)).ok())
                .collect(),
            None => vec![None; columns.actuating],
        };
        let outcome = measured.and_then(|m| {
            let t0 = Instant::now();
            estimator
                .estimate(&units.correct(&m), slack, warm.as_ref())
                .map(|e| (m, e, t0.elapsed()))
                .map_err(|e| e.to_string())
        });
        match outcome {
            Ok((measured_mm, estimate, solve)) => {
                match &estimate.quality {
                    Quality::Good => summary.converged += 1,
                    Quality::Poor(_) => summary.poor += 1,
                    Quality::Failed(_) => summary.failed += 1,
                }
                let meta = RowMeta {
                    timestamp: OffsetDateTime::UNIX_EPOCH,
                    elapsed_s: 0.0,
                    source: String::new(),
                    profile: robot.name.clone(),
                    note: String::new(),
                    measured_mm,
                    applied_n: vec![None; columns.actuating],
                };
                let cells = LogRow::from_estimate(meta, &estimate, solve)
                    .record(&columns)
                    .map_err(|e| BatchError::Output(e.to_string()))?;
                for name in &produced {
                    let value = match name.as_str() {
                        "converged" => estimate.converged.to_string(),
                        "reason" => estimate.reason().unwrap_or("").to_string(),
                        "status" => estimate.quality.label().to_string(),
                        _ => log_header
                            .iter()
                            .position(|h| h == name)
                            .map(|k| cells[k].clone())
                            .unwrap_or_default(),
                    };
                    out.push(value);
                }
                if estimate.converged {
                    errs.add(&estimate, &applied);
                    warm = Some(estimate);
                }
            }
            Err(reason) => {
                if !summary.bad_rows.iter().any(|(r, _)| *r == row_no) {
                    summary.bad_rows.push((row_no, reason.clone()));
                }
                for name in &produced {
                    out.push(match name.as_str() {
                        "status" => "failed".to_string(),
                        "converged" => "false".to_string(),
                        "reason" => format!("row {row_no}: {reason}"),
                        _ => String::new(),
                    });
                }
            }
        }
        writer.write_record(&out).map_err(out_err)?;
        progress(row_no, total);
    }
    writer
        .flush()
        .map_err(|e| BatchError::Output(e.to_string()))?;
    summary.applied = errs.finish();
    summary.seconds = started.elapsed().as_secs_f64();
    Ok(summary)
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
