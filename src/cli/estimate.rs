//! `cablescope estimate`: one reading from the command line, or a batch over a CSV file.

use super::batch_file::{BatchFile, Progress, batch_to_file};
use super::fit_args::FitArgs;
use super::parse_list;
use super::report::{EstimateReport, batch_summary_text};
use crate::estimate::Estimator;
use crate::model::Robot;
use crate::session::console::{note, print_out};
use crate::session::{Units, replay_profile};
use std::path::Path;

/// What `cablescope estimate` was asked to do.
pub struct EstimateArgs<'a> {
    /// `--profile`, when given.
    pub profile: Option<&'a str>,
    /// `--displacements`: one reading, comma-separated \[mm\].
    pub displacements: Option<&'a str>,
    /// `--slack`: the slack cables, 1-based, comma-separated.
    pub slack: Option<&'a str>,
    /// `--json`: one JSON object instead of a table.
    pub json: bool,
    /// `--input`: no file, one, or several (with `output_dir`).
    pub input: &'a [std::path::PathBuf],
    /// `--output`: where the batch of one file writes its results.
    pub output: Option<&'a Path>,
    /// `--output-dir`: where several inputs are written.
    pub output_dir: Option<&'a Path>,
    /// `--jobs`: files re-estimated at once.
    pub jobs: Option<usize>,
    /// Replace an existing output file.
    pub force: bool,
    /// `--noise-mm`, `--model-error-mm`, `--driven`.
    pub fit: &'a FitArgs,
}

/// `cablescope estimate`: one estimate, or a batch over a CSV file.
pub fn run(args: &EstimateArgs) -> Result<(), String> {
    let slack = args.fit.slack(args.slack)?;
    let options = args.fit.options()?;
    if let Some(dir) = args.output_dir {
        if args.displacements.is_some() || args.input.is_empty() {
            return Err("--output-dir is for --input files".into());
        }
        if args.json {
            return Err("--json is for one estimate (--displacements), not a batch".into());
        }
        return super::batch_many::run(&super::batch_many::Many {
            inputs: args.input,
            output_dir: dir,
            jobs: args.jobs,
            force: args.force,
            profile: args.profile,
            fit: args.fit,
            slack: &slack,
            options,
        });
    }
    if args.jobs.is_some() {
        return Err("--jobs is for several --input files with --output-dir".into());
    }
    if args.input.len() > 1 {
        return Err(format!(
            "{} --input files: give --output-dir D (each output named as its input inside D)",
            args.input.len()
        ));
    }
    match (
        args.displacements,
        args.input.first().map(|p| p.as_path()),
        args.output,
    ) {
        (Some(_), None, None) if args.fit.names_filter() => Err(
            "--filter works over time, on a file (--input) or a stream; one reading has \
             nothing to filter"
                .into(),
        ),
        (Some(d), None, None) => {
            let profile = super::profile(args.profile.unwrap_or("single-3"))?;
            let estimator = Estimator::new(Robot::from_profile(&profile), options)
                .map_err(|e| e.to_string())?;
            let units = Units::for_profile(&profile);
            let measured = units.correct(&parse_list(d, "displacement")?);
            let e = estimator
                .estimate(&measured, &slack, None)
                .map_err(|e| e.to_string())?;
            let report = EstimateReport::new(&estimator, &e);
            if args.json {
                print_out(&(serde_json::to_string(&report).map_err(|e| e.to_string())? + "\n"))?;
            } else {
                print_out(&report.to_text())?;
            }
            match e.quality.reason() {
                Some(reason) if !e.converged() => Err(format!("estimate failed: {reason}")),
                _ => Ok(()),
            }
        }
        (None, Some(input), Some(output)) => {
            if args.json {
                return Err("--json is for one estimate (--displacements), not a batch".into());
            }
            let mut profile = replay_profile(input, args.profile)?;
            args.fit.apply_filter(&mut profile)?;
            let summary = batch_to_file(BatchFile {
                profile: &profile,
                slack: &slack,
                input,
                output,
                force: args.force,
                progress: Progress::Bar,
                options,
                feed: None,
            })?;
            for (line, reason) in summary.bad_rows.iter().chain(&summary.notes) {
                note(&format!("{}: line {line}: {reason}", input.display()));
            }
            Ok(print_out(&batch_summary_text(&summary))?)
        }
        (None, Some(_), None) => Err("--input needs --output".into()),
        (None, None, Some(_)) => Err("--output needs --input".into()),
        (None, None, None) => Err("give --displacements, or --input and --output".into()),
        (Some(_), _, _) => Err("give either --displacements or --input, not both".into()),
    }
}
