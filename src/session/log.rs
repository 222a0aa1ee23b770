//! The session log: one CSV row per estimate, on disk before it is shown, beside the exact
//! profile it was made with.

use super::row::{Columns, LogError, LogRow, csv_line, session_stem};
use crate::model::{Profile, ProfileError};
use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;
use time::OffsetDateTime;

/// A growing CSV file that only ever holds whole rows: every row (or batch of rows) is
/// handed to the OS in one write at the end of what is known to be written; a write that
/// fails part way (a full disk) is cut off again, so the file ends with the last whole row
/// and the next write goes on from there (never a fragment, never a row twice). The file is
/// checked to still be there at every disk sync: a log whose folder vanished is an error.
pub(crate) struct DurableCsv {
    path: PathBuf,
    file: File,
    /// Bytes of whole rows written.
    len: u64,
    /// (device, inode) of the file, to notice it removed or replaced.
    identity: (u64, u64),
    /// When the file was last synced to disk.
    synced: std::time::Instant,
}

/// How long a streamed row may sit in the OS's cache before the disk sync.
const STREAM_SYNC_INTERVAL: Duration = Duration::from_millis(50);

impl Drop for DurableCsv {
    fn drop(&mut self) {
        let _ = self.file.sync_data();
    }
}

impl DurableCsv {
    pub(crate) fn new(path: &Path, file: File) -> DurableCsv {
        use std::os::unix::fs::MetadataExt;
        let (identity, len) = file
            .metadata()
            .map_or(((0, 0), 0), |m| ((m.dev(), m.ino()), m.len()));
        DurableCsv {
            path: path.to_path_buf(),
            file,
            len,
            identity,
            synced: std::time::Instant::now(),
        }
    }

    fn fail(&self, e: impl std::fmt::Display) -> LogError {
        LogError::file(&self.path, e)
    }

    /// An error when the file is no longer at its path (its folder removed, or replaced).
    fn check_present(&self) -> Result<(), LogError> {
        use std::os::unix::fs::MetadataExt;
        match std::fs::metadata(&self.path) {
            Ok(m) if (m.dev(), m.ino()) == self.identity => Ok(()),
            Ok(_) => Err(self.fail("was replaced by another file; the log cannot go on")),
            Err(e) if e.kind() == ErrorKind::NotFound => {
                Err(self.fail("is gone (the file or its folder was removed); the log cannot go on"))
            }
            Err(e) => Err(self.fail(e)),
        }
    }

    /// Appends whole rows in one write; on failure the file is cut back to its last whole row.
    fn append_bytes(&mut self, bytes: &[u8]) -> Result<(), LogError> {
        use std::os::unix::fs::FileExt;
        if let Err(e) = self.file.write_all_at(bytes, self.len) {
            let _ = self.file.set_len(self.len);
            return Err(self.fail(e));
        }
        self.len += bytes.len() as u64;
        Ok(())
    }

    fn sync(&mut self) -> Result<(), LogError> {
        self.check_present()?;
        self.file.sync_data().map_err(|e| self.fail(e))?;
        self.synced = std::time::Instant::now();
        Ok(())
    }

    /// Hands the record to the operating system at once (a killed or crashed program loses
    /// nothing written) and syncs the disk at most every [`STREAM_SYNC_INTERVAL`]: a sync per
    /// row would not keep up with a kHz stream.
    fn write_streamed(&mut self, record: &[String]) -> Result<(), LogError> {
        let bytes = csv_line(record);
        self.append_bytes(&bytes)?;
        if self.synced.elapsed() >= STREAM_SYNC_INTERVAL {
            self.sync()?;
        }
        Ok(())
    }

    pub(crate) fn write(&mut self, record: &[String]) -> Result<(), LogError> {
        self.write_all(std::slice::from_ref(&record.to_vec()))
    }

    /// Writes the records and waits once until all are on disk (a live stream's batch: one
    /// disk sync per batch instead of per row). Each row is its own write of a few hundred
    /// bytes, so even a kill in the middle of a batch cuts between rows, not inside one.
    fn write_all(&mut self, records: &[Vec<String>]) -> Result<(), LogError> {
        for r in records {
            let bytes = csv_line(r);
            self.append_bytes(&bytes)?;
        }
        if records.is_empty() {
            return self.check_present();
        }
        self.sync()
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
        SessionLog::create_with(dir, started, profile, Columns::for_profile(profile))
    }

