//! `cablescope calibrate`: fit a profile to runs with known tensions (CSV files with `d1..dN`,
//! the profile's other readings `aJ`, `fJ`, `tracker_x_mm..`, and `applied_T1..Tr`, or the
//! tensions of the load cells with `--applied-from-load-cells`), print the before/after table (or JSON), and write the calibrated
//! profile: the input profile's TOML with the fitted values replaced and a comment block on
//! top, written under a temporary name and renamed into place.

use crate::estimate::calibrate::{
    CalibrateOptions, Calibration, FitItem, MAX_FIT_ROWS, RowSample, RunRow, TensionErrors,
    calibrate, plan,
};
use crate::model::Profile;
use crate::model::profile::BUILTIN_PROFILES;
use crate::model::profile::{MODEL_ERROR_MM_RANGE, NOISE_MM_RANGE, check_range};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `cablescope calibrate`.
#[derive(Debug, Clone, clap::Args)]
pub struct CalibrateArgs {
    /// The profile to calibrate: a file or a built-in name (single-3, single-4, two-6);
    /// required (before or after the subcommand).
    #[arg(long, default_value = "", hide_default_value = true)]
    pub profile: String,
    /// CSV files with d1..dN (mm, as received) and applied_T1..Tr (N): session logs, exports,
    /// batch files.
    #[arg(long, num_args = 1.., required_unless_present = "plan")]
    pub input: Vec<PathBuf>,
    /// What to fit, comma-separated: mu, mu-per-segment, stiffness, gravity-roll, offsets,
    /// gains (of the sensing cables), encoder-gains, encoder-offsets, stretch,
    /// load-cell-gains, load-cell-offsets, tracker-translation; or none (the model error
    /// alone).
    #[arg(long, default_value = "mu,stiffness,offsets")]
    pub fit: String,
    /// Folds of the cross-validation (default 5; leave-one-out under 10 rows).
    #[arg(long)]
    pub folds: Option<usize>,
    /// Where to write the calibrated profile (TOML).
    #[arg(long, required_unless_present = "plan")]
    pub output: Option<PathBuf>,
    /// Print the few loads to run that determine the --fit parameters (sd under 5 %), with
    /// the sd each will have at the declared noise and model error; nothing is read or written.
    #[arg(long, conflicts_with_all = ["input", "output", "folds", "force"])]
    pub plan: bool,
    /// The model error a --plan assumes (mm) (default: the profile's model_error_mm).
    #[arg(long, requires = "plan", allow_hyphen_values = true)]
    pub model_error_mm: Option<f64>,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The instrument noise of every sensing channel (mm) instead of the profile's noise_mm
    /// (the other channels keep their own).
    #[arg(long, allow_hyphen_values = true)]
    pub noise_mm: Option<f64>,
    /// Take each row's known tension of a cable with a load cell from the load cell (its fJ,
    /// corrected by the profile's load_cell_gain and load_cell_offset_n) instead of
    /// applied_TJ; the load cells are then no reading of the fit.
    #[arg(long, conflicts_with = "plan")]
    pub applied_from_load_cells: bool,
    /// Levenberg-Marquardt iterations at most, per fit.
    #[arg(long, default_value_t = 100)]
    pub max_iterations: usize,
}

/// What was read from the input files.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct RunsRead {
    /// The input files, as named.
    pub files: Vec<String>,
    /// Rows with every reading and every applied tension.
    pub rows: usize,
    /// Rows skipped because an applied tension was empty.
    pub without_applied: usize,
    /// Rows skipped because a reading was empty.
    pub without_readings: usize,
    /// Rows skipped because a cell was not a number (or the CSV line was unreadable).
    pub non_numeric: usize,
    /// Rows fitted: all of them, or every `stride`-th of more than [`MAX_FIT_ROWS`].
    pub fitted: usize,
    /// 1, or the step between the rows fitted of more than [`MAX_FIT_ROWS`].
    pub stride: usize,
}

/// The numbered columns `prefix1..prefixK` of a header: their positions, in number order.
fn numbered(header: &csv::StringRecord, prefix: &str) -> Result<Vec<usize>, usize> {
    let mut found: Vec<(usize, usize)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| {
            h.trim()
                .strip_prefix(prefix)
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n >= 1)
                .map(|n| (n, i))
        })
        .collect();
    found.sort_unstable();
    for (k, (n, _)) in found.iter().enumerate() {
        if *n != k + 1 {
            return Err(k + 1);
        }
    }
    Ok(found.into_iter().map(|(_, i)| i).collect())
}

