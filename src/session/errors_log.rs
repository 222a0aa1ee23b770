//! The errors log of a session (`session-....errors.log` beside its CSV): one line per bad input
//! line, with its reception time and its bytes escaped.

use super::row::timestamp_rfc3339;
use std::fs::File;
use std::path::{Path, PathBuf};
use time::OffsetDateTime;

/// An open errors log; every line is in the OS's hands when [`ErrorsLog::write`] returns,
/// whole: a write that fails part way is cut off again (the log ends with whole lines).
pub struct ErrorsLog {
    path: PathBuf,
    file: File,
    /// Bytes of whole lines written.
    len: u64,
    lines: usize,
}

/// `dir/session-X.csv` -> `dir/session-X.errors.log`.
pub fn errors_path(csv: &Path) -> PathBuf {
    let stem = csv
        .file_stem()
        .map_or_else(|| "session".into(), |s| s.to_string_lossy().into_owned());
    csv.with_file_name(format!("{stem}.errors.log"))
}

impl ErrorsLog {
    /// Creates the errors log beside the session CSV at `csv` (empty until a bad line comes).
    pub fn create(csv: &Path) -> std::io::Result<ErrorsLog> {
        let path = errors_path(csv);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        Ok(ErrorsLog {
            path,
            file,
            len: 0,
            lines: 0,
        })
    }

    /// Writes `2025-03-01T14:05:09.250Z line 17: <error>: "<escaped bytes>"`, the error
    /// escaped as the bytes are.
    pub fn write(
        &mut self,
        received: OffsetDateTime,
        line_no: u64,
        error: &str,
        bytes: &[u8],
    ) -> std::io::Result<()> {
        self.write_from(received, None, line_no, error, bytes)
    }

    /// [`ErrorsLog::write`] of a line of the gauge of channel `from` (when it is one of
    /// several): `... d2 line 7: <error>: "<escaped bytes>"`.
    pub fn write_from(
        &mut self,
        received: OffsetDateTime,
        from: Option<&str>,
        line_no: u64,
        error: &str,
        bytes: &[u8],
    ) -> std::io::Result<()> {
        // The message quotes the line too: escaped like the bytes, so `cat` of the log
        // never drives the terminal.
        let from = from.map_or_else(String::new, |f| format!("{} ", escape_bytes(f.as_bytes())));
        let line = format!(
            "{} {from}line {line_no}: {}: \"{}\"\n",
            timestamp_rfc3339(received),
            escape_bytes(error.as_bytes()),
            escape_bytes(bytes)
        );
        use std::os::unix::fs::FileExt;
        if let Err(e) = self.file.write_all_at(line.as_bytes(), self.len) {
            let _ = self.file.set_len(self.len);
            return Err(e);
        }
        self.len += line.len() as u64;
        self.lines += 1;
        Ok(())
    }

    /// The errors log's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Lines written so far.
    pub fn lines(&self) -> usize {
        self.lines
    }
}
/// The bytes of a line for a text file: printable ASCII as is, `\` as `\\`, the rest `\xNN`.
pub fn escape_bytes(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len());
    for &b in bytes {
        match b {
            b'\\' => s.push_str("\\\\"),
            0x20..=0x7e => s.push(b as char),
            _ => s.push_str(&format!("\\x{b:02x}")),
        }
    }
    s
}
