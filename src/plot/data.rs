//! Reading a log for plotting: any session log, export, batch or replay output, its columns
//! found by name (optional ones may be absent), checked against the profile, into one column
//! of numbers per quantity. Nothing here draws.

use super::PlotError;
use crate::model::Profile;
use crate::session::input::BoundedLines;
use std::io::Read;
use std::path::Path;

/// What a row's `status` says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `converged`, or an empty status on a row with tensions.
    Converged,
    /// `poor fit`.
    Poor,
    /// `failed`, `refused` or any other status.
    Failed,
    /// `not estimated`, or an empty status without tensions.
    NotEstimated,
}

impl Status {
    fn parse(text: &str, has_tensions: bool) -> Status {
        let t = text.trim().to_ascii_lowercase();
        if t.starts_with("converged") {
            Status::Converged
        } else if t.starts_with("poor") {
            Status::Poor
        } else if t.starts_with("not estimated") {
            Status::NotEstimated
        } else if t.is_empty() && has_tensions {
            Status::Converged
        } else if t.is_empty() {
            Status::NotEstimated
        } else {
            Status::Failed
        }
    }

    /// Whether the row has a fit to plot.
    pub fn has_fit(self) -> bool {
        matches!(self, Status::Converged | Status::Poor)
    }
}

/// The x axis: the log's `elapsed_s`, or the row number when it has none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeAxis {
    /// Seconds since the session started (`elapsed_s`).
    Seconds,
    /// The row number, 1-based (a log without times).
    Row,
}

impl TimeAxis {
    /// The axis title: `elapsed time [s]` or `row`.
    pub fn label(self) -> &'static str {
        match self {
            TimeAxis::Seconds => "elapsed time [s]",
            TimeAxis::Row => "row",
        }
    }

    /// The unit after a value on the axis: ` s`, or nothing for rows.
    pub fn unit(self) -> &'static str {
        match self {
            TimeAxis::Seconds => " s",
            TimeAxis::Row => "",
        }
    }
}

/// A log's rows, one vector per quantity (NaN where a cell is empty).
#[derive(Debug, Clone, Default)]
pub struct SessionData {
    /// The x axis the rows are on (None before a log is read; read as seconds).
    pub time_axis: Option<TimeAxis>,
    /// Seconds (or row numbers), one per row.
    pub t: Vec<f64>,
    /// (row index, text) of the rows with a note.
    pub notes: Vec<(usize, String)>,
    /// Sensing displacements \[mm\], `d[j][row]`.
    pub d: Vec<Vec<f64>>,
    /// Estimated tensions \[N\], `tension[j][row]`.
    pub tension: Vec<Vec<f64>>,
    /// 1-sigma of the tensions \[N\] when the log has `T*_sd`.
    pub tension_sd: Option<Vec<Vec<f64>>>,
    /// Applied tensions \[N\] when the log has `applied_T*` (NaN where not given).
    pub applied: Option<Vec<Vec<f64>>>,
    /// RMS residual of each row \[mm\].
    pub rms_mm: Vec<f64>,
    /// chi2 / dof when the log has both columns.
    pub chi2_dof: Option<Vec<f64>>,
    /// Each row's status.
    pub status: Vec<Status>,
    /// Tip position \[mm\] when the log has `tip_x_mm`, `tip_y_mm`, `tip_z_mm`.
    pub tip: Option<[Vec<f64>; 3]>,
    /// The last line was cut short (a session still being written, or killed) and was left out.
    pub dropped_partial_last_line: bool,
    /// The lines over `session::input::MAX_LINE_BYTES` (a crash tail, binary noise), left out.
    pub overlong_lines: Vec<u64>,
}

impl SessionData {
    /// Rows in all.
    pub fn rows(&self) -> usize {
        self.t.len()
    }

    /// The x axis the rows are on.
    pub fn time_axis(&self) -> TimeAxis {
        self.time_axis.unwrap_or(TimeAxis::Seconds)
    }

