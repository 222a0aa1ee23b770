//! Input files read with a bound: only regular files are opened (a FIFO would block for ever,
//! `/dev/zero` never ends), and a line is held up to [`MAX_LINE_BYTES`]: a longer one (a crash
//! tail of NULs, a file that is not text) is a bad line, discarded up to its end, and reading
//! goes on. A line ends at LF, CR LF or a CR alone (a device or a tool that ends its lines
//! with CR only).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, ErrorKind, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// The longest line a reader holds \[bytes\]: a session log's row of the largest profile is a
/// few kB.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// What a file that is not a regular file is, for a message (None: a regular file).
pub fn special_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a folder")
    } else if t.is_fifo() {
        Some("a FIFO (named pipe), which would block")
    } else if t.is_socket() {
        Some("a socket")
    } else if t.is_char_device() || t.is_block_device() {
        Some("a device, not a file")
    } else {
        Some("not a regular file")
    }
}

/// An input file that cannot be read; the message names the path.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// Opening it, or reading its metadata, failed.
    #[error("{}: {source}", path.display())]
    Open {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not a regular file (a folder, a FIFO, a device).
    #[error("{}: is {kind}: give a regular file", path.display())]
    NotAFile {
        /// The path.
        path: std::path::PathBuf,
        /// What it is instead.
        kind: &'static str,
    },
}

/// A CSV input, once open, that cannot be used: its bytes could not be read, or what they say
/// is not what the command needs (no header, another robot, a missing column).
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// Reading failed.
    #[error("{0}")]
    Read(#[from] std::io::Error),
    /// The content cannot be used; the message says why, naming the line or column.
    #[error("{0}")]
    Content(String),
}

/// A CSV file that cannot be used: it cannot be opened, or its content is refused; the
/// message names the path.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// It cannot be opened (or is not a regular file).
    #[error("{0}")]
    Open(#[from] InputError),
    /// It was opened, but reading or using it failed.
    #[error("{}: {problem}", path.display())]
    Csv {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        problem: CsvError,
    },
}

/// Opens `path` for reading, refusing anything but a regular file. Opened without blocking,
/// so a FIFO is refused rather than waited on.
pub fn open_input(path: &Path) -> Result<File, InputError> {
    let fail = |source| InputError::Open {
        path: path.to_path_buf(),
        source,
    };
    let file = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(fail)?;
    let meta = file.metadata().map_err(fail)?;
    if let Some(kind) = special_kind(&meta) {
        return Err(InputError::NotAFile {
            path: path.to_path_buf(),
            kind,
        });
    }
    // Back to blocking reads (no effect on a regular file, but exact).
    use std::os::fd::AsRawFd;
    // SAFETY: fcntl on a descriptor this function owns.
    unsafe {
        let flags = libc::fcntl(file.as_raw_fd(), libc::F_GETFL);
        if flags >= 0 {
            libc::fcntl(file.as_raw_fd(), libc::F_SETFL, flags & !libc::O_NONBLOCK);
        }
    }
    Ok(file)
}

/// One line read by [`read_line`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineRead {
    /// Bytes taken from the reader, the line end included.
    pub consumed: u64,
    /// The line's length without its end when it was over [`MAX_LINE_BYTES`] (only its first
    /// `MAX_LINE_BYTES` are in the buffer).
    pub too_long: Option<u64>,
    /// Whether it ended with a CR (an LF right after it belongs to it).
    pub ended_by_cr: bool,
}

/// Reads one line into `line` (cleared first; without its end), holding at most
/// [`MAX_LINE_BYTES`] of it. None at the end of the input.
pub fn read_line(
    reader: &mut impl BufRead,
    line: &mut Vec<u8>,
) -> std::io::Result<Option<LineRead>> {
    line.clear();
    let mut consumed = 0u64;
    let mut length = 0u64;
    loop {
        let buf = match reader.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if buf.is_empty() {
            if consumed == 0 {
                return Ok(None);
            }
            return Ok(Some(finish(consumed, length, false)));
        }
        let end = buf.iter().position(|&b| b == b'\n' || b == b'\r');
        let take = end.unwrap_or(buf.len());
        let room = MAX_LINE_BYTES.saturating_sub(line.len());
        line.extend_from_slice(&buf[..take.min(room)]);
        length += take as u64;
        match end {
            Some(i) => {
                let cr = buf[i] == b'\r';
                reader.consume(i + 1);
                consumed += i as u64 + 1;
                return Ok(Some(finish(consumed, length, cr)));
            }
            None => {
                reader.consume(take);
                consumed += take as u64;
            }
        }
    }
}

fn finish(consumed: u64, length: u64, ended_by_cr: bool) -> LineRead {
    LineRead {
        consumed,
        too_long: (length > MAX_LINE_BYTES as u64).then_some(length),
        ended_by_cr,
    }
}

/// Skips an LF right after a CR that ended a line (CR LF is one line end); the bytes taken.
pub fn skip_lf(reader: &mut impl BufRead) -> std::io::Result<u64> {
    loop {
        match reader.fill_buf() {
            Ok([b'\n', ..]) => {
                reader.consume(1);
                return Ok(1);
            }
            Ok(_) => return Ok(0),
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
}

/// The message of a line over the bound.
pub fn too_long_message(length: u64) -> String {
    format!("over {MAX_LINE_BYTES} bytes without an end of line ({length} bytes, discarded)")
}

/// A reader passing at most [`MAX_LINE_BYTES`] of each line (LF, CR or CR LF ended) to the
/// reader above it (a CSV parser, which holds a whole record): the rest of a longer line is
/// dropped and where that line starts in what was passed on is kept ([`Self::cut_lines`]),
/// so the record read from it can be left out.
pub struct BoundedLines<R> {
    inner: R,
    /// Bytes passed on so far.
    passed: u64,
    /// Where the current line starts in what was passed on, and its length so far.
    line_start: u64,
    line_len: u64,
    cut: Vec<u64>,
}

impl<R: BufRead> BoundedLines<R> {
    /// Passes on the lines of `inner`, none cut yet.
    pub fn new(inner: R) -> Self {
        BoundedLines {
            inner,
            passed: 0,
            line_start: 0,
            line_len: 0,
            cut: Vec::new(),
        }
    }

    /// The offsets (in what was passed on) of the lines that were cut, in order.
    pub fn cut_lines(&self) -> &[u64] {
        &self.cut
    }
}

impl<R: BufRead> Read for BoundedLines<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        loop {
            let buf = self.inner.fill_buf()?;
            if buf.is_empty() || out.is_empty() {
                return Ok(0);
            }
            let mut taken = 0;
            let mut written = 0;
            while taken < buf.len() && written < out.len() {
                let b = buf[taken];
                taken += 1;
                if b == b'\n' || b == b'\r' {
                    out[written] = b;
                    written += 1;
                    self.line_start = self.passed + written as u64;
                    self.line_len = 0;
                    continue;
                }
                self.line_len += 1;
                if self.line_len <= MAX_LINE_BYTES as u64 {
                    out[written] = b;
                    written += 1;
                } else if self.line_len == MAX_LINE_BYTES as u64 + 1 {
                    self.cut.push(self.line_start);
                }
            }
            self.inner.consume(taken);
            self.passed += written as u64;
            if written > 0 {
                return Ok(written);
            }
        }
    }
}