/// Where a row's applied tension comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum AppliedFrom {
    /// The `applied_Tj` column.
    Column(usize),
    /// The load cell's `fj` column, corrected by its gain `a` and offset `o`: `(f - o) / a`.
    LoadCell {
        column: usize,
        gain: f64,
        offset: f64,
    },
}

/// Reads the rows with known tensions of one CSV input into `sample` (bounded: the input is
/// read a line at a time, a line longer than the readers' bound is left out as unreadable).
/// `name` names the file in messages. The readings are every channel of `profile` (`d1..dN`,
/// then `aJ`, `fJ`, `tracker_x_mm..`); with `from_load_cells` a cable with a load cell takes
/// its known tension from it (its `fJ` corrected by the profile's load-cell gain and offset)
/// instead of from `applied_TJ`, and `profile` is the one to calibrate, without its load
/// cells ([`without_load_cells`]), as `fJ` is then not a reading of the fit.
pub fn read_runs(
    name: &str,
    input: impl std::io::Read,
    profile: &Profile,
    from_load_cells: Option<&Profile>,
    read: &mut RunsRead,
    sample: &mut RowSample,
) -> Result<(), String> {
    let bounded = crate::session::input::BoundedLines::new(std::io::BufReader::new(input));
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bounded);
    let header = reader
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .clone();
    let (n, r) = (profile.sensing.len(), profile.actuating.len());
    let d = numbered(&header, "d").map_err(|k| format!("{name}: the header has no column d{k}"))?;
    if d.len() != n {
        return Err(format!(
            "{name}: {} reading columns (d1..d{}), but the profile {} has {n} sensing cables",
            d.len(),
            d.len(),
            profile.name
        ));
    }
    let column = |wanted: &str| header.iter().position(|h| h == wanted);
    // The other channels' columns, by name.
    let mut readings = d;
    for kind in profile.channels().into_iter().skip(n) {
        let wanted = kind.column();
        readings.push(column(&wanted).ok_or_else(|| {
            format!(
                "{name}: no column {wanted}, a reading of the profile {} ({})",
                profile.name,
                match kind {
                    crate::model::ChannelKind::Encoder(j) =>
                        format!("the encoder of cable {}", j + 1),
                    crate::model::ChannelKind::LoadCell(j) =>
                        format!("the load cell of cable {}", j + 1),
                    _ => "the tip tracker".to_string(),
                }
            )
        })?);
    }
    let applied: Vec<AppliedFrom> = match from_load_cells {
        None => {
            let t = numbered(&header, "applied_T")
                .map_err(|k| format!("{name}: the header has no column applied_T{k}"))?;
            if t.is_empty() {
                return Err(format!(
                    "{name}: no applied_T1..applied_T{r} columns: calibration needs rows with \
                     known tensions"
                ));
            }
            if t.len() != r {
                return Err(format!(
                    "{name}: {} applied tension columns, but the profile {} has {r} actuating \
                     cables",
                    t.len(),
                    profile.name
                ));
            }
            t.into_iter().map(AppliedFrom::Column).collect()
        }
        Some(with_cells) => (0..r)
            .map(|j| {
                let cable = &with_cells.actuating[j];
                let f = format!("f{}", j + 1);
                match (cable.load_cell_noise_n.is_some(), column(&f)) {
                    (true, Some(c)) => Ok(AppliedFrom::LoadCell {
                        column: c,
                        gain: cable.load_cell_gain,
                        offset: cable.load_cell_offset_n,
                    }),
                    (true, None) => Err(format!(
                        "{name}: no column {f}, the load cell the tension of cable {} comes from",
                        j + 1
                    )),
                    (false, _) => column(&format!("applied_T{}", j + 1))
                        .map(AppliedFrom::Column)
                        .ok_or_else(|| {
                            format!(
                                "{name}: no column applied_T{0}: cable {0} has no load cell to \
                                 take its tension from",
                                j + 1
                            )
                        }),
                }
            })
            .collect::<Result<_, _>>()?,
    };
    read.files.push(name.to_string());
    let mut rows = 0;
    for (i, record) in reader.records().enumerate() {
        let Ok(record) = record else {
            read.non_numeric += 1;
            continue;
        };
        let cell = |k: usize| -> Option<Result<f64, ()>> {
            let c = record.get(k).unwrap_or("").trim();
            (!c.is_empty()).then(|| c.parse::<f64>().map_err(|_| ()))
        };
        let dc: Vec<_> = readings.iter().map(|&k| cell(k)).collect();
        let tc: Vec<_> = applied
            .iter()
            .map(|from| match *from {
                AppliedFrom::Column(k) => cell(k),
                AppliedFrom::LoadCell {
                    column,
                    gain,
                    offset,
                } => cell(column).map(|v| v.map(|f| (f - offset) / gain)),
            })
            .collect();
        if dc.iter().chain(&tc).any(|c| matches!(c, Some(Err(())))) {
            read.non_numeric += 1;
            continue;
        }
        if tc.iter().any(Option::is_none) {
            read.without_applied += 1;
            continue;
        }
        if dc.iter().any(Option::is_none) {
            read.without_readings += 1;
            continue;
        }
        let value = |c: &Option<Result<f64, ()>>| (*c).and_then(Result::ok).unwrap_or(0.0);
        sample.push(RunRow {
            readings_mm: dc.iter().map(value).collect(),
            applied_n: tc.iter().map(value).collect(),
            origin: format!("{name} row {}", i + 1),
        });
        rows += 1;
    }
    read.rows += rows;
    Ok(())
}