    /// The rows with `from <= t <= to` (either bound may be absent).
    pub fn select(&self, from: Option<f64>, to: Option<f64>) -> SessionData {
        let keep: Vec<usize> = (0..self.rows())
            .filter(|&i| {
                let t = self.t[i];
                from.is_none_or(|f| t >= f) && to.is_none_or(|e| t <= e)
            })
            .collect();
        if keep.len() == self.rows() {
            return self.clone();
        }
        let pick = |v: &Vec<f64>| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let pick_all = |v: &Vec<Vec<f64>>| v.iter().map(pick).collect::<Vec<_>>();
        let mut index = vec![usize::MAX; self.rows()];
        for (k, &i) in keep.iter().enumerate() {
            index[i] = k;
        }
        SessionData {
            time_axis: self.time_axis,
            t: pick(&self.t),
            notes: self
                .notes
                .iter()
                .filter(|(i, _)| index[*i] != usize::MAX)
                .map(|(i, n)| (index[*i], n.clone()))
                .collect(),
            d: pick_all(&self.d),
            tension: pick_all(&self.tension),
            tension_sd: self.tension_sd.as_ref().map(pick_all),
            applied: self.applied.as_ref().map(pick_all),
            rms_mm: pick(&self.rms_mm),
            chi2_dof: self.chi2_dof.as_ref().map(pick),
            status: keep.iter().map(|&i| self.status[i]).collect(),
            tip: self
                .tip
                .as_ref()
                .map(|[x, y, z]| [pick(x), pick(y), pick(z)]),
            dropped_partial_last_line: self.dropped_partial_last_line,
            overlong_lines: self.overlong_lines.clone(),
        }
    }

    /// Whether any row in range has a fit.
    pub fn has_estimates(&self) -> bool {
        self.status.iter().any(|s| s.has_fit())
    }

    /// Whether the log has applied tensions in any row.
    pub fn has_applied(&self) -> bool {
        self.applied
            .as_ref()
            .is_some_and(|a| a.iter().any(|c| c.iter().any(|v| v.is_finite())))
    }
}

/// Where each quantity is in the header.
struct Layout {
    elapsed: Option<usize>,
    note: Option<usize>,
    profile: Option<usize>,
    d: Vec<usize>,
    t: Vec<usize>,
    t_sd: Option<Vec<usize>>,
    applied: Option<Vec<usize>>,
    rms: Option<usize>,
    chi2: Option<usize>,
    dof: Option<usize>,
    status: Option<usize>,
    tip: Option<[usize; 3]>,
}

/// The numbers `k` of the columns named `prefix{k}` (and nothing else after the prefix).
fn numbered(header: &[String], prefix: &str, suffix: &str) -> Vec<usize> {
    let mut ks: Vec<usize> = header
        .iter()
        .filter_map(|h| {
            h.strip_prefix(prefix)?
                .strip_suffix(suffix)?
                .parse::<usize>()
                .ok()
        })
        .collect();
    ks.sort_unstable();
    ks
}

impl Layout {
    fn find(header: &[String], profile: &Profile, name: &str) -> Result<Layout, PlotError> {
        let col = |n: &str| header.iter().position(|h| h == n);
        let cols =
            |names: Vec<String>| -> Option<Vec<usize>> { names.iter().map(|n| col(n)).collect() };
        let (n_sens, n_act) = (profile.sensing.len(), profile.actuating.len());
        let d_nums = numbered(header, "d", "");
        let t_nums = numbered(header, "T", "");
        if d_nums.len() != n_sens || t_nums.len() != n_act {
            return Err(PlotError::new(format!(
                "{name}: the log has {} displacement columns (d1..) and {} tension columns (T1..), \
                 the profile '{}' has {n_sens} sensing and {n_act} actuating cables",
                d_nums.len(),
                t_nums.len(),
                profile.name
            )));
        }
        let d = cols((1..=n_sens).map(|j| format!("d{j}")).collect());
        let t = cols((1..=n_act).map(|j| format!("T{j}")).collect());
        let (Some(d), Some(t)) = (d, t) else {
            return Err(PlotError::new(format!(
                "{name}: the displacement and tension columns must be numbered d1..d{n_sens} \
                 and T1..T{n_act}"
            )));
        };
        let tip = match (col("tip_x_mm"), col("tip_y_mm"), col("tip_z_mm")) {
            (Some(x), Some(y), Some(z)) => Some([x, y, z]),
            _ => None,
        };
        Ok(Layout {
            elapsed: col("elapsed_s"),
            note: col("note"),
            profile: col("profile"),
            d,
            t,
            t_sd: cols((1..=n_act).map(|j| format!("T{j}_sd")).collect()),
            applied: cols((1..=n_act).map(|j| format!("applied_T{j}")).collect()),
            rms: col("rms_mm"),
            chi2: col("chi2"),
            dof: col("dof"),
            status: col("status"),
            tip,
        })
    }
}

