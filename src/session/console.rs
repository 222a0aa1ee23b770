//! What reaches a terminal or a text file from outside the program (names, paths, device
//! bytes) escaped, and stdout and stderr written without a panic: a closed pipe ends the
//! command quietly, any other write error is the command's error.

use std::borrow::Cow;
use std::io::{ErrorKind, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// The error of a command whose stdout reader went away (`| head`): the command ends quietly
/// with exit status 0 (main knows this text).
pub const STDOUT_CLOSED: &str = "stdout closed by its reader";

/// Set when a line could not be written to stderr (other than a closed pipe).
static STDERR_FAILED: AtomicBool = AtomicBool::new(false);

/// `text` with every control character escaped: C0 and DEL as `\xNN`, C1 (U+0080..U+009F) as
/// `\u{NN}`; the rest as it is. A text without one is borrowed unchanged.
pub fn escape_controls(text: &str) -> Cow<'_, str> {
    escape_controls_but(text, &[])
}

/// [`escape_controls`], keeping the characters of `keep` (`'\n'` for a multi-line report).
pub fn escape_controls_but<'a>(text: &'a str, keep: &[char]) -> Cow<'a, str> {
    if !text.chars().any(|c| c.is_control() && !keep.contains(&c)) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if !c.is_control() || keep.contains(&c) {
            out.push(c);
        } else if (c as u32) < 0x80 {
            out.push_str(&format!("\\x{:02x}", c as u32));
        } else {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        }
    }
    Cow::Owned(out)
}

/// Bytes of a CSV cell with every control byte escaped as `\xNN` (C1 characters as `\u{NN}`):
/// a cell is always one line of the file, and `cat` of a log never drives the terminal.
pub fn escape_cell(cell: &[u8]) -> Cow<'_, [u8]> {
    let c1 = |w: &[u8]| w[0] == 0xc2 && (0x80..=0x9f).contains(&w[1]);
    if !cell.iter().any(|&b| b < 0x20 || b == 0x7f) && !cell.windows(2).any(c1) {
        return Cow::Borrowed(cell);
    }
    let mut out = Vec::with_capacity(cell.len() + 8);
    let mut i = 0;
    while i < cell.len() {
        let b = cell[i];
        if b < 0x20 || b == 0x7f {
            out.extend_from_slice(format!("\\x{b:02x}").as_bytes());
        } else if b == 0xc2 && cell.get(i + 1).is_some_and(|n| (0x80..=0x9f).contains(n)) {
            out.extend_from_slice(format!("\\u{{{:x}}}", cell[i + 1]).as_bytes());
            i += 1;
        } else {
            out.push(b);
        }
        i += 1;
    }
    Cow::Owned(out)
}

/// A write to stdout that failed.
#[derive(Debug, thiserror::Error)]
pub enum StdoutError {
    /// The reader has gone (a closed pipe): not a failure of the command.
    #[error("{STDOUT_CLOSED}")]
    Closed,
    /// Any other failure.
    #[error("stdout: {0}")]
    Failed(std::io::Error),
}

/// Writes `text` to stdout (control characters but line ends escaped) and flushes.
pub fn print_out(text: &str) -> Result<(), StdoutError> {
    let text = escape_controls_but(text, &['\n']);
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(stdout_error)
}

/// The typed error of a failed write to stdout.
pub fn stdout_error(e: std::io::Error) -> StdoutError {
    if e.kind() == ErrorKind::BrokenPipe {
        StdoutError::Closed
    } else {
        StdoutError::Failed(e)
    }
}

/// Writes one line to stderr (control characters escaped). A message is never worth a panic:
/// a failure other than a closed pipe is remembered ([`stderr_failed`]) for the exit status.
pub fn note(line: &str) {
    let mut text = escape_controls(line).into_owned();
    text.push('\n');
    if let Err(e) = std::io::stderr().lock().write_all(text.as_bytes())
        && e.kind() != ErrorKind::BrokenPipe
    {
        STDERR_FAILED.store(true, Ordering::Relaxed);
    }
}

/// Whether a line could not be written to stderr.
pub fn stderr_failed() -> bool {
    STDERR_FAILED.load(Ordering::Relaxed)
}