/// `profile` without its load cells: the profile a calibration fits when the known tensions
/// come from them (`--applied-from-load-cells`), their readings then being no test of the
/// fit. The calibrated profile keeps them (its TOML is the input's, edited).
pub fn without_load_cells(profile: &Profile) -> Profile {
    let mut p = profile.clone();
    for c in &mut p.actuating {
        c.load_cell_noise_n = None;
    }
    p
}

fn profile_and_text(spec: &str) -> Result<(Profile, String, String), String> {
    let (profile, path) = Profile::resolve(spec).map_err(|e| e.to_string())?;
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            Ok((profile, text, p.display().to_string()))
        }
        None => {
            let text = BUILTIN_PROFILES
                .iter()
                .find(|(n, _)| *n == spec)
                .map(|(_, t)| t.to_string())
                .unwrap_or_else(|| profile.to_toml_string());
            Ok((profile, text, format!("built-in {spec}")))
        }
    }
}

/// A number rounded to 7 significant digits (what the profile file shows).
fn round7(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 6 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    if scale.is_finite() && scale > 0.0 {
        (x * scale).round() / scale
    } else {
        x
    }
}

/// A TOML float of `x` to 7 significant digits, in exponent form when large or small
/// (`1.786269e11`, as the profiles write moduli).
fn toml_number(x: f64) -> toml_edit::Value {
    let r = round7(x);
    let mut text = if r != 0.0 && (r.abs() >= 1e6 || r.abs() < 1e-4) {
        format!("{r:e}")
    } else {
        format!("{r}")
    };
    if !text.contains(['.', 'e', 'i', 'n']) {
        text.push_str(".0");
    }
    text.parse::<toml_edit::Value>()
        .unwrap_or_else(|_| toml_edit::Value::from(r))
}

/// Sets `key` of `table` to `value`, keeping the old value's comments and spacing.
fn set_value(table: &mut toml_edit::Table, key: &str, value: toml_edit::Value) {
    match table.get_mut(key).and_then(|i| i.as_value_mut()) {
        Some(old) => {
            let decor = old.decor().clone();
            *old = value;
            *old.decor_mut() = decor;
        }
        None => {
            table.insert(key, toml_edit::Item::Value(value));
        }
    }
}

fn table<'a>(
    doc: &'a mut toml_edit::DocumentMut,
    key: &str,
) -> Result<&'a mut toml_edit::Table, String> {
    doc.get_mut(key)
        .and_then(|i| i.as_table_mut())
        .ok_or_else(|| format!("the profile's TOML has no [{key}] table"))
}

fn tables<'a>(
    doc: &'a mut toml_edit::DocumentMut,
    key: &str,
) -> Result<&'a mut toml_edit::ArrayOfTables, String> {
    doc.get_mut(key)
        .and_then(|i| i.as_array_of_tables_mut())
        .ok_or_else(|| format!("the profile's TOML has no [[{key}]] tables"))
}