/// Progress of reading: bytes read of the whole, rows so far.
pub type ReadProgress<'a> = &'a mut dyn FnMut(u64, usize);

/// Reads the log at `path` (checked against `profile`). `progress(bytes, rows)` is called
/// every 16384 rows.
pub fn read_log(
    path: &Path,
    profile: &Profile,
    progress: ReadProgress,
) -> Result<SessionData, PlotError> {
    let name = path.display().to_string();
    let file = crate::session::input::open_input(path).map_err(PlotError::new)?;
    read_csv(
        std::io::BufReader::with_capacity(1 << 20, file),
        &name,
        profile,
        progress,
    )
}

/// One numeric cell: NaN when empty, an error naming line and column when not a number.
fn number(
    record: &csv::ByteRecord,
    idx: usize,
    header: &[String],
    line: u64,
    name: &str,
) -> Result<f64, PlotError> {
    let cell = record.get(idx).unwrap_or(b"");
    let text = std::str::from_utf8(cell).unwrap_or("\u{fffd}").trim();
    if text.is_empty() {
        return Ok(f64::NAN);
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        // A log cablescope wrote never has NaN or infinity (an empty cell is "no value").
        Ok(_) => Err(PlotError::new(format!(
            "{name}: line {line}: {} = '{}' is not a finite number",
            header[idx],
            text.chars().take(40).collect::<String>()
        ))),
        Err(_) => Err(PlotError::new(format!(
            "{name}: line {line}: {} = '{}' is not a number",
            header[idx],
            text.chars().take(40).collect::<String>()
        ))),
    }
}

/// Reads a log from `input`; `name` names it in messages. A line longer than
/// `session::input::MAX_LINE_BYTES` is left out (listed in `overlong_lines`): the parser
/// never holds more of it.
pub fn read_csv<R: Read>(
    input: R,
    name: &str,
    profile: &Profile,
    progress: ReadProgress,
) -> Result<SessionData, PlotError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(true)
        .from_reader(BoundedLines::new(std::io::BufReader::new(input)));
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| PlotError::new(format!("{name}: {e}")))?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(PlotError::new(format!(
            "{name}: the file is empty (no header row)"
        )));
    }
    let layout = Layout::find(&header, profile, name)?;
    let (n_sens, n_act) = (layout.d.len(), layout.t.len());
    let mut data = SessionData {
        time_axis: Some(if layout.elapsed.is_some() {
            TimeAxis::Seconds
        } else {
            TimeAxis::Row
        }),
        d: vec![Vec::new(); n_sens],
        tension: vec![Vec::new(); n_act],
        tension_sd: layout.t_sd.as_ref().map(|_| vec![Vec::new(); n_act]),
        applied: layout.applied.as_ref().map(|_| vec![Vec::new(); n_act]),
        chi2_dof: layout.chi2.and(layout.dof).map(|_| Vec::new()),
        tip: layout.tip.map(|_| [Vec::new(), Vec::new(), Vec::new()]),
        ..SessionData::default()
    };

    let mut record = csv::ByteRecord::new();
    // A short row is used once another row follows it: a short last line is a file still
    // being written (or a killed session) and is left out.
    let mut held: Option<(csv::ByteRecord, u64)> = None;
    while reader
        .read_byte_record(&mut record)
        .map_err(|e| PlotError::new(format!("{name}: {e}")))?
    {
        if record.iter().all(|c| c.iter().all(u8::is_ascii_whitespace)) {
            continue;
        }
        let line = record.position().map_or(0, |p| p.line());
        let start = record.position().map_or(u64::MAX, |p| p.byte());
        if reader.get_ref().cut_lines().binary_search(&start).is_ok() {
            data.overlong_lines.push(line);
            continue;
        }
        if let Some((short, short_line)) = held.take() {
            push_row(
                &mut data, &layout, &short, &header, short_line, name, profile,
            )?;
        }
        if record.len() < header.len() {
            held = Some((record.clone(), line));
            continue;
        }
        push_row(&mut data, &layout, &record, &header, line, name, profile)?;
        if data.rows().is_multiple_of(16384) {
            progress(reader.position().byte(), data.rows());
        }
    }
    data.dropped_partial_last_line = held.is_some();
    progress(reader.position().byte(), data.rows());
    if data.rows() == 0 {
        return Err(PlotError::new(format!("{name}: the log has no rows")));
    }
    Ok(data)
}