    /// [`SessionLog::create`] with the columns `columns` (the profile's, with each reading's
    /// reception time for a gauge per channel).
    pub fn create_with(
        dir: &Path,
        started: OffsetDateTime,
        profile: &Profile,
        columns: Columns,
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
            // The session's three names must all be free (an old errors log too).
            if std::fs::symlink_metadata(super::errors_log::errors_path(&csv_path)).is_ok()
                || std::fs::symlink_metadata(&profile_path).is_ok()
            {
                continue;
            }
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
            if let Err(e) = profile_file
                .write_all(&toml)
                .and_then(|()| profile_file.sync_data())
            {
                drop(profile_file);
                let _ = std::fs::remove_file(&csv_path);
                let _ = std::fs::remove_file(&profile_path);
                return Err(LogError::file(&profile_path, e));
            }
            let mut csv = DurableCsv::new(&csv_path, file);
            if let Err(e) = csv.write(&columns.header()) {
                drop(csv);
                let _ = std::fs::remove_file(&csv_path);
                let _ = std::fs::remove_file(&profile_path);
                return Err(e);
            }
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

    /// The session CSV's path.
    pub fn path(&self) -> &Path {
        &self.csv.path
    }

    /// An error (naming the file) when the log file is no longer where it was: its folder
    /// removed, or the file replaced. Every disk sync checks this; the app may ask between
    /// rows, to say `NOT WRITTEN` before the next row fails.
    pub fn check_present(&self) -> Result<(), LogError> {
        self.csv.check_present()
    }

    /// The path of the profile copy beside the log (`X.profile.toml`).
    pub fn profile_path(&self) -> &Path {
        &self.profile_path
    }

    /// The shape of the log's rows.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// Rows written so far (the header not counted).
    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// The bytes of the profile copy beside a log or an output: the profile file's bytes as
/// read (comments and number spellings kept), or, for a profile not read from text, its TOML;
/// either way checked to read back as the same profile.
pub fn profile_copy(profile: &Profile) -> Result<Vec<u8>, LogError> {
    if let Some(text) = profile.source_text()
        && Profile::from_toml_str(text, "profile copy").is_ok_and(|back| back == *profile)
    {
        return Ok(text.as_bytes().to_vec());
    }
    let text = profile.to_toml_string();
    match Profile::from_toml_str(&text, "profile copy") {
        Ok(back) if back == *profile => Ok(text.into_bytes()),
        _ => Err(LogError::Columns(format!(
            "profile {} does not survive a round trip through TOML",
            profile.name
        ))),
    }
}

/// Writes the profile copy beside the output CSV `output` (`X.csv` -> `X.profile.toml`),
/// atomically, replacing an older copy only with `force`.
pub fn write_profile_beside(
    output: &Path,
    profile: &Profile,
    force: bool,
) -> Result<PathBuf, LogError> {
    let bytes = profile_copy(profile)?;
    let target = profile_beside(output);
    if !force && std::fs::read(&target).is_ok_and(|old| old == bytes) {
        return Ok(target);
    }
    super::output::write_file_atomically(&target, &bytes, &[], force)
}

/// The profile copy a session log has beside it: `X.csv` -> `X.profile.toml`.
pub fn profile_beside(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    log.with_file_name(format!("{stem}.profile.toml"))
}

/// The profile to re-process `log` with: `spec` when given, else the copy beside the log.
/// With neither, refused, saying which `--profile` to add (the log's `profile` column).
pub fn replay_profile(log: &Path, spec: Option<&str>) -> Result<Profile, ProfileError> {
    match spec {
        Some(spec) => Profile::resolve(spec).map(|(p, _)| p),
        None => {
            let beside = profile_beside(log);
            if beside.is_file() {
                return Profile::from_file(&beside);
            }
            let named = super::batch::profile_named_in(log);
            let hint = match named.as_deref() {
                Some(name) if Profile::builtin(name).is_some() => format!("--profile {name}"),
                Some(name) => format!("--profile FILE.toml (the profile file of '{name}')"),
                None => "--profile NAME or --profile FILE.toml".to_string(),
            };
            Err(ProfileError::Unknown {
                log: log.display().to_string(),
                beside: beside.display().to_string(),
                hint,
            })
        }
    }
}
