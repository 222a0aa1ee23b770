//! Output files that are never half-written and never destroy another file.
//!
//! [`AtomicOutput`] is the one way an output file (a batch's, a replay's, an export, a plot,
//! a calibration) is written: the bytes go to a temporary file in the same folder, which is
//! renamed into place by [`AtomicOutput::commit`] once complete. Dropped without a commit (an
//! error on the way), the temporary file is removed and the target is untouched; killed, the
//! target is untouched (a `.NAME.PID.cablescope-tmp` may remain). An existing target is
//! refused unless `force`; a target that is one of the inputs (the same file, also through
//! another name or link) is always refused. A device such as `/dev/null` is written
//! directly; a FIFO or a socket is refused (writing one blocks until a reader comes). Every
//! error names the target.
//!
//! Every temporary file is listed while it exists: [`remove_temporary_files`] (called on
//! SIGINT, SIGTERM or SIGHUP) removes them, and a commit renames under the same lock, so a
//! signal leaves either the complete output or the earlier one, never a temporary file.

use super::row::LogError;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An output file being written; see the module documentation.
pub struct AtomicOutput {
    target: PathBuf,
    /// The temporary file (None: writing straight into a device or pipe).
    temp: Option<PathBuf>,
    writer: Option<BufWriter<File>>,
    force: bool,
}

/// The temporary files that exist now (see the module documentation).
static TEMPORARY: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporary() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARY.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every temporary file of this process and keeps the lock: no output is renamed into
/// place after it (the process is about to end on a signal).
pub fn remove_temporary_files() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    let mut list = temporary();
    for path in list.drain(..) {
        let _ = std::fs::remove_file(path);
    }
    list
}

/// Whether two metadata are of the same file.
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    a.dev() == b.dev() && a.ino() == b.ino()
}

