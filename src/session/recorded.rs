//! A recorded session log read back for a replay in the app: what each row said of its
//! reading (the columns `replay --headless` copies, `batch::copied_from_input`: timestamp,
//! elapsed_s, device_t_s, source, note, d*, applied_T*), read with the batch's own line parser
//! so a broken line never takes later ones with it. The replayed row keeps these in the new
//! log ([`RecordedRow::keep_in`]); the estimate is new.

use super::batch::{Lines, blank, copied_from_input, header_of, quotes_balanced, trim_line_end};
use super::cells::LineSplitter;
use super::input::{CsvError, FileError};
use super::row::{Columns, RowMeta};
use std::fs::File;
use std::io::{BufReader, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use time::OffsetDateTime;
use time::format_description::well_known::Rfc3339;

/// One row of a recorded log, as the replay keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRow {
    /// Its line in the recorded file (1 is the header).
    pub line_no: usize,
    /// When the reading was received, when the row has a `timestamp`.
    pub timestamp: Option<OffsetDateTime>,
    /// Seconds since the recorded session started, when the row has `elapsed_s`.
    pub elapsed_s: Option<f64>,
    /// The device's own time \[s\], when the row has `device_t_s`.
    pub device_t_s: Option<f64>,
    /// The recorded `source` (`demo`, a port path, `keyboard`), when the file has one.
    pub source: Option<String>,
    /// The recorded note (empty when none).
    pub note: String,
    /// Every reading as recorded (`d1..dN`, then any `aJ`, `fJ`, `tracker_*_mm`) [mm; N for
    /// a load cell].
    pub readings_mm: Vec<f64>,
    /// `applied_T1..Tr` as recorded \[N\] (None: not given).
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

/// How the columns a replay keeps are found in a recorded log's lines.
#[derive(Debug, Clone)]
struct RowParser {
    d_idx: Vec<usize>,
    /// The readings' column names, for a message.
    names: Vec<String>,
    applied_idx: Vec<Option<usize>>,
    t_idx: Option<usize>,
    e_idx: Option<usize>,
    dev_idx: Option<usize>,
    src_idx: Option<usize>,
    note_idx: Option<usize>,
}

impl RowParser {
    /// The row on line `line_no`, or why it cannot be replayed.
    fn parse(
        &self,
        splitter: &mut LineSplitter,
        line_no: usize,
        line: &[u8],
    ) -> Result<RecordedRow, UnreadableRow> {
        if !quotes_balanced(line) {
            return Err(UnreadableRow::UnbalancedQuote);
        }
        let count = splitter.split(line);
        let cells: Vec<String> = (0..count)
            .map(|i| String::from_utf8_lossy(splitter.cell(i, count)).into_owned())
            .collect();
        let text = |i: Option<usize>| i.and_then(|i| cells.get(i)).map(|c| c.trim());
        let number = |i: Option<usize>| text(i).and_then(|c| c.parse::<f64>().ok());
        let readings_mm = self
            .d_idx
            .iter()
            .enumerate()
            .map(|(j, &i)| {
                number(Some(i))
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| UnreadableRow::NotANumber(self.names[j].clone()))
            })
            .collect::<Result<Vec<f64>, UnreadableRow>>()?;
        Ok(RecordedRow {
            line_no,
            timestamp: text(self.t_idx).and_then(|t| OffsetDateTime::parse(t, &Rfc3339).ok()),
            elapsed_s: number(self.e_idx),
            device_t_s: number(self.dev_idx).filter(|t| t.is_finite()),
            source: text(self.src_idx)
                .filter(|s| !s.is_empty())
                .map(String::from),
            note: text(self.note_idx).unwrap_or_default().to_string(),
            readings_mm,
            applied_n: self
                .applied_idx
                .iter()
                .map(|&i| number(i).filter(|t| t.is_finite()))
                .collect(),
        })
    }
}

/// Where a replayable row is in its file: what a recording keeps of each row (32 bytes; the
/// row itself is read again when it is fed).
#[derive(Debug, Clone, Copy, PartialEq)]
struct RowPlace {
    /// Byte offset of the line.
    offset: u64,
    line_no: usize,
    /// [`RecordedRow::elapsed`], for the pace.
    elapsed: f64,
    /// A checksum of the line, to notice a file changed since it was read.
    check: u64,
}

