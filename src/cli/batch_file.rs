//! A batch over one CSV file into another, as `estimate --input`, `replay --headless` and
//! each file of a batch over several run it: the output written under a temporary name and
//! renamed when whole, with the profile copy beside it.

use crate::estimate::{Estimator, EstimatorOptions, SlackChoice};
use crate::model::{Profile, Robot};
use crate::session::{AtomicOutput, BatchSummary, Units, run_batch, write_profile_beside};
use std::path::Path;

/// How a batch shows its progress.
#[derive(Clone, Copy)]
pub enum Progress<'a> {
    /// Its own bar on stderr.
    Bar,
    /// Nothing.
    Hidden,
    /// `(rows done, rows in the file)` after every row, to a caller's bar.
    Rows(&'a (dyn Fn(usize, usize) + Sync)),
}

impl PartialEq for Progress<'_> {
    fn eq(&self, other: &Self) -> bool {
        matches!(
            (self, other),
            (Progress::Bar, Progress::Bar) | (Progress::Hidden, Progress::Hidden)
        )
    }
}

/// A batch over one file: what [`batch_to_file`] reads, writes and how.
pub struct BatchFile<'a> {
    /// The robot of the file's rows.
    pub profile: &'a Profile,
    /// The slack cables: automatic, fixed or driven.
    pub slack: &'a SlackChoice,
    /// The CSV file to re-estimate.
    pub input: &'a Path,
    /// Where the results go.
    pub output: &'a Path,
    /// Replace an existing output file.
    pub force: bool,
    /// How the rows done are shown.
    pub progress: Progress<'a>,
    /// The estimator's settings (`--noise-mm`, `--model-error-mm`).
    pub options: EstimatorOptions,
    /// The live feed every row goes to (`--emit`), when there is one.
    pub feed: Option<&'a mut crate::session::Feed>,
}

/// Re-estimates the CSV file `input` into `output` (written whole, then renamed into place;
/// never over an input; over an existing file only with `force`), with the profile copy
/// beside it. A progress bar on stderr when `bar`.
pub fn batch_to_file(job: BatchFile) -> Result<BatchSummary, String> {
    let BatchFile {
        profile,
        slack,
        input,
        output,
        force,
        progress: shown,
        options,
        feed,
    } = job;
    let estimator =
        Estimator::new(Robot::from_profile(profile), options).map_err(|e| e.to_string())?;
    estimator.check_slack(slack).map_err(|e| e.to_string())?;
    let reader = crate::session::input::open_input(input)?;
    let beside = crate::session::profile_beside(output);
    let inputs = [input, &crate::session::profile_beside(input)];
    if std::fs::metadata(&beside).is_ok_and(|m| {
        inputs
            .iter()
            .any(|i| std::fs::metadata(i).is_ok_and(|n| same_file(&m, &n)))
    }) {
        return Err(format!(
            "{}: the output's profile copy would be {}, an input; choose another output file",
            output.display(),
            beside.display()
        ));
    }
    let mut out = AtomicOutput::create(output, &inputs, force).map_err(|e| e.to_string())?;
    let progress = indicatif::ProgressBar::with_draw_target(
        None,
        if shown == Progress::Bar {
            indicatif::ProgressDrawTarget::stderr_with_hz(10)
        } else {
            indicatif::ProgressDrawTarget::hidden()
        },
    );
    progress.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let summary = run_batch(
        &estimator,
        &Units::for_profile(profile),
        slack,
        crate::session::BatchExtras {
            filter: crate::estimate::TensionFilter::settings_of(profile),
            feed,
        },
        std::io::BufReader::new(reader),
        &mut out,
        |done, total| {
            progress.set_length(total as u64);
            progress.set_position(done as u64);
            if let Progress::Rows(report) = shown {
                report(done, total);
            }
        },
    )
    .map_err(|e| match e {
        crate::session::batch::BatchError::Output(m) => format!("{}: {m}", output.display()),
        crate::session::batch::BatchError::Record(m) => format!("{}: {m}", output.display()),
        crate::session::batch::BatchError::Input(m) => format!("{}: {m}", input.display()),
    })?;
    progress.finish_and_clear();
    if out.is_regular_file() {
        write_profile_beside(output, profile, force).map_err(|e| e.to_string())?;
    }
    out.commit().map_err(|e| e.to_string())?;
    Ok(summary)
}

fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}
