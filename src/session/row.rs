//! One row of the session log: its columns, what a row records, and how its cells are
//! written. The one column order of the session log, exports, batch and replay outputs
//! (docs/files.md, "The session log"): `timestamp, elapsed_s, device_t_s, source, profile, note,
//! d1..dN` and the other readings a profile has (`aJ`, `fJ`, `tracker_x_mm..`), `T1..Tr, T1_sd..Tr_sd`,
//! with the filter on `Tf1..Tfr, Tf1_sd..Tfr_sd, filter_restart`, then `applied_T1..applied_Tr, slack, slack_mode, pinned, rms_mm,
//! chi2, dof, p_value, model_error_mm, status, reason, tip_x_mm, tip_y_mm, tip_z_mm, tip_x_sd_mm, tip_y_sd_mm,
//! tip_z_sd_mm, bend_deg_1..n, plane_deg_1..n, twist_deg_1..n, solve_us`. A number that is not
//! finite, and a value there is not (the sd of a slack cable, the p-value with 0 degrees of
//! freedom), is written as an empty cell, never as `NaN`. Readers find columns by name.

use crate::estimate::{Estimate, Filtered, Quality, SlackChoice};
use crate::model::{ChannelKind, Profile, Robot};
use std::path::Path;
use std::time::Duration;
use time::macros::format_description;
use time::{OffsetDateTime, UtcOffset};

/// Why a log or an export could not be written. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// A file or folder could not be created, written or read.
    #[error("{path}: {message}")]
    File {
        /// The file or folder.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A row's values do not match the log's columns (or a profile copy would not read back
    /// as the same profile).
    #[error("the row does not fit the log's columns: {0}")]
    Columns(String),
    /// An export found no row to write.
    #[error("nothing to export: {0}")]
    Nothing(String),
}