impl AtomicOutput {
    /// Checks `target` against `inputs` and `force` and opens its temporary file.
    pub fn create(target: &Path, inputs: &[&Path], force: bool) -> Result<AtomicOutput, LogError> {
        let fail = |m: &dyn std::fmt::Display| LogError::file(target, m);
        if target.as_os_str().is_empty() {
            return Err(LogError::File {
                path: "''".into(),
                message: "the output file name is empty".into(),
            });
        }
        if let Ok(meta) = std::fs::metadata(target) {
            for input in inputs {
                if std::fs::metadata(input).is_ok_and(|m| same_file(&m, &meta)) {
                    return Err(fail(&format_args!(
                        "is the input {}; choose another output file",
                        input.display()
                    )));
                }
            }
            if meta.is_dir() {
                return Err(fail(&"is a folder"));
            }
            if !meta.is_file() {
                // A device: nothing to replace; written as it is. Opened without blocking and
                // checked again, so a FIFO (or one put there meanwhile) is refused, never
                // waited on.
                use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
                let refuse = |t: std::fs::FileType| {
                    if t.is_fifo() || t.is_socket() {
                        Err(fail(&format_args!(
                            "is a {}, which would block: give a file",
                            if t.is_fifo() {
                                "FIFO (named pipe)"
                            } else {
                                "socket"
                            }
                        )))
                    } else {
                        Ok(())
                    }
                };
                refuse(meta.file_type())?;
                let file = OpenOptions::new()
                    .write(true)
                    .custom_flags(libc::O_NONBLOCK)
                    .open(target)
                    .map_err(|e| fail(&e))?;
                refuse(file.metadata().map_err(|e| fail(&e))?.file_type())?;
                clear_nonblocking(&file);
                return Ok(AtomicOutput {
                    target: target.to_path_buf(),
                    temp: None,
                    writer: Some(BufWriter::new(file)),
                    force,
                });
            }
            if !force {
                return Err(fail(&"exists already; add --force to replace it"));
            }
        } else if std::fs::symlink_metadata(target).is_ok() {
            return Err(fail(
                &"is a link to nothing; remove it or choose another name",
            ));
        }
        let name = target
            .file_name()
            .ok_or_else(|| fail(&"is not a file name"))?
            .to_string_lossy()
            .into_owned();
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !folder.is_dir() {
            return Err(fail(&format_args!(
                "the folder {} does not exist",
                folder.display()
            )));
        }
        remove_stale_temps(&folder, &name);
        let temp = folder.join(format!(".{name}.{}.cablescope-tmp", std::process::id()));
        // Listed before it exists: a signal meanwhile removes it all the same.
        let mut list = temporary();
        list.push(temp.clone());
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&temp)
            .map_err(|e| {
                list.retain(|t| *t != temp);
                fail(&format_args!("cannot write in its folder: {e}"))
            })?;
        drop(list);
        Ok(AtomicOutput {
            target: target.to_path_buf(),
            temp: Some(temp),
            writer: Some(BufWriter::new(file)),
            force,
        })
    }

    /// Whether the target is (or becomes) a regular file, renamed into place on commit
    /// (false for a device or a pipe, written directly).
    pub fn is_regular_file(&self) -> bool {
        self.temp.is_some()
    }

    /// Where the file goes.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Writes bytes (buffered); an error names the target.
    pub fn write_bytes(&mut self, bytes: &[u8]) -> Result<(), LogError> {
        let target = self.target.clone();
        self.writer
            .as_mut()
            .ok_or_else(|| LogError::file(&target, "already finished"))?
            .write_all(bytes)
            .map_err(|e| LogError::file(&target, e))
    }

    /// Writes one CSV record.
    pub fn write_record<I, T>(&mut self, cells: I) -> Result<(), LogError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let bytes = super::row::csv_line(cells);
        self.write_bytes(&bytes)
    }

    /// Flushes, syncs and renames the file into place: from now on `path` holds all of it.
    pub fn commit(mut self) -> Result<PathBuf, LogError> {
        let target = self.target.clone();
        let fail = |e: &dyn std::fmt::Display| LogError::file(&target, e);
        let writer = self
            .writer
            .take()
            .ok_or_else(|| fail(&"already finished"))?;
        let file = writer.into_inner().map_err(|e| fail(&e.error()))?;
        let Some(temp) = self.temp.clone() else {
            return Ok(target);
        };
        file.sync_all().map_err(|e| fail(&e))?;
        drop(file);
        if !self.force && std::fs::symlink_metadata(&target).is_ok() {
            return Err(fail(
                &"appeared while it was written; add --force to replace it",
            ));
        }
        let mut list = temporary();
        if !list.contains(&temp) {
            // Removed by a signal: the process is ending.
            return Err(fail(&"stopped by a signal"));
        }
        std::fs::rename(&temp, &target).map_err(|e| fail(&e))?;
        list.retain(|t| *t != temp);
        drop(list);
        self.temp = None;
        if let Some(folder) = target.parent().filter(|p| !p.as_os_str().is_empty())
            && let Ok(dir) = File::open(folder)
        {
            let _ = dir.sync_all();
        }
        Ok(target)
    }
}

impl Write for AtomicOutput {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.writer.as_mut() {
            Some(w) => w.write(buf),
            None => Err(std::io::ErrorKind::BrokenPipe.into()),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.writer.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicOutput {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            self.writer = None;
            let mut list = temporary();
            let _ = std::fs::remove_file(&temp);
            list.retain(|t| *t != temp);
        }
    }
}

/// Back to blocking writes on a descriptor opened with `O_NONBLOCK`.
fn clear_nonblocking(file: &File) {
    use std::os::fd::AsRawFd;
    // SAFETY: fcntl on a descriptor `file` owns.
    unsafe {
        let flags = libc::fcntl(file.as_raw_fd(), libc::F_GETFL);
        if flags >= 0 {
            libc::fcntl(file.as_raw_fd(), libc::F_SETFL, flags & !libc::O_NONBLOCK);
        }
    }
}

/// Removes the temporary files of `name` left in `folder` by runs that were killed (their
/// process is gone): `.NAME.PID.cablescope-tmp` with no `/proc/PID`.
fn remove_stale_temps(folder: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".cablescope-tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Writes `bytes` as a whole new file at `target` (see [`AtomicOutput`]): the profile copy
/// beside an output, for example.
pub fn write_file_atomically(
    target: &Path,
    bytes: &[u8],
    inputs: &[&Path],
    force: bool,
) -> Result<PathBuf, LogError> {
    let mut out = AtomicOutput::create(target, inputs, force)?;
    out.write_bytes(bytes)?;
    out.commit()
}