fn push_row(
    data: &mut SessionData,
    layout: &Layout,
    record: &csv::ByteRecord,
    header: &[String],
    line: u64,
    name: &str,
    profile: &Profile,
) -> Result<(), PlotError> {
    let num = |idx: usize| number(record, idx, header, line, name);
    let text = |idx: Option<usize>| {
        idx.and_then(|i| record.get(i))
            .map(|c| String::from_utf8_lossy(c).trim().to_string())
            .unwrap_or_default()
    };
    if let Some(p) = layout.profile {
        let cell = text(Some(p));
        if !cell.is_empty() && cell != profile.name {
            return Err(PlotError::new(format!(
                "{name}: line {line} was made with profile '{cell}', not with '{}' (give the \
                 matching --profile)",
                profile.name
            )));
        }
    }
    let row = data.rows();
    // A batch output has the `elapsed_s` column of the one column order, empty when its input
    // had no times: then the rows are numbered, as for a file without the column.
    if row == 0 && layout.elapsed.is_some_and(|i| text(Some(i)).is_empty()) {
        data.time_axis = Some(TimeAxis::Row);
    }
    let seconds = matches!(data.time_axis, Some(TimeAxis::Seconds));
    let t = match layout.elapsed {
        Some(i) if seconds => num(i)?,
        _ => (row + 1) as f64,
    };
    data.t.push(t);
    let note = text(layout.note);
    if !note.is_empty() {
        data.notes.push((row, note));
    }
    for (col, &i) in data.d.iter_mut().zip(&layout.d) {
        col.push(num(i)?);
    }
    let mut any_tension = false;
    for (col, &i) in data.tension.iter_mut().zip(&layout.t) {
        let v = num(i)?;
        any_tension |= v.is_finite();
        col.push(v);
    }
    if let (Some(cols), Some(idx)) = (data.tension_sd.as_mut(), layout.t_sd.as_ref()) {
        for (col, &i) in cols.iter_mut().zip(idx) {
            col.push(num(i)?);
        }
    }
    if let (Some(cols), Some(idx)) = (data.applied.as_mut(), layout.applied.as_ref()) {
        for (col, &i) in cols.iter_mut().zip(idx) {
            col.push(num(i)?);
        }
    }
    data.rms_mm.push(layout.rms.map_or(Ok(f64::NAN), num)?);
    if let (Some(col), Some(c), Some(d)) = (data.chi2_dof.as_mut(), layout.chi2, layout.dof) {
        let (chi2, dof) = (num(c)?, num(d)?);
        col.push(if dof > 0.0 { chi2 / dof } else { f64::NAN });
    }
    if let (Some(cols), Some(idx)) = (data.tip.as_mut(), layout.tip) {
        for (col, i) in cols.iter_mut().zip(idx) {
            col.push(num(i)?);
        }
    }
    let status = Status::parse(&text(layout.status), any_tension);
    // A fit without tensions (every cell empty) is nothing to plot.
    data.status.push(if status.has_fit() && !any_tension {
        Status::Failed
    } else {
        status
    });
    Ok(())
}