/// FNV-1a of a line.
fn checksum(line: &[u8]) -> u64 {
    line.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Rows kept in their file, read again one by one.
#[derive(Debug)]
struct FileRows {
    path: PathBuf,
    reader: BufReader<File>,
    /// Where `reader` is in the file.
    at: u64,
    places: Vec<RowPlace>,
    parser: RowParser,
    splitter: LineSplitter,
    line: Vec<u8>,
}

impl FileRows {
    /// Row `index` read again (None past the end); an error when the file cannot be read or
    /// no longer has that row as it was.
    fn row(&mut self, index: usize) -> Option<Result<RecordedRow, FileError>> {
        let place = *self.places.get(index)?;
        let fail = |path: &Path, problem| FileError::Csv {
            path: path.to_path_buf(),
            problem,
        };
        let changed = |path: &Path| {
            fail(
                path,
                CsvError::Content(format!(
                    "line {} changed since the replay read it",
                    place.line_no
                )),
            )
        };
        if let Err(e) = self.read_line_at(place.offset) {
            // Where the reader is is unknown now: seek next time.
            self.at = u64::MAX;
            return Some(Err(fail(&self.path, CsvError::Read(e))));
        }
        if checksum(&self.line) != place.check {
            return Some(Err(changed(&self.path)));
        }
        Some(
            self.parser
                .parse(&mut self.splitter, place.line_no, &self.line)
                .map_err(|_| changed(&self.path)),
        )
    }

    /// The line at byte `offset` into `self.line`, without its line end (seeking only when
    /// the reader is elsewhere: a replay reads on from the row before).
    fn read_line_at(&mut self, offset: u64) -> std::io::Result<()> {
        if self.at != offset {
            self.reader.seek(SeekFrom::Start(offset))?;
        }
        let read = super::input::read_line(&mut self.reader, &mut self.line)?;
        self.at = offset + read.map_or(0, |r| r.consumed);
        trim_line_end(&mut self.line);
        Ok(())
    }
}

/// Why a recorded row cannot be replayed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnreadableRow {
    /// A quote opened and never closed.
    #[error("unbalanced quote")]
    UnbalancedQuote,
    /// A reading's cell is empty or not a finite number.
    #[error("{0} is not a number")]
    NotANumber(String),
}

/// The rows of a recorded log, and the lines that could not be replayed (line, why). It
/// keeps where each row is in its file and when it was recorded, not the rows: an hour at
/// 1 kHz is 3.6 million rows (115 MB of places, where the rows were about 1 GB).
#[derive(Debug)]
pub struct Recording {
    file: FileRows,
    /// The lines that could not be replayed: (line number, why).
    pub unreadable: Vec<(usize, String)>,
}

impl Recording {
    /// Rows that can be replayed.
    pub fn len(&self) -> usize {
        self.file.places.len()
    }

    /// Whether no row can be replayed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `index`'s [`RecordedRow::elapsed`] (0 past the end).
    pub fn elapsed(&self, index: usize) -> f64 {
        self.file.places.get(index).map_or(0.0, |p| p.elapsed)
    }

    /// Row `index` (None past the end), read again from the file; an error when the file
    /// cannot be read or no longer has that row as it was.
    pub fn row(&mut self, index: usize) -> Option<Result<RecordedRow, FileError>> {
        self.file.row(index)
    }
}

/// Reads `path` for a robot of `columns`: every row with all of its readings (`d1..dN` and
/// any other channel's) as numbers; the others are listed in `unreadable` with the reason.
/// The rows stay in the file (see [`Recording`]).
pub fn read_recording(path: &Path, columns: &Columns) -> Result<Recording, FileError> {
    let actuating = columns.actuating;
    let open = || super::input::open_input(path);
    let in_err = |problem: CsvError| FileError::Csv {
        path: path.to_path_buf(),
        problem,
    };
    let content = |message: String| in_err(CsvError::Content(message));
    // One line at a time: where each row is, is kept, not the file's text.
    let mut lines = Lines::new(BufReader::new(open()?));
    let mut line = Vec::new();
    if lines
        .next_into(&mut line)
        .map_err(|e| in_err(e.into()))?
        .is_none()
    {
        return Err(content("the file is empty (no header)".into()));
    }
    if let Some(length) = lines.too_long() {
        return Err(content(format!(
            "line 1 (the header): {}",
            super::input::too_long_message(length)
        )));
    }
    let header = header_of(&line).map_err(in_err)?;
    let kept = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .filter(|_| copied_from_input(name))
    };
    let names = columns.reading_names();
    let d_idx: Vec<usize> = names
        .iter()
        .map(|name| {
            kept(name)
                .ok_or_else(|| content(super::batch::missing_reading(name, "", columns.sensing())))
        })
        .collect::<Result<_, _>>()?;
    let parser = RowParser {
        d_idx,
        names,
        applied_idx: (1..=actuating)
            .map(|j| kept(&format!("applied_T{j}")))
            .collect(),
        t_idx: kept("timestamp"),
        e_idx: kept("elapsed_s"),
        dev_idx: kept("device_t_s"),
        src_idx: kept("source"),
        note_idx: kept("note"),
    };
    let mut places = Vec::new();
    let mut unreadable = Vec::new();
    let mut splitter = LineSplitter::new();
    let mut offset = lines.bytes();
    while let Some(line_no) = lines.next_into(&mut line).map_err(|e| in_err(e.into()))? {
        let place_offset = offset;
        offset = lines.bytes();
        if blank(&line) {
            continue;
        }
        if let Some(length) = lines.too_long() {
            unreadable.push((line_no, super::input::too_long_message(length)));
            continue;
        }
        match parser.parse(&mut splitter, line_no, &line) {
            Ok(row) => places.push(RowPlace {
                offset: place_offset,
                line_no,
                elapsed: row.elapsed(),
                check: checksum(&line),
            }),
            Err(why) => unreadable.push((line_no, why.to_string())),
        }
    }
    places.shrink_to_fit();
    Ok(Recording {
        file: FileRows {
            path: path.to_path_buf(),
            reader: BufReader::new(open()?),
            at: 0,
            places,
            parser,
            splitter,
            line,
        },
        unreadable,
    })
}