/// The input TOML with the values of `after` where they differ from `before`.
fn edited_toml(text: &str, before: &Profile, after: &Profile) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e| format!("the profile's TOML: {e}"))?;
    let f = toml_number;
    {
        let core = table(&mut doc, "core")?;
        if after.core.youngs_modulus_pa != before.core.youngs_modulus_pa {
            set_value(core, "youngs_modulus_pa", f(after.core.youngs_modulus_pa));
            set_value(core, "shear_modulus_pa", f(after.core.shear_modulus_pa));
        }
    }
    {
        let env = table(&mut doc, "environment")?;
        if after.environment.friction_coefficient != before.environment.friction_coefficient {
            set_value(
                env,
                "friction_coefficient",
                f(after.environment.friction_coefficient),
            );
        }
        if after.environment.gravity_mps2 != before.environment.gravity_mps2 {
            let g: toml_edit::Array = after
                .environment
                .gravity_mps2
                .iter()
                .map(|&x| round7(x))
                .collect();
            set_value(env, "gravity_mps2", toml_edit::Value::Array(g));
        }
    }
    {
        let act = tables(&mut doc, "actuating")?;
        for (k, (b, a)) in before.actuating.iter().zip(&after.actuating).enumerate() {
            let t = act
                .get_mut(k)
                .ok_or("the profile's TOML lacks an [[actuating]] table")?;
            if a.friction_coefficient != b.friction_coefficient {
                match a.friction_coefficient {
                    Some(mu) => set_value(t, "friction_coefficient", f(mu)),
                    None => {
                        t.remove("friction_coefficient");
                    }
                }
            }
            // The encoder's and the load cell's calibrated values.
            for (key, after, before) in [
                ("encoder_gain", a.encoder_gain, b.encoder_gain),
                (
                    "encoder_offset_mm",
                    a.encoder_offset_mm,
                    b.encoder_offset_mm,
                ),
                ("stretch_mm_per_n", a.stretch_mm_per_n, b.stretch_mm_per_n),
                ("load_cell_gain", a.load_cell_gain, b.load_cell_gain),
                (
                    "load_cell_offset_n",
                    a.load_cell_offset_n,
                    b.load_cell_offset_n,
                ),
            ] {
                if after != before {
                    set_value(t, key, f(after));
                }
            }
        }
    }
    if let (Some(b), Some(a)) = (&before.tracker, &after.tracker)
        && a.translation_mm != b.translation_mm
    {
        let t = table(&mut doc, "tracker")?;
        let shift: toml_edit::Array = a.translation_mm.iter().map(|&x| round7(x)).collect();
        set_value(t, "translation_mm", toml_edit::Value::Array(shift));
    }
    {
        let sens = tables(&mut doc, "sensing")?;
        for (k, (b, a)) in before.sensing.iter().zip(&after.sensing).enumerate() {
            let t = sens
                .get_mut(k)
                .ok_or("the profile's TOML lacks a [[sensing]] table")?;
            if a.gain != b.gain {
                set_value(t, "gain", f(a.gain));
            }
            if a.offset_mm != b.offset_mm {
                set_value(t, "offset_mm", f(a.offset_mm));
            }
            if a.model_error_mm.is_none() {
                t.remove("model_error_mm");
            }
        }
    }
    if after.measurement.model_error_mm != before.measurement.model_error_mm
        || before.sensing.iter().any(|c| c.model_error_mm.is_some())
    {
        if doc.get("measurement").is_none() {
            doc.insert(
                "measurement",
                toml_edit::Item::Table(toml_edit::Table::new()),
            );
        }
        let m = table(&mut doc, "measurement")?;
        set_value(m, "model_error_mm", f(after.measurement.model_error_mm));
    }
    Ok(doc.to_string())
}

