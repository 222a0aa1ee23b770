//! The session log: one CSV row per estimate, on disk before it is shown, beside the exact
//! profile it was made with.

use super::row::{Columns, LogError, LogRow, session_stem};
use crate::model::Profile;
use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;
use time::OffsetDateTime;

/// A CSV writer on a new file whose every record is on disk when `write` returns.
pub(crate) struct DurableCsv {
    path: PathBuf,
    writer: csv::Writer<File>,
    /// When the file was last synced to disk.
    synced: std::time::Instant,
}

/// How long a streamed row may sit in the OS's cache before the disk sync.
const STREAM_SYNC_INTERVAL: Duration = Duration::from_millis(50);

impl Drop for DurableCsv {
    fn drop(&mut self) {
        if self.writer.flush().is_ok() {
            let _ = self.writer.get_ref().sync_data();
        }
    }
}

impl DurableCsv {
    pub(crate) fn new(path: &Path, file: File) -> DurableCsv {
        DurableCsv {
            path: path.to_path_buf(),
            writer: csv::WriterBuilder::new().flexible(false).from_writer(file),
            synced: std::time::Instant::now(),
        }
    }

    /// Hands the record to the operating system at once (a killed or crashed program loses
    /// nothing written) and syncs the disk at most every [`STREAM_SYNC_INTERVAL`]: a sync per
    /// row would not keep up with a kHz stream.
    fn write_streamed(&mut self, record: &[String]) -> Result<(), LogError> {
        let fail = |e: &dyn std::fmt::Display| LogError::file(&self.path, e);
        self.writer.write_record(record).map_err(|e| fail(&e))?;
        self.writer.flush().map_err(|e| fail(&e))?;
        if self.synced.elapsed() >= STREAM_SYNC_INTERVAL {
            self.writer.get_ref().sync_data().map_err(|e| fail(&e))?;
            self.synced = std::time::Instant::now();
        }
        Ok(())
    }

    pub(crate) fn write(&mut self, record: &[String]) -> Result<(), LogError> {
        self.write_all(std::slice::from_ref(&record.to_vec()))
    }

    /// Writes the records and waits once until all are on disk (a live stream's batch: one
    /// disk sync per batch instead of per row).
    fn write_all(&mut self, records: &[Vec<String>]) -> Result<(), LogError> {
        let fail = |e: &dyn std::fmt::Display| LogError::file(&self.path, e);
        for record in records {
            self.writer.write_record(record).map_err(|e| fail(&e))?;
        }
        self.writer.flush().map_err(|e| fail(&e))?;
        self.writer.get_ref().sync_data().map_err(|e| fail(&e))?;
        self.synced = std::time::Instant::now();
        Ok(())
    }
}

/// Opens `path` for writing only if it does not exist yet.
pub(crate) fn create_new(path: &Path) -> std::io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path)
}

/// An open session log.
pub struct SessionLog {
    csv: DurableCsv,
    profile_path: PathBuf,
    columns: Columns,
    rows: usize,
}

impl SessionLog {
    /// Creates `session-YYYYMMDD-HHMMSS.csv` (with `-2`, `-3`, ... when that name is taken)
    /// and its `.profile.toml` in `dir` (created when missing), and writes the header.
    pub fn create(
        dir: &Path,
        started: OffsetDateTime,
        profile: &Profile,
    ) -> Result<SessionLog, LogError> {
        std::fs::create_dir_all(dir).map_err(|e| LogError::file(dir, e))?;
        let toml = profile_copy(profile)?;
        let stem = session_stem(started);
        for n in 1..=100 {
            let stem = if n == 1 {
                stem.clone()
            } else {
                format!("{stem}-{n}")
            };
            let csv_path = dir.join(format!("{stem}.csv"));
            let profile_path = dir.join(format!("{stem}.profile.toml"));
            let file = match create_new(&csv_path) {
                Ok(f) => f,
                Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(LogError::file(&csv_path, e)),
            };
            let mut profile_file = match create_new(&profile_path) {
                Ok(f) => f,
                Err(e) => {
                    let _ = std::fs::remove_file(&csv_path);
                    if e.kind() == ErrorKind::AlreadyExists {
                        continue;
                    }
                    return Err(LogError::file(&profile_path, e));
                }
            };
            profile_file
                .write_all(toml.as_bytes())
                .and_then(|()| profile_file.sync_data())
                .map_err(|e| LogError::file(&profile_path, e))?;
            let columns = Columns::for_profile(profile);
            let mut csv = DurableCsv::new(&csv_path, file);
            csv.write(&columns.header())?;
            return Ok(SessionLog {
                csv,
                profile_path,
                columns,
                rows: 0,
            });
        }
        Err(LogError::file(
            &dir.join(format!("{stem}.csv")),
            "this name and 99 numbered variants are taken",
        ))
    }

    /// Writes one row and waits until it is on disk.
    pub fn append(&mut self, row: &LogRow) -> Result<(), LogError> {
        let record = row.record(&self.columns)?;
        self.csv.write(&record)?;
        self.rows += 1;
        Ok(())
    }

    /// Writes a streamed row: in the OS's hands when this returns, on disk within 50 ms.
    pub fn append_streamed(&mut self, row: &LogRow) -> Result<(), LogError> {
        let record = row.record(&self.columns)?;
        self.csv.write_streamed(&record)?;
        self.rows += 1;
        Ok(())
    }

    /// Writes rows and waits once until all are on disk (for a fast live stream, where a
    /// disk sync per row would not keep up).
    pub fn append_all(&mut self, rows: &[LogRow]) -> Result<(), LogError> {
        let records = rows
            .iter()
            .map(|r| r.record(&self.columns))
            .collect::<Result<Vec<_>, _>>()?;
        self.csv.write_all(&records)?;
        self.rows += rows.len();
        Ok(())
    }

    pub fn path(&self) -> &Path {
        &self.csv.path
    }

    pub fn profile_path(&self) -> &Path {
        &self.profile_path
    }

    pub fn columns(&self) -> Columns {
        self.columns
    }

    /// Rows written so far (the header not counted).
    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// The profile as TOML, checked to read back as the same profile.
fn profile_copy(profile: &Profile) -> Result<String, LogError> {
    let text = profile.to_toml_string();
    match Profile::from_toml_str(&text, "profile copy") {
        Ok(back) if back == *profile => Ok(text),
        _ => Err(LogError::Columns(format!(
            "profile {} does not survive a round trip through TOML",
            profile.name
        ))),
    }
}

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
