//! The export of a session's rows for the lab notebook: all rows or those with a note, from
//! memory or from the log file, to a new file.

use super::log::{DurableCsv, create_new};
use super::row::{Columns, LogError, LogRow};
use std::io::ErrorKind;
use std::path::Path;

/// Which rows an export takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExportFilter {
    #[default]
    All,
    /// Only the rows with a note.
    WithNote,
}

impl ExportFilter {
    pub fn label(self) -> &'static str {
        match self {
            ExportFilter::All => "all rows",
            ExportFilter::WithNote => "rows with a note",
        }
    }

    pub fn takes(self, row: &LogRow) -> bool {
        match self {
            ExportFilter::All => true,
            ExportFilter::WithNote => row.has_note(),
        }
    }
}

/// Writes the header and the rows `filter` takes to a new file at `path` (an existing file is
/// never overwritten). Returns the number of rows written.
pub fn export_rows(
    path: &Path,
    columns: &Columns,
    rows: &[LogRow],
    filter: ExportFilter,
) -> Result<usize, LogError> {
    let records = rows
        .iter()
        .filter(|r| filter.takes(r))
        .map(|r| r.record(columns))
        .collect::<Result<Vec<_>, _>>()?;
    write_export(path, &columns.header(), &records, filter)
}

/// Writes `header` and `records` to a new file at `path` (never over an existing one).
fn write_export(
    path: &Path,
    header: &[String],
    records: &[Vec<String>],
    filter: ExportFilter,
) -> Result<usize, LogError> {
    if records.is_empty() {
        return Err(LogError::Nothing(format!(
            "the session has no {}",
            filter.label()
        )));
    }
    let file = create_new(path).map_err(|e| match e.kind() {
        ErrorKind::AlreadyExists => LogError::file(path, "exists already; choose another name"),
        _ => LogError::file(path, e),
    })?;
    let mut csv = DurableCsv::new(path, file);
    csv.write(header)?;
    for r in records {
        csv.write(r)?;
    }
    Ok(records.len())
}

/// Copies a session log file to a new file at `path`, all rows or only those with a note
/// (for sessions longer than the rows an app keeps in memory).
pub fn export_log_file(log: &Path, path: &Path, filter: ExportFilter) -> Result<usize, LogError> {
    let mut reader = csv::Reader::from_path(log).map_err(|e| LogError::file(log, e))?;
    let header = reader
        .headers()
        .map_err(|e| LogError::file(log, e))?
        .clone();
    let note = header.iter().position(|h| h == "note");
    let mut records = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| LogError::file(log, e))?;
        let has_note = note.is_some_and(|i| !record.get(i).unwrap_or("").trim().is_empty());
        if filter == ExportFilter::All || has_note {
            records.push(record.iter().map(str::to_string).collect::<Vec<String>>());
        }
    }
    let header: Vec<String> = header.iter().map(str::to_string).collect();
    write_export(path, &header, &records, filter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_file_is_exported_whole_or_by_note() {
        let dir = std::env::temp_dir().join(format!("cablescope-export-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("log.csv");
        std::fs::write(&log, "timestamp,note,d1\nA,,1.0\nB,pulled,2.0\nC, ,3.0\n").unwrap();
        let all = dir.join("all.csv");
        assert_eq!(export_log_file(&log, &all, ExportFilter::All).unwrap(), 3);
        assert_eq!(std::fs::read_to_string(&all).unwrap().lines().count(), 4);
        let noted = dir.join("noted.csv");
        assert_eq!(
            export_log_file(&log, &noted, ExportFilter::WithNote).unwrap(),
            1
        );
        let text = std::fs::read_to_string(&noted).unwrap();
        assert_eq!(text, "timestamp,note,d1\nB,pulled,2.0\n");
        assert!(
            export_log_file(&log, &noted, ExportFilter::All).is_err(),
            "never overwrites"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