fn list(v: &[f64], digits: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.digits$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The comment block on top of the written profile.
fn comment_block(c: &Calibration, read: &RunsRead, source: &str, date: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Calibrated by cablescope calibrate on {date} from {source}"
    );
    let _ = writeln!(
        s,
        "# runs: {} ({} rows with known tensions{})",
        read.files.join(", "),
        c.rows,
        if read.stride > 1 {
            format!(", every {}th of {}", read.stride, read.rows)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "# fit: {}; instrument noise {} mm",
        fit_names(&c.fit),
        list(&c.noise_mm, 3)
    );
    let _ = writeln!(s, "# {}", model_error_line(c));
    for p in &c.parameters {
        let _ = writeln!(
            s,
            "#   {:<20} {:>12.6} -> {:>12.6} +- {:.6}{}",
            p.key,
            p.before,
            p.after,
            p.sd,
            if p.determined {
                ""
            } else {
                "  (not determined)"
            }
        );
    }
    let _ = writeln!(
        s,
        "# RMS per channel (mm): before {}; after {}",
        list(&c.before.rms_mm, 4),
        list(&c.after.rms_mm, 4)
    );
    let _ = writeln!(
        s,
        "# chi2/dof: before {:.3}, after {:.3}",
        c.before.chi2_per_dof, c.after.chi2_per_dof
    );
    if let Some(cv) = &c.cross_validation {
        let _ = writeln!(
            s,
            "# {}-fold tension error p95 (N): uncalibrated {:.4}, calibrated {:.4}; 95 % \
             interval coverage: uncalibrated {}, calibrated {}",
            cv.folds,
            cv.uncalibrated.p95_n,
            cv.calibrated.p95_n,
            coverage(&cv.uncalibrated),
            coverage(&cv.calibrated)
        );
    }
    s.push('\n');
    s
}

/// `mu, stiffness`, or `none (model error only)`.
fn fit_names(fit: &[FitItem]) -> String {
    if fit.is_empty() {
        return "none (model error only)".into();
    }
    let names: Vec<&str> = fit.iter().map(|f| f.name()).collect();
    names.join(", ")
}

/// `model error 0.23 mm (95 %: 0.15-0.41 mm), from chi2 843.1 at 9 dof` or that none is
/// needed.
fn model_error_line(c: &Calibration) -> String {
    let m = &c.model_error;
    let mm = crate::estimate::short_mm;
    if m.model_error_mm > 0.0 {
        format!(
            "model error {} mm (95 %: {}-{} mm), from chi2 {:.1} with the instrument noise alone \
             at {} dof (limit {:.1})",
            mm(m.model_error_mm),
            mm(m.low_mm),
            mm(m.high_mm),
            m.chi2_noise_only,
            m.dof,
            m.limit
        )
    } else {
        format!(
            "model error 0: the instrument noise explains the residuals (chi2 {:.1} at {} dof, \
             limit {:.1}; at most {} mm at 95 %)",
            m.chi2_noise_only,
            m.dof,
            m.limit,
            mm(m.high_mm)
        )
    }
}

/// `19 of 20 (95 %)` of the driven tensions inside their 95 % interval.
fn coverage(e: &TensionErrors) -> String {
    if e.driven == 0 {
        return "none driven".into();
    }
    format!("{} of {} ({:.0} %)", e.covered, e.driven, e.coverage_pct)
}

/// The report as a person reads it.
pub fn report_text(c: &Calibration, read: &RunsRead) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "calibrated {} on {} rows with known tensions, {} readings (fit: {}; instrument noise \
         {} mm)",
        c.profile_name,
        c.rows,
        c.readings,
        fit_names(&c.fit),
        list(&c.noise_mm, 3)
    );
    let _ = writeln!(s, "{}", model_error_line(c));
    if read.stride > 1 {
        let _ = writeln!(
            s,
            "fitted on {} of {} rows with known tensions (every {}th, spread evenly over all; \
             at most {MAX_FIT_ROWS} are fitted)",
            read.fitted, read.rows, read.stride
        );
    }
    let skipped = read.without_applied + read.without_readings + read.non_numeric;
    if skipped > 0 {
        let _ = writeln!(
            s,
            "skipped {skipped} rows: {} without every applied tension, {} without every reading, \
             {} with a cell that is not a number",
            read.without_applied, read.without_readings, read.non_numeric
        );
    }
    let _ = writeln!(
        s,
        "\n{:<22} {:>12} {:>12} {:>10}",
        "parameter", "before", "after", "sd"
    );
    for p in &c.parameters {
        let _ = writeln!(
            s,
            "{:<22} {:>12.5} {:>12.5} {:>10.5}{}",
            p.key,
            p.before,
            p.after,
            p.sd,
            if p.determined { "" } else { "  not determined" }
        );
    }
    for r in &c.correlations {
        let _ = writeln!(s, "correlation {} / {}: {:.3}", r.a, r.b, r.r);
    }
    let _ = writeln!(s, "\n{:<22} {:>12} {:>12}", "fit", "before", "after");
    let _ = writeln!(
        s,
        "{:<22} {:>12.3} {:>12.3}",
        "chi2 / dof", c.before.chi2_per_dof, c.after.chi2_per_dof
    );
    for (j, (b, a)) in c.before.rms_mm.iter().zip(&c.after.rms_mm).enumerate() {
        let label = match c.channels.get(j) {
            Some(kind) => format!("RMS {} ({})", kind.name(), kind.unit()),
            None => format!("RMS d{} (mm)", j + 1),
        };
        let _ = writeln!(s, "{label:<22} {b:>12.4} {a:>12.4}");
    }
    if let Some(cv) = &c.cross_validation {
        let _ = writeln!(
            s,
            "\ntension error on rows left out of the fit ({} folds, {} rows) [N]",
            cv.folds,
            cv.rows.len()
        );
        let _ = writeln!(s, "{:<22} {:>12} {:>12}", "", "uncalibrated", "calibrated");
        let row = |s: &mut String, name: &str, u: f64, k: f64| {
            let _ = writeln!(s, "{name:<22} {u:>12.4} {k:>12.4}");
        };
        let (u, k): (&TensionErrors, &TensionErrors) = (&cv.uncalibrated, &cv.calibrated);
        row(&mut s, "mean", u.mean_n, k.mean_n);
        row(&mut s, "95th percentile", u.p95_n, k.p95_n);
        row(&mut s, "largest", u.max_n, k.max_n);
        for (j, (a, b)) in u.per_cable.iter().zip(&k.per_cable).enumerate() {
            row(&mut s, &format!("T{} mean", j + 1), a.mean_n, b.mean_n);
            row(
                &mut s,
                &format!("T{} 95th percentile", j + 1),
                a.p95_n,
                b.p95_n,
            );
        }
        row(
            &mut s,
            "relative mean (%)",
            u.relative_mean_pct,
            k.relative_mean_pct,
        );
        row(&mut s, "95 % coverage (%)", u.coverage_pct, k.coverage_pct);
        if u.failed + k.failed > 0 || cv.failed_folds > 0 {
            let _ = writeln!(
                s,
                "not estimated: {} uncalibrated, {} calibrated; folds that did not converge: {}",
                u.failed, k.failed, cv.failed_folds
            );
        }
    } else {
        let _ = writeln!(s, "\nno cross-validation: too few rows to leave any out");
    }
    for n in &c.notes {
        let _ = writeln!(s, "note: {n}");
    }
    for w in &c.warnings {
        let _ = writeln!(s, "warning: {}", w.message);
    }
    s
}