impl LogError {
    pub(crate) fn file(path: &Path, message: impl std::fmt::Display) -> LogError {
        LogError::File {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// The shape of a log's rows: its readings' channels, how many actuating cables and disks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Every reading of a row, in the profile's channel order (the sensing cables first).
    pub readings: Vec<ChannelKind>,
    /// Actuating cables `r`: the `T1..Tr` columns.
    pub actuating: usize,
    /// Disks `n`: the `bend_deg_1..n` columns.
    pub disks: usize,
    /// Whether the rows carry the filter's columns (`Tf1..`, `Tf1_sd..`, `filter_restart`).
    pub filtered: bool,
    /// Whether the rows carry each reading's own reception time (`t_d1_s..`, a gauge per
    /// channel: [`reception_column`]).
    pub received: bool,
}

impl Columns {
    /// The columns of a profile's log: the filter's when the profile has a `[filter]`.
    pub fn for_profile(profile: &Profile) -> Columns {
        Columns {
            readings: profile.channels(),
            actuating: profile.actuating.len(),
            disks: profile.disks.count,
            filtered: profile.filter.is_some(),
            received: false,
        }
    }

    /// The columns of a robot's rows, without the filter's.
    pub fn for_robot(robot: &Robot) -> Columns {
        Columns {
            readings: robot.channels(),
            actuating: robot.actuating.len(),
            disks: robot.n,
            filtered: false,
            received: false,
        }
    }

    /// These columns with the filter's (`true`) or without them.
    pub fn with_filter(mut self, filtered: bool) -> Columns {
        self.filtered = filtered;
        self
    }

    /// These columns with each reading's reception time (`true`) or without them.
    pub fn with_received(mut self, received: bool) -> Columns {
        self.received = received;
        self
    }

    /// The reception-time columns, `t_d1_s..` (empty unless [`Columns::received`]).
    pub fn reception_names(&self) -> Vec<String> {
        if !self.received {
            return Vec::new();
        }
        self.readings.iter().map(|&k| reception_column(k)).collect()
    }

    /// `sensing` sensing cables and no other reading.
    pub fn sensing_only(sensing: usize, actuating: usize, disks: usize) -> Columns {
        Columns {
            readings: (0..sensing).map(ChannelKind::Sensing).collect(),
            actuating,
            disks,
            filtered: false,
            received: false,
        }
    }

    /// How many sensing cables.
    pub fn sensing(&self) -> usize {
        self.readings
            .iter()
            .filter(|k| matches!(k, ChannelKind::Sensing(_)))
            .count()
    }

    /// The readings' columns: `d1..dN`, then `aJ`, `fJ`, `tracker_x_mm`...
    pub fn reading_names(&self) -> Vec<String> {
        self.readings.iter().map(|k| k.column()).collect()
    }

    /// The header row, in the one column order (module documentation).
    pub fn header(&self) -> Vec<String> {
        let numbered = |prefix: &str, count: usize| -> Vec<String> {
            (1..=count).map(|i| format!("{prefix}{i}")).collect()
        };
        let mut h: Vec<String> = [
            "timestamp",
            "elapsed_s",
            "device_t_s",
            "source",
            "profile",
            "note",
        ]
        .map(String::from)
        .to_vec();
        h.extend(self.reading_names());
        h.extend(self.reception_names());
        h.extend(numbered("T", self.actuating));
        h.extend((1..=self.actuating).map(|i| format!("T{i}_sd")));
        if self.filtered {
            h.extend(numbered("Tf", self.actuating));
            h.extend((1..=self.actuating).map(|i| format!("Tf{i}_sd")));
            h.push(FILTER_RESTART.into());
        }
        h.extend(numbered("applied_T", self.actuating));
        h.extend(
            [
                "slack",
                "slack_mode",
                "pinned",
                "rms_mm",
                "chi2",
                "dof",
                "p_value",
                "model_error_mm",
                "status",
                "reason",
                "tip_x_mm",
                "tip_y_mm",
                "tip_z_mm",
                "tip_x_sd_mm",
                "tip_y_sd_mm",
                "tip_z_sd_mm",
            ]
            .map(String::from),
        );
        h.extend(numbered("bend_deg_", self.disks));
        h.extend(numbered("plane_deg_", self.disks));
        h.extend(numbered("twist_deg_", self.disks));
        h.push("solve_us".into());
        h
    }
}

/// The column of the time a reading of a gauge per channel was received, seconds since the
/// session started like `elapsed_s`: `t_d1_s`, `t_a2_s`, `t_px_s`.
pub fn reception_column(kind: ChannelKind) -> String {
    format!("t_{}_s", kind.name())
}

/// Whether `name` is a reception-time column (`t_d1_s`, `t_f2_s`, `t_px_s`).
pub fn is_reception_column(name: &str) -> bool {
    name.strip_prefix("t_")
        .and_then(|rest| rest.strip_suffix("_s"))
        .is_some_and(|channel| {
            matches!(channel, "px" | "py" | "pz")
                || channel.strip_prefix(['d', 'a', 'f']).is_some_and(|digits| {
                    !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
                })
        })
}

/// The column of the cables whose filter restarted at a row (1-based, `;`-separated).
pub const FILTER_RESTART: &str = "filter_restart";

/// Whether `name` is one of the filter's columns (`Tf1`, `Tf1_sd`, `filter_restart`): results
/// of a run, never copied from an input into a new one.
pub fn is_filter_column(name: &str) -> bool {
    name == FILTER_RESTART
        || name.strip_prefix("Tf").is_some_and(|rest| {
            let digits = rest.strip_suffix("_sd").unwrap_or(rest);
            !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
        })
}

/// Whether the slack cables were chosen by the estimator or fixed by the operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SlackMode {
    /// The estimator chose the slack cables.
    #[default]
    Auto,
    /// The operator fixed the slack cables (`--slack`).
    Fixed,
    /// The operator named the driven cables (`--driven`).
    Driven,
}

impl SlackMode {
    /// The mode of an estimator's slack choice.
    pub fn of(choice: &SlackChoice) -> SlackMode {
        match choice {
            SlackChoice::Auto => SlackMode::Auto,
            SlackChoice::Fixed(_) => SlackMode::Fixed,
            SlackChoice::Driven(_) => SlackMode::Driven,
        }
    }

    /// `auto`, `fixed` or `driven`, the `slack_mode` cell.
    pub fn label(self) -> &'static str {
        match self {
            SlackMode::Auto => "auto",
            SlackMode::Fixed => "fixed",
            SlackMode::Driven => "driven",
        }
    }
}

