//! Replay of a recorded session log: re-estimated into a new CSV (`replay --headless`), or
//! fed back as a live source at a chosen speed (for the app).

use super::source::{SourceEvent, SourceHandle};
use crate::session::Sample;
use std::path::Path;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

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
