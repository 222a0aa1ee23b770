//! Replay of a recorded session log: re-estimated into a new CSV (`replay --headless`), or
//! fed back as a live source at a chosen speed (for the app).

use crate::batch::{BatchSummary, run_batch};
use crate::estimate::{Estimator, EstimatorOptions, SlackChoice};
use crate::io::protocol::Sample;
use crate::io::source::{SourceEvent, SourceHandle};
use crate::model::{Profile, Robot};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// The profile copy a session log has beside it: `X.csv` -> `X.profile.toml`.
pub fn profile_beside(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    log.with_file_name(format!("{stem}.profile.toml"))
}

/// The profile to replay `log` with: `spec` when given, else the copy beside the log, else
/// the default built-in.
pub fn replay_profile(log: &Path, spec: Option<&str>) -> Result<Profile, String> {
    match spec {
        Some(spec) => Profile::resolve(spec)
            .map(|(p, _)| p)
            .map_err(|e| e.to_string()),
        None => {
            let beside = profile_beside(log);
            if beside.is_file() {
                Profile::from_file(&beside).map_err(|e| e.to_string())
            } else {
                Ok(Profile::default_builtin())
            }
        }
    }
}

/// `replay LOG --headless --output OUT`: re-estimates every row (warm-started along the file)
/// into a new CSV with the session log's result columns.
pub fn replay_headless(
    log: &Path,
    profile: &Profile,
    output: &Path,
) -> Result<BatchSummary, String> {
    let estimator = Estimator::new(Robot::from_profile(profile), EstimatorOptions::default())
        .map_err(|e| e.to_string())?;
    let input = std::fs::File::open(log).map_err(|e| format!("{}: {e}", log.display()))?;
    let out = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(output)
        .map_err(|e| format!("{}: {e}", output.display()))?;
    run_batch(
        &estimator,
        &SlackChoice::Auto,
        std::io::BufReader::new(input),
        std::io::BufWriter::new(out),
        |_, _| {},
    )
    .map_err(|e| format!("{}: {e}", log.display()))
}

/// One recorded reading: seconds into the session and the displacements [mm].
type Recorded = (f64, Vec<f64>);

/// Reads `elapsed_s` and `d1..dN` of every row; rows without them are skipped.
pub fn read_recorded(log: &Path, channels: usize) -> Result<Vec<Recorded>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(log)
        .map_err(|e| format!("{}: {e}", log.display()))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{}: {e}", log.display()))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let d_idx: Vec<usize> = (1..=channels)
        .map(|j| col(&format!("d{j}")).ok_or(format!("{}: no column d{j}", log.display())))
        .collect::<Result<_, _>>()?;
    let t_idx = col("elapsed_s");
    let mut rows = Vec::new();
    for record in reader.records().flatten() {
        let num = |i: usize| record.get(i).and_then(|c| c.parse::<f64>().ok());
        let values: Option<Vec<f64>> = d_idx.iter().map(|&i| num(i)).collect();
        if let Some(values) = values {
            let t = t_idx.and_then(num).unwrap_or(0.0);
            rows.push((t, values));
        }
    }
    Ok(rows)
}

/// Feeds the rows of `log` as a source, at `speed` times the recorded pace (values in mm:
/// the consumer must not apply counts or a tare again). Ends after the last row.
pub fn spawn_replay(log: &Path, channels: usize, speed: f64) -> Result<SourceHandle, String> {
    let rows = read_recorded(log, channels)?;
    let label = log.display().to_string();
    let speed = if speed.is_finite() && speed > 0.0 {
        speed
    } else {
        1.0
    };
    SourceHandle::spawn(&label.clone(), move |outlet| {
        if !outlet.send(SourceEvent::Connected(label)) {
            return;
        }
        let start = Instant::now();
        let t0 = rows.first().map_or(0.0, |r| r.0);
        for (line_no, (t, values)) in rows.into_iter().enumerate() {
            let due = Duration::from_secs_f64(((t - t0) / speed).max(0.0));
            if !outlet.sleep(due.saturating_sub(start.elapsed())) {
                return;
            }
            let event = SourceEvent::Sample {
                received: OffsetDateTime::now_utc(),
                line_no: line_no as u64 + 1,
                sample: Sample {
                    device_time: Some(t),
                    values,
                },
                applied_n: None,
            };
            if !outlet.send(event) {
                return;
            }
        }
    })
    .map_err(|e| e.to_string())
}