/// What every row carries, whether or not it was estimated.
#[derive(Debug, Clone, PartialEq)]
pub struct RowMeta {
    /// When the reading was received (written in UTC).
    pub timestamp: OffsetDateTime,
    /// Seconds since the session started.
    pub elapsed_s: f64,
    /// The device's own time of the reading (the protocol's `t`) \[s\], when it sent one.
    pub device_t_s: Option<f64>,
    /// How the slack cables of this row's estimate were chosen.
    pub slack_mode: SlackMode,
    /// Where the reading came from: `keyboard`, or a serial port path.
    pub source: String,
    /// The profile's name.
    pub profile: String,
    /// The row's note: the operator's, and what the session adds (a tare taken or cleared).
    pub note: String,
    /// The readings as received, one per channel of the profile ([`Profile::channels`]):
    /// the sensing cables' displacements \[mm\], then any encoders' \[mm\], load cells' \[N\] and
    /// tracker's x, y, z \[mm\].
    pub measured_mm: Vec<f64>,
    /// The tensions applied in a validation run \[N\], one per actuating cable (None: not given).
    pub applied_n: Vec<Option<f64>>,
    /// The model error the readings were weighed with \[mm\], one per sensing cable (empty:
    /// unknown, the cell stays empty).
    pub model_error_mm: Vec<f64>,
}

/// The results of an estimate that found a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct RowValues {
    /// The actuating tensions \[N\].
    pub tensions_n: Vec<f64>,
    /// The slack cables, 1-based.
    pub slack: Vec<usize>,
    /// The other cables at zero (pinned by the bound, by parsimony, or not driven), 1-based.
    pub pinned: Vec<usize>,
    /// RMS of the sensing cables' residuals \[mm\].
    pub rms_mm: f64,
    /// The 1-sigma of each tension \[N\] (None: slack or pinned at zero).
    pub tensions_sd_n: Vec<Option<f64>>,
    /// The fit test: `chi2`, its degrees of freedom and p-value (None when `dof = 0`).
    pub chi2: f64,
    /// Degrees of freedom of the fit test: readings minus free tensions.
    pub dof: usize,
    /// `P(chi2_dof > chi2)`.
    pub p_value: Option<f64>,
    /// The tip position in the base frame, x, y, z \[mm\].
    pub tip_mm: [f64; 3],
    /// The 1-sigma of the tip x, y, z \[mm\].
    pub tip_sd_mm: [f64; 3],
    /// Each disk's bend `theta` \[deg\].
    pub bend_deg: Vec<f64>,
    /// Each disk's bending plane \[deg\].
    pub plane_deg: Vec<f64>,
    /// Each disk's twist \[deg\].
    pub twist_deg: Vec<f64>,
}

/// One row of a session log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// What the row carries whether or not it was estimated.
    pub meta: RowMeta,
    /// `converged`, `poor fit`, `failed`, `refused` (the reading cannot be estimated) or
    /// `not estimated` (the estimator was behind, or the logger stopped).
    pub status: String,
    /// Why a row is not `converged` (empty when it is).
    pub reason: String,
    /// None when nothing was fitted: the numeric result cells stay empty.
    pub values: Option<RowValues>,
    /// Wall time of the estimate \[us\] (None when not estimated).
    pub solve_us: Option<u64>,
    /// The filter's tensions at this row (None: the filter is off, or the row has no fit).
    pub filtered: Option<Filtered>,
    /// When each reading was received, seconds since the session started \[s\] (None: that
    /// gauge was out); empty unless the sample was assembled from a gauge per channel.
    pub received_s: Vec<Option<f64>>,
}

