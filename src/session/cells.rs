//! CSV lines to cells and cells to CSV lines, with the parser and the writer built once and
//! reused for every line (building a CSV reader costs more than reading a short line: it was
//! 13 % of a batch when each line built its own).

use std::io::Write;

/// Splits one CSV line at a time into cells, trimmed of ASCII whitespace.
#[derive(Debug)]
pub struct LineSplitter {
    core: csv_core::Reader,
    /// The unquoted bytes of the last line's cells, one after the other.
    bytes: Vec<u8>,
    /// Where each cell of the last line ends in `bytes`.
    ends: Vec<usize>,
}

impl Default for LineSplitter {
    fn default() -> LineSplitter {
        LineSplitter::new()
    }
}

impl LineSplitter {
    /// A splitter for comma-separated lines.
    pub fn new() -> LineSplitter {
        LineSplitter {
            core: csv_core::ReaderBuilder::new().build(),
            bytes: vec![0; 256],
            ends: vec![0; 32],
        }
    }

    /// Reads `line` (one line, without its line end, quotes balanced) and returns its cell
    /// count: the cells are then [`LineSplitter::cell`]. An empty line has no cells. A UTF-8
    /// byte-order mark at the start is not part of the first cell.
    pub fn split(&mut self, line: &[u8]) -> usize {
        let line = line.strip_prefix(b"\xef\xbb\xbf").unwrap_or(line);
        self.core.reset();
        let (mut input, mut out, mut end) = (line, 0, 0);
        loop {
            let (result, read, written, ended) =
                self.core
                    .read_record(input, &mut self.bytes[out..], &mut self.ends[end..]);
            input = &input[read..];
            out += written;
            end += ended;
            match result {
                csv_core::ReadRecordResult::InputEmpty => {
                    // The line is all in: the next call (with no input) ends the record.
                }
                csv_core::ReadRecordResult::OutputFull => {
                    let len = self.bytes.len() * 2;
                    self.bytes.resize(len, 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    let len = self.ends.len() * 2;
                    self.ends.resize(len, 0);
                }
                csv_core::ReadRecordResult::Record => return end,
                csv_core::ReadRecordResult::End => return 0,
            }
        }
    }

    /// Cell `i` of the last line split, trimmed (empty past its last cell).
    pub fn cell(&self, i: usize, count: usize) -> &[u8] {
        if i >= count {
            return &[];
        }
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        self.bytes[start..self.ends[i]].trim_ascii()
    }

    /// The cells of `line` as owned bytes.
    pub fn cells(&mut self, line: &[u8]) -> Vec<Vec<u8>> {
        let n = self.split(line);
        (0..n).map(|i| self.cell(i, n).to_vec()).collect()
    }
}

/// Writes records as CSV lines (quoted where needed, as the `csv` crate's writer does) into
/// one reused buffer. A control character in a cell (a line break or an escape sequence in a
/// name, a path or device text) is written as `\xNN`, so a row is always one line and a log
/// read back row for row.
pub struct LineWriter {
    core: csv_core::Writer,
    buf: Vec<u8>,
}

impl Default for LineWriter {
    fn default() -> LineWriter {
        LineWriter::new()
    }
}

impl LineWriter {
    /// A writer of comma-separated lines.
    pub fn new() -> LineWriter {
        LineWriter {
            core: csv_core::WriterBuilder::new().build(),
            buf: vec![0; 512],
        }
    }

    /// The bytes of one record's line, with its newline (valid until the next call).
    pub fn line<I, T>(&mut self, cells: I) -> &[u8]
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let mut len = 0;
        for (k, cell) in cells.into_iter().enumerate() {
            // A cell is one line of the file and drives no terminal: controls escaped.
            let escaped = super::console::escape_cell(cell.as_ref());
            let mut input: &[u8] = &escaped;
            if k > 0 {
                self.until_written(&mut len, |w, out| w.delimiter(out));
            }
            // A field is written in pieces while the buffer is too small for it.
            loop {
                let (result, read, written) = self.core.field(input, &mut self.buf[len..]);
                input = &input[read..];
                len += written;
                match result {
                    csv_core::WriteResult::InputEmpty => break,
                    csv_core::WriteResult::OutputFull => self.grow(),
                }
            }
        }
        self.until_written(&mut len, |w, out| w.terminator(out));
        &self.buf[..len]
    }

    /// Runs one writer step at `len`, growing the buffer until it fits.
    fn until_written(
        &mut self,
        len: &mut usize,
        mut step: impl FnMut(&mut csv_core::Writer, &mut [u8]) -> (csv_core::WriteResult, usize),
    ) {
        loop {
            let (result, written) = step(&mut self.core, &mut self.buf[*len..]);
            *len += written;
            match result {
                csv_core::WriteResult::InputEmpty => return,
                csv_core::WriteResult::OutputFull => self.grow(),
            }
        }
    }

    fn grow(&mut self) {
        let len = self.buf.len() * 2;
        self.buf.resize(len, 0);
    }
}

/// Writes one record's line to `out` through `writer`.
pub(crate) fn write_line<W: Write, I, T>(
    writer: &mut LineWriter,
    out: &mut W,
    cells: I,
) -> std::io::Result<()>
where
    I: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    out.write_all(writer.line(cells))
}
