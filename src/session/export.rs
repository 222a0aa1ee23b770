//! The export of a session's rows for the lab notebook: all rows or those with a note, from
//! memory or from the log file, to a new file (written whole, then renamed into place), with
//! the profile copy beside it (`X.csv` -> `X.profile.toml`) so its robot is known.

use super::log::{profile_beside, profile_copy};
use super::output::{AtomicOutput, write_file_atomically};
use super::row::{Columns, LogError, LogRow};
use crate::model::Profile;
use std::path::Path;

/// Which rows an export takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExportFilter {
    /// Every row.
    #[default]
    All,
    /// Only the rows with a note.
    WithNote,
}

impl ExportFilter {
    /// `all rows` or `rows with a note`, for messages.
    pub fn label(self) -> &'static str {
        match self {
            ExportFilter::All => "all rows",
            ExportFilter::WithNote => "rows with a note",
        }
    }

    /// Whether the export takes `row`.
    pub fn takes(self, row: &LogRow) -> bool {
        match self {
            ExportFilter::All => true,
            ExportFilter::WithNote => row.has_note(),
        }
    }
}

/// Writes the header and the rows `filter` takes to a new file at `path` (an existing file is
/// never overwritten), and `profile`'s copy beside it. Returns the number of rows written.
pub fn export_rows(
    path: &Path,
    columns: &Columns,
    rows: &[LogRow],
    filter: ExportFilter,
    profile: &Profile,
) -> Result<usize, LogError> {
    let records = rows
        .iter()
        .filter(|r| filter.takes(r))
        .map(|r| r.record(columns))
        .collect::<Result<Vec<_>, _>>()?;
    write_export(
        path,
        &columns.header(),
        &records,
        filter,
        &profile_copy(profile)?,
        &[],
    )
}

/// Writes `header` and `records` to a new file at `path` (never over an existing one, nor
/// over an input), with the profile copy `copy` beside it.
fn write_export(
    path: &Path,
    header: &[String],
    records: &[Vec<String>],
    filter: ExportFilter,
    copy: &[u8],
    inputs: &[&Path],
) -> Result<usize, LogError> {
    if records.is_empty() {
        return Err(LogError::Nothing(format!(
            "the session has no {}",
            filter.label()
        )));
    }
    let refuse_existing = |e: LogError, p: &Path| {
        if std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file()) && inputs.iter().all(|i| *i != p)
        {
            LogError::file(p, "exists already; choose another name")
        } else {
            e
        }
    };
    let copy_path = profile_beside(path);
    let mut out =
        AtomicOutput::create(path, inputs, false).map_err(|e| refuse_existing(e, path))?;
    if std::fs::symlink_metadata(&copy_path).is_ok() {
        return Err(LogError::file(
            &copy_path,
            "exists already; choose another name",
        ));
    }
    out.write_record(header)?;
    for r in records {
        out.write_record(r)?;
    }
    write_file_atomically(&copy_path, copy, inputs, false)?;
    if let Err(e) = out.commit() {
        let _ = std::fs::remove_file(&copy_path);
        return Err(e);
    }
    Ok(records.len())
}

/// Copies a session log file to a new file at `path`, all rows or only those with a note
/// (for sessions longer than the rows an app keeps in memory), with the log's profile copy.
pub fn export_log_file(log: &Path, path: &Path, filter: ExportFilter) -> Result<usize, LogError> {
    let beside = profile_beside(log);
    let copy = std::fs::read(&beside).map_err(|e| LogError::file(&beside, e))?;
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
    write_export(path, &header, &records, filter, &copy, &[log, &beside])
}