#[derive(Serialize)]
struct JsonReport<'a> {
    #[serde(flatten)]
    calibration: &'a Calibration,
    input: &'a RunsRead,
    output: String,
}

/// `cablescope calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<(), String> {
    let fit = FitItem::parse_list(&args.fit)?;
    if matches!(args.folds, Some(k) if k < 2) {
        return Err("--folds must be at least 2".into());
    }
    if let Some(s) = args.noise_mm {
        check_range(s, NOISE_MM_RANGE, " mm").map_err(|m| format!("--noise-mm {m}"))?;
    }
    if args.plan {
        return run_plan(args, &fit);
    }
    let Some(output) = args.output.as_deref() else {
        return Err("calibrate needs --output OUT.toml (or --plan)".into());
    };
    if output.exists() && !args.force {
        return Err(format!(
            "{}: exists already; add --force to replace it",
            output.display()
        ));
    }
    let (profile_read, text, source) = profile_and_text(&args.profile)?;
    // With the tensions from the load cells, the profile fitted is the one without them.
    let (profile, from_load_cells) = if args.applied_from_load_cells {
        if !profile_read
            .actuating
            .iter()
            .any(|c| c.load_cell_noise_n.is_some())
        {
            return Err(format!(
                "--applied-from-load-cells: the profile {} has no load cell \
                 (load_cell_noise_n in an [[actuating]] entry)",
                profile_read.name
            ));
        }
        if let Some(item) = fit
            .iter()
            .find(|i| matches!(i, FitItem::LoadCellGains | FitItem::LoadCellOffsets))
        {
            return Err(format!(
                "--fit {}: the load cells give the known tensions (--applied-from-load-cells), \
                 so nothing is left to fit them to",
                item.name()
            ));
        }
        (without_load_cells(&profile_read), Some(&profile_read))
    } else {
        (profile_read.clone(), None)
    };
    let mut read = RunsRead::default();
    let mut sample = RowSample::new(MAX_FIT_ROWS);
    for path in &args.input {
        let name = path.display().to_string();
        let file = crate::session::input::open_input(path)?;
        read_runs(
            &name,
            file,
            &profile,
            from_load_cells,
            &mut read,
            &mut sample,
        )?;
    }
    read.stride = sample.stride();
    let rows = sample.into_rows();
    read.fitted = rows.len();
    if rows.is_empty() {
        return Err(format!(
            "no row has every reading and every applied tension ({} without applied tensions, \
             {} without readings, {} not numeric)",
            read.without_applied, read.without_readings, read.non_numeric
        ));
    }
    let options = CalibrateOptions {
        fit,
        folds: args.folds,
        sigma_mm: args.noise_mm.map(|s| vec![s; profile.sensing.len()]),
        max_iterations: args.max_iterations,
        ..CalibrateOptions::default()
    };
    let bar = indicatif::ProgressBar::with_draw_target(
        None,
        indicatif::ProgressDrawTarget::stderr_with_hz(10),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} fits {elapsed} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let result = calibrate(&profile, &rows, &options, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let mut c = result.map_err(|e| e.to_string())?;

    let date = time::OffsetDateTime::now_utc()
        .format(time::macros::format_description!(
            "[year]-[month]-[day] [hour]:[minute] UTC"
        ))
        .unwrap_or_default();
    let edited = edited_toml(&text, &profile, &c.profile)?;
    let out_text = format!("{}{}", comment_block(&c, &read, &source, &date), edited);
    let written = Profile::from_toml_str(&out_text, &output.display().to_string())
        .map_err(|e| format!("the calibrated profile does not load, nothing written: {e}"))?;
    c.profile = written;
    let inputs: Vec<&Path> = args.input.iter().map(PathBuf::as_path).collect();
    crate::session::write_file_atomically(output, out_text.as_bytes(), &inputs, args.force)
        .map_err(|e| e.to_string())?;
    if args.json {
        let report = JsonReport {
            calibration: &c,
            input: &read,
            output: output.display().to_string(),
        };
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", report_text(&c, &read));
        println!("wrote {}", output.display());
    }
    Ok(())
}