impl LogRow {
    /// The row of an estimate that took `solve` (the wall time the operator waited).
    pub fn from_estimate(meta: RowMeta, estimate: &Estimate, solve: Duration) -> LogRow {
        let (status, values) = match &estimate.quality {
            Quality::Failed(_) => ("failed".to_string(), None),
            q => {
                let per_disk = |f: fn(&crate::model::DiskReport) -> f64| {
                    estimate.disks.iter().map(f).collect::<Vec<f64>>()
                };
                let values = RowValues {
                    tensions_n: estimate.tensions_n.clone(),
                    slack: estimate.slack_numbers(),
                    pinned: estimate.pinned_numbers(),
                    rms_mm: estimate.rms_mm,
                    tensions_sd_n: estimate.tensions_sd_n.clone(),
                    chi2: estimate.chi2,
                    dof: estimate.dof,
                    p_value: estimate.p_value,
                    tip_mm: estimate.tip_mm,
                    tip_sd_mm: estimate.tip_sd_mm,
                    bend_deg: per_disk(|d| d.bend_deg),
                    plane_deg: per_disk(|d| d.plane_deg),
                    twist_deg: per_disk(|d| d.twist_deg),
                };
                (q.label().to_string(), Some(values))
            }
        };
        LogRow {
            meta,
            status,
            reason: estimate.reason().unwrap_or("").to_string(),
            values,
            solve_us: Some(u64::try_from(solve.as_micros()).unwrap_or(u64::MAX)),
            filtered: None,
            received_s: Vec::new(),
        }
    }

    /// A reading that was recorded but not estimated (for example while the estimator was
    /// behind a stream); `reason` says why.
    pub fn not_estimated(meta: RowMeta, reason: &str) -> LogRow {
        LogRow {
            meta,
            status: "not estimated".into(),
            reason: reason.to_string(),
            values: None,
            solve_us: None,
            filtered: None,
            received_s: Vec::new(),
        }
    }

    /// A reading the estimator refused (it cannot be estimated at all); `reason` says why.
    pub fn refused(meta: RowMeta, reason: &str) -> LogRow {
        LogRow {
            meta,
            status: "refused".into(),
            reason: reason.to_string(),
            values: None,
            solve_us: None,
            filtered: None,
            received_s: Vec::new(),
        }
    }

    /// Whether the row has a note (not only spaces).
    pub fn has_note(&self) -> bool {
        !self.meta.note.trim().is_empty()
    }

    /// The row's cells, checked against `columns`.
    pub fn record(&self, columns: &Columns) -> Result<Vec<String>, LogError> {
        let mut cells = Cells::new();
        self.record_into(columns, &mut cells)?;
        Ok(cells.iter().map(str::to_string).collect())
    }

    /// The row's cells into `r` (cleared first), checked against `columns`.
    pub fn record_into(&self, columns: &Columns, r: &mut Cells) -> Result<(), LogError> {
        let m = &self.meta;
        let check = |what: &str, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(LogError::Columns(format!(
                    "{got} {what} for {expected} columns"
                )))
            }
        };
        check("readings", m.measured_mm.len(), columns.readings.len())?;
        check("applied tensions", m.applied_n.len(), columns.actuating)?;
        if let Some(v) = &self.values {
            check("tensions", v.tensions_n.len(), columns.actuating)?;
            check("tension sds", v.tensions_sd_n.len(), columns.actuating)?;
            for (what, list) in [
                ("bend angles", &v.bend_deg),
                ("bending planes", &v.plane_deg),
                ("twists", &v.twist_deg),
            ] {
                check(what, list.len(), columns.disks)?;
            }
        }

        r.clear();
        r.push(&timestamp_rfc3339(m.timestamp));
        r.number(m.elapsed_s, 3);
        r.maybe(m.device_t_s, 6);
        r.push(&m.source);
        r.push(&m.profile);
        r.one_line(&m.note);
        for &d in &m.measured_mm {
            r.number(d, 6);
        }
        if columns.received {
            if !self.received_s.is_empty() {
                check(
                    "reception times",
                    self.received_s.len(),
                    columns.readings.len(),
                )?;
            }
            for j in 0..columns.readings.len() {
                r.maybe(self.received_s.get(j).copied().flatten(), 3);
            }
        }
        match &self.values {
            Some(v) => {
                for &t in &v.tensions_n {
                    r.number(t, 6);
                }
                for &sd in &v.tensions_sd_n {
                    r.maybe(sd, 6);
                }
            }
            None => r.blanks(2 * columns.actuating),
        }
        if columns.filtered {
            match self
                .filtered
                .as_ref()
                .filter(|f| f.tensions_n.len() == columns.actuating)
            {
                Some(f) => {
                    for &t in &f.tensions_n {
                        r.number(t, 6);
                    }
                    for &sd in &f.sd_n {
                        r.maybe(sd, 6);
                    }
                    r.joined_plus_one(&f.restarted, ';');
                }
                None => r.blanks(2 * columns.actuating + 1),
            }
        }
        for &a in &m.applied_n {
            r.maybe(a, 6);
        }
        let mode = m.slack_mode.label();
        match &self.values {
            Some(v) => {
                r.joined(&v.slack, ';');
                r.push(mode);
                r.joined(&v.pinned, ';');
                r.number(v.rms_mm, 6);
                r.number(v.chi2, 4);
                r.display(v.dof);
                // A p-value in four significant digits (`3.1416e-2`): it spans many decades.
                match v.p_value.filter(|p| p.is_finite()) {
                    Some(p) => r.formatted(format_args!("{p:.4e}")),
                    None => r.blanks(1),
                }
                r.one_or_each(&m.model_error_mm, 4);
                r.push(&self.status);
                r.one_line(&self.reason);
                for &x in v.tip_mm.iter().chain(&v.tip_sd_mm) {
                    r.number(x, 6);
                }
                for list in [&v.bend_deg, &v.plane_deg, &v.twist_deg] {
                    for &a in list {
                        r.number(a, 6);
                    }
                }
            }
            None => {
                r.blanks(1);
                r.push(mode);
                r.blanks(5);
                r.one_or_each(&m.model_error_mm, 4);
                r.push(&self.status);
                r.one_line(&self.reason);
                r.blanks(6 + 3 * columns.disks);
            }
        }
        match self.solve_us {
            Some(us) => r.display(us),
            None => r.blanks(1),
        }
        Ok(())
    }
}

