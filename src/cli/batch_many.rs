//! `estimate --input A.csv B.csv ... --output-dir D [--jobs N]`: several files re-estimated at
//! once, a thread per file and at most one per core (or `--jobs`), one progress bar for all
//! their rows; each output named as its input inside `D` and written safely as one file is;
//! a file that fails is reported and the others are finished.

use super::batch_file::{BatchFile, Progress, batch_to_file};
use super::fit_args::FitArgs;
use super::report::batch_summary_text;
use crate::estimate::{EstimatorOptions, SlackChoice};
use crate::session::console::{note, print_out};
use crate::session::{BatchSummary, replay_profile};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a batch over several files was asked to do.
pub struct Many<'a> {
    /// The files to re-estimate.
    pub inputs: &'a [PathBuf],
    /// Where each output goes, named as its input.
    pub output_dir: &'a Path,
    /// `--jobs` (None: one per core).
    pub jobs: Option<usize>,
    /// Replace an existing output file.
    pub force: bool,
    /// `--profile` (None: each input's profile copy).
    pub profile: Option<&'a str>,
    /// `--filter`, `--filter-accel` and the other fit options.
    pub fit: &'a FitArgs,
    /// Automatic, fixed (`--slack`) or the driven cables (`--driven`).
    pub slack: &'a SlackChoice,
    /// The estimator's settings (`--noise-mm`, `--model-error-mm`).
    pub options: EstimatorOptions,
}

/// How many files run at once: `jobs`, else the cores, never more than the files.
pub fn threads(jobs: Option<usize>, files: usize) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match jobs {
        Some(0) => Err("--jobs must be at least 1".into()),
        Some(n) => Ok(n.min(files).max(1)),
        None => Ok(cores.min(files).max(1)),
    }
}

/// Each input's output inside `dir`, named as the input; two inputs of one name, or one
/// file given twice, refused.
pub fn outputs(inputs: &[PathBuf], dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut seen: Vec<(&PathBuf, std::ffi::OsString)> = Vec::new();
    let mut out = Vec::new();
    for input in inputs {
        let name = input
            .file_name()
            .ok_or_else(|| format!("{}: not a file name", input.display()))?
            .to_os_string();
        let same_file =
            |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
                (Ok(x), Ok(y)) => x == y,
                _ => a == b,
            };
        if let Some((other, _)) = seen.iter().find(|(p, _)| same_file(p, input)) {
            return Err(format!(
                "{}: given twice (as {} too)",
                input.display(),
                other.display()
            ));
        }
        if let Some((other, _)) = seen.iter().find(|(_, n)| *n == name) {
            return Err(format!(
                "{} and {}: both would be written as {} in {}; give them names of their own",
                other.display(),
                input.display(),
                name.to_string_lossy(),
                dir.display()
            ));
        }
        seen.push((input, name.clone()));
        out.push(dir.join(name));
    }
    Ok(out)
}

/// Runs the batch over every input; Ok when every file was re-estimated.
pub fn run(m: &Many) -> Result<(), String> {
    let outputs = outputs(m.inputs, m.output_dir)?;
    let n = threads(m.jobs, m.inputs.len())?;
    std::fs::create_dir_all(m.output_dir)
        .map_err(|e| format!("{}: cannot make the folder: {e}", m.output_dir.display()))?;
    // Every file's rows (done, total), summed into one bar.
    let rows = Mutex::new(vec![(0usize, 0usize); m.inputs.len()]);
    let bar = indicatif::ProgressBar::with_draw_target(
        None,
        indicatif::ProgressDrawTarget::stderr_with_hz(10),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} rows of {msg} {per_sec} eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("{} files", m.inputs.len()));
    let queue = Mutex::new((0..m.inputs.len()).collect::<VecDeque<usize>>());
    let results: Mutex<Vec<Option<Result<BatchSummary, String>>>> =
        Mutex::new((0..m.inputs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..n {
            scope.spawn(|| {
                while let Some(k) = queue.lock().ok().and_then(|mut q| q.pop_front()) {
                    let report = |done: usize, total: usize| {
                        if let Ok(mut r) = rows.lock() {
                            r[k] = (done, total);
                            let (d, t) = r.iter().fold((0, 0), |(d, t), (a, b)| (d + a, t + b));
                            bar.set_length(t as u64);
                            bar.set_position(d as u64);
                        }
                    };
                    let result = one(m, k, &outputs[k], &report);
                    if let Ok(mut r) = results.lock() {
                        r[k] = Some(result);
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let results = results.into_inner().unwrap_or_default();
    let mut failed = Vec::new();
    for ((input, output), result) in m.inputs.iter().zip(&outputs).zip(results) {
        match result {
            Some(Ok(summary)) => {
                for (line, reason) in summary.bad_rows.iter().chain(&summary.notes) {
                    note(&format!("{}: line {line}: {reason}", input.display()));
                }
                print_out(&format!(
                    "== {} -> {}\n{}",
                    input.display(),
                    output.display(),
                    batch_summary_text(&summary)
                ))?;
            }
            Some(Err(e)) => {
                note(&format!("cablescope: {e}"));
                failed.push(input.display().to_string());
            }
            None => failed.push(input.display().to_string()),
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} of {} files failed ({}); the others were written",
            failed.len(),
            m.inputs.len(),
            failed.join(", ")
        ))
    }
}

/// Re-estimates input `k` into `output`, reporting its rows to `report`.
fn one(
    m: &Many,
    k: usize,
    output: &Path,
    report: &(dyn Fn(usize, usize) + Sync),
) -> Result<BatchSummary, String> {
    let input = &m.inputs[k];
    let mut profile =
        replay_profile(input, m.profile).map_err(|e| format!("{}: {e}", input.display()))?;
    m.fit.apply_filter(&mut profile)?;
    batch_to_file(BatchFile {
        profile: &profile,
        slack: m.slack,
        input,
        output,
        force: m.force,
        progress: Progress::Rows(report),
        options: m.options.clone(),
        feed: None,
    })
}