/// `calibrate --plan`: the loads to run, as a table or JSON.
fn run_plan(args: &CalibrateArgs, fit: &[FitItem]) -> Result<(), String> {
    let (profile, _, _) = profile_and_text(&args.profile)?;
    if let Some(m) = args.model_error_mm {
        check_range(m, MODEL_ERROR_MM_RANGE, " mm").map_err(|e| format!("--model-error-mm {e}"))?;
    }
    let noise = match args.noise_mm {
        Some(s) => vec![s; profile.sensing.len()],
        None => profile.sensing_noise_mm(),
    };
    let model_error = args.model_error_mm.unwrap_or_else(|| {
        profile
            .sensing_model_error_mm()
            .into_iter()
            .fold(0.0, f64::max)
    });
    let plan = plan::plan(
        &profile,
        fit,
        &noise,
        model_error,
        crate::model::SolverOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&plan).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", plan_text(&plan));
    }
    Ok(())
}

/// The plan as a person reads it.
pub fn plan_text(p: &plan::Plan) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "plan for {} (fit: {}; noise {} + model error {} mm): {} rows",
        p.profile_name,
        fit_names(&p.fit),
        list(&p.noise_mm, 3),
        crate::estimate::short_mm(p.model_error_mm),
        p.rows
    );
    let _ = writeln!(s, "\n{:>6}  load", "rows");
    for l in &p.loads {
        let _ = writeln!(
            s,
            "{:>6}  {} (applied {})",
            l.rows,
            l.label,
            list(&l.tensions_n, 1)
        );
    }
    let _ = writeln!(
        s,
        "\n{:<22} {:>12} {:>12} {:>12}",
        "parameter", "value", "sd after", "sd limit"
    );
    for q in &p.parameters {
        let _ = writeln!(
            s,
            "{:<22} {:>12.5} {:>12.5} {:>12.5}{}",
            q.key,
            q.value,
            q.sd,
            q.limit,
            if q.determined { "" } else { "  not determined" }
        );
    }
    for r in &p.correlations {
        let _ = writeln!(s, "correlation {} / {}: {:.3}", r.a, r.b, r.r);
    }
    for n in &p.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}