/// The cells of one row in one reused text buffer: a row is written without a string per
/// cell (a batch formats tens of thousands of rows of about 60 cells).
#[derive(Debug, Default, Clone)]
pub struct Cells {
    text: String,
    /// Where each cell ends in `text`.
    ends: Vec<usize>,
}

impl Cells {
    /// No cells.
    pub fn new() -> Cells {
        Cells::default()
    }

    /// Removes every cell, keeping the buffer.
    pub fn clear(&mut self) {
        self.text.clear();
        self.ends.clear();
    }

    /// Cells in all.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Whether there is no cell.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Cell `k`, if there is one.
    pub fn get(&self, k: usize) -> Option<&str> {
        let end = *self.ends.get(k)?;
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        Some(&self.text[start..end])
    }

    /// The cells in order.
    pub fn iter(&self) -> impl Iterator<Item = &str> {
        (0..self.len()).filter_map(|k| self.get(k))
    }

    fn end_cell(&mut self) {
        self.ends.push(self.text.len());
    }

    /// Adds a cell of `text`.
    pub fn push(&mut self, text: &str) {
        self.text.push_str(text);
        self.end_cell();
    }

    fn blanks(&mut self, n: usize) {
        for _ in 0..n {
            self.end_cell();
        }
    }

    fn formatted(&mut self, args: std::fmt::Arguments) {
        // Writing to a String cannot fail.
        let _ = std::fmt::Write::write_fmt(&mut self.text, args);
        self.end_cell();
    }

    fn display(&mut self, x: impl std::fmt::Display) {
        self.formatted(format_args!("{x}"));
    }

    /// `x` at `decimals` decimals; empty when not finite; never `-0.000`.
    pub fn number(&mut self, x: f64, decimals: usize) {
        if !x.is_finite() {
            return self.end_cell();
        }
        if !push_fixed(&mut self.text, x, decimals) {
            push_formatted(&mut self.text, x, decimals);
        }
        self.end_cell();
    }

    fn maybe(&mut self, x: Option<f64>, decimals: usize) {
        match x {
            Some(x) => self.number(x, decimals),
            None => self.end_cell(),
        }
    }

    /// A cell on one line: line breaks become spaces (a row is always one line of the file).
    fn one_line(&mut self, text: &str) {
        for c in text.chars() {
            self.text.push(if c == '\n' || c == '\r' { ' ' } else { c });
        }
        self.end_cell();
    }

