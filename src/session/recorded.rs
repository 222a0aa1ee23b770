//! A recorded session log read back for a replay in the app: what each row said of its
//! reading (the columns `replay --headless` copies, `batch::copied_from_input`: timestamp,
//! elapsed_s, device_t_s, source, note, d*, applied_T*), read with the batch's own line parser
//! so a broken line never takes later ones with it. The replayed row keeps these in the new
//! log ([`RecordedRow::keep_in`]); the estimate is new.

use super::batch::{Lines, blank, copied_from_input, header_of, quotes_balanced};
use super::cells::LineSplitter;
use super::row::RowMeta;
use std::path::Path;
use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

/// One row of a recorded log, as the replay keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRow {
    /// Its line in the recorded file (1 is the header).
    pub line_no: usize,
    pub timestamp: Option<OffsetDateTime>,
    pub elapsed_s: Option<f64>,
    pub device_t_s: Option<f64>,
    /// The recorded `source` (`demo`, a port path, `keyboard`), when the file has one.
    pub source: Option<String>,
    pub note: String,
    /// `d1..dN` as recorded [mm].
    pub readings_mm: Vec<f64>,
    /// `applied_T1..Tr` as recorded [N] (None: not given).
    pub applied_n: Vec<Option<f64>>,
}

impl RecordedRow {
    /// Gives the replayed row's `meta` what the recording said of the reading: its original
    /// timestamp, elapsed and device times, source, note (before any note the replay adds,
    /// such as a tare's) and applied tensions; the displacements are the pipeline's.
    pub fn keep_in(&self, meta: &mut RowMeta) {
        if let Some(t) = self.timestamp {
            meta.timestamp = t;
        }
        if let Some(e) = self.elapsed_s {
            meta.elapsed_s = e;
        }
        meta.device_t_s = self.device_t_s;
        if let Some(source) = &self.source {
            meta.source = source.clone();
        }
        meta.note = match (self.note.as_str(), meta.note.as_str()) {
            (recorded, "") => recorded.to_string(),
            ("", added) => added.to_string(),
            (recorded, added) => format!("{recorded}; {added}"),
        };
        if self.applied_n.len() == meta.applied_n.len() {
            meta.applied_n = self.applied_n.clone();
        }
    }

    /// Seconds into the recorded session (0 when the file has no `elapsed_s`).
    pub fn elapsed(&self) -> f64 {
        self.elapsed_s.filter(|t| t.is_finite()).unwrap_or(0.0)
    }
}

/// The rows of a recorded log, and the lines that could not be replayed (line, why).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    pub rows: Vec<RecordedRow>,
    pub unreadable: Vec<(usize, String)>,
}

/// Reads `path` for a robot of `sensing` and `actuating` cables: every row with all of
/// `d1..dN` as numbers; the others are listed in `unreadable` with the reason.
pub fn read_recording(path: &Path, sensing: usize, actuating: usize) -> Result<Recording, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let in_err = |e: String| format!("{}: {e}", path.display());
    // One line at a time: the rows are kept, not the file's text.
    let mut lines = Lines::new(std::io::BufReader::new(file));
    let mut line = Vec::new();
    if lines.next_into(&mut line).map_err(in_err)?.is_none() {
        return Err(format!("{}: the file is empty (no header)", path.display()));
    }
    let header = header_of(&line).map_err(in_err)?;
    let kept = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .filter(|_| copied_from_input(name))
    };
    let d_idx: Vec<usize> = (1..=sensing)
        .map(|j| {
            kept(&format!("d{j}")).ok_or_else(|| {
                format!(
                    "{}: the header has no column d{j} (the profile has {sensing} sensing cables)",
                    path.display()
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let applied_idx: Vec<Option<usize>> = (1..=actuating)
        .map(|j| kept(&format!("applied_T{j}")))
        .collect();
    let (t_idx, e_idx, dev_idx, src_idx, note_idx) = (
        kept("timestamp"),
        kept("elapsed_s"),
        kept("device_t_s"),
        kept("source"),
        kept("note"),
    );
    let mut recording = Recording::default();
    let mut splitter = LineSplitter::new();
    while let Some(line_no) = lines.next_into(&mut line).map_err(in_err)? {
        if blank(&line) {
            continue;
        }
        if !quotes_balanced(&line) {
            recording
                .unreadable
                .push((line_no, "unbalanced quote".to_string()));
            continue;
        }
        let count = splitter.split(&line);
        let cells: Vec<String> = (0..count)
            .map(|i| String::from_utf8_lossy(splitter.cell(i, count)).into_owned())
            .collect();
        let text = |i: Option<usize>| i.and_then(|i| cells.get(i)).map(|c| c.trim());
        let number = |i: Option<usize>| text(i).and_then(|c| c.parse::<f64>().ok());
        let readings: Result<Vec<f64>, String> = d_idx
            .iter()
            .enumerate()
            .map(|(j, &i)| {
                number(Some(i))
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("d{} is not a number", j + 1))
            })
            .collect();
        match readings {
            Ok(readings_mm) => recording.rows.push(RecordedRow {
                line_no,
                timestamp: text(t_idx).and_then(|t| OffsetDateTime::parse(t, &Rfc3339).ok()),
                elapsed_s: number(e_idx),
                device_t_s: number(dev_idx).filter(|t| t.is_finite()),
                source: text(src_idx).filter(|s| !s.is_empty()).map(String::from),
                note: text(note_idx).unwrap_or_default().to_string(),
                readings_mm,
                applied_n: applied_idx
                    .iter()
                    .map(|&i| number(i).filter(|t| t.is_finite()))
                    .collect(),
            }),
            Err(why) => recording.unreadable.push((line_no, why)),
        }
    }
    Ok(recording)
}