    /// `items` joined by `sep` in one cell.
    /// One number when every value is the same (`0.2300`), else each joined by `;`; empty
    /// when there are none.
    fn one_or_each(&mut self, values: &[f64], decimals: usize) {
        let all_same = values.windows(2).all(|w| w[0] == w[1]);
        let shown = if all_same {
            &values[..values.len().min(1)]
        } else {
            values
        };
        for (k, &x) in shown.iter().enumerate() {
            if k > 0 {
                self.text.push(';');
            }
            if x.is_finite() && !push_fixed(&mut self.text, x, decimals) {
                push_formatted(&mut self.text, x, decimals);
            }
        }
        self.end_cell();
    }

    fn joined(&mut self, items: &[usize], sep: char) {
        self.joined_from(items, sep, 0);
    }

    /// 0-based cables as 1-based numbers joined by `sep` in one cell.
    fn joined_plus_one(&mut self, items: &[usize], sep: char) {
        self.joined_from(items, sep, 1);
    }

    fn joined_from(&mut self, items: &[usize], sep: char, first: usize) {
        for (k, x) in items.iter().enumerate() {
            if k > 0 {
                self.text.push(sep);
            }
            let _ = std::fmt::Write::write_fmt(&mut self.text, format_args!("{}", x + first));
        }
        self.end_cell();
    }
}

/// One CSV record as the bytes of one line (with its newline).
pub(crate) fn csv_line<I, T>(cells: I) -> Vec<u8>
where
    I: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    super::cells::LineWriter::new().line(cells).to_vec()
}

/// RFC 3339 in UTC with milliseconds: `2025-03-01T14:05:09.250Z`.
pub fn timestamp_rfc3339(t: OffsetDateTime) -> String {
    let fmt =
        format_description!("[year]-[month]-[day]T[hour]:[minute]:[second].[subsecond digits:3]Z");
    t.to_offset(UtcOffset::UTC).format(fmt).unwrap_or_default()
}

/// `session-YYYYMMDD-HHMMSS` of `t` in UTC: the stem of a session's file names.
pub fn session_stem(t: OffsetDateTime) -> String {
    let fmt = format_description!("session-[year][month][day]-[hour][minute][second]");
    t.to_offset(UtcOffset::UTC).format(fmt).unwrap_or_default()
}

/// Appends `x` at `decimals` decimals as the formatter writes it, without the sign of a value
/// that rounds to zero (never `-0.000`).
pub fn push_formatted(text: &mut String, x: f64, decimals: usize) {
    let start = text.len();
    let _ = std::fmt::Write::write_fmt(text, format_args!("{x:.decimals$}"));
    let cell = &text[start..];
    if cell.starts_with('-') && cell[1..].bytes().all(|b| b == b'0' || b == b'.') {
        text.remove(start);
    }
}

/// Powers of ten exact in `f64`, for [`push_fixed`].
pub const POW10: [f64; 10] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];

/// Appends finite `x` rounded to `decimals` (at most 9) places, byte for byte what
/// [`push_formatted`] writes, by integer arithmetic: `|x| 10^d` is one multiplication with a
/// relative error of at most 2^-53, so its rounding to an integer is the exact one unless its
/// fraction lies within that error of one half. Then,
/// and for values too large for the integer, nothing is written and false returned (the caller
/// formats it with [`push_formatted`]).
pub fn push_fixed(text: &mut String, x: f64, decimals: usize) -> bool {
    let Some(&scale) = POW10.get(decimals) else {
        return false;
    };
    let y = x.abs() * scale;
    if y >= 4e15 {
        return false;
    }
    let whole = y.floor();
    // Exact: `y` and `whole` are within a factor of two, or `whole` is 0.
    let frac = y - whole;
    if (frac - 0.5).abs() <= y * 2.3e-16 {
        return false;
    }
    let n = whole as u64 + u64::from(frac > 0.5);
    // Written backwards into one buffer: the fraction's digits, the point, the whole part.
    let mut buf = [0u8; 32];
    let mut i = buf.len();
    let mut v = n;
    for _ in 0..decimals {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
    }
    if decimals > 0 {
        i -= 1;
        buf[i] = b'.';
    }
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    if n != 0 && x < 0.0 {
        i -= 1;
        buf[i] = b'-';
    }
    text.push_str(std::str::from_utf8(&buf[i..]).expect("ASCII digits"));
    true
}
