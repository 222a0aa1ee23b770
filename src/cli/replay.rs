//! `cablescope replay --headless`: a recorded session log re-estimated into a new CSV (the
//! app's replay is in `tui`).

use super::batch_file::{BatchFile, Progress, batch_to_file};
use super::globals::{Globals, parse_positive};
use super::report::batch_summary_text;
use crate::estimate::{EstimatorOptions, SlackChoice};
use crate::model::Profile;
use crate::session::console::{note, print_out};
use crate::session::{BatchSummary, Feed, FeedTarget, replay_profile};
use std::path::{Path, PathBuf};

/// `cablescope replay`: feed a recorded session log back through the estimator.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The profile, for a log without its profile copy beside it (a file or a built-in name).
    #[arg(long)]
    pub profile: Option<String>,
    /// Where the app's replay writes its new session log [default: logs].
    #[arg(long)]
    pub log_dir: Option<PathBuf>,
    /// The session log (CSV); with --headless --output-dir, several.
    #[arg(required = true, num_args = 1..)]
    pub logs: Vec<PathBuf>,
    /// Replay speed in the app (2 = twice as fast as recorded).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = parse_positive)]
    pub speed: f64,
    /// Write the re-estimated log instead of showing it in the app.
    #[arg(long)]
    pub headless: bool,
    /// Where `--headless` writes the re-estimated log (with the profile copy beside it).
    #[arg(long, conflicts_with = "output_dir")]
    pub output: Option<PathBuf>,
    /// Where `--headless` writes several logs, each named as its input.
    #[arg(long)]
    pub output_dir: Option<PathBuf>,
    /// Logs re-estimated at once with --output-dir (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Send every re-estimated row, one JSON object each (the keys of estimate --json): to
    /// udp://HOST:PORT, or - for JSON lines on stdout (--headless only).
    #[arg(long, requires = "headless")]
    pub emit: Option<String>,
    /// The noise, model error and driven cables of the fit.
    #[command(flatten)]
    pub fit: super::fit_args::FitArgs,
}

impl ReplayArgs {
    /// The one log of the app's replay and of `--headless --output` (several are refused
    /// there: they need `--headless --output-dir`).
    pub fn log(&self) -> Result<&Path, String> {
        match self.logs.as_slice() {
            [log] => Ok(log),
            _ => Err(format!(
                "{} logs given: several are replayed with --headless --output-dir DIR",
                self.logs.len()
            )),
        }
    }
}

/// `cablescope replay --headless`.
pub fn run(globals: &Globals, args: &ReplayArgs) -> Result<(), String> {
    if let Some(dir) = &args.output_dir {
        if args.emit.is_some() {
            return Err(
                "--emit is for one log (--output); logs replayed at once would interleave".into(),
            );
        }
        let options = args.fit.options()?;
        let slack = args.fit.slack(None)?;
        return super::batch_many::run(&super::batch_many::Many {
            inputs: &args.logs,
            output_dir: dir,
            jobs: args.jobs,
            force: args.force,
            profile: globals.profile.as_deref(),
            fit: &args.fit,
            slack: &slack,
            options,
        });
    }
    if args.jobs.is_some() {
        return Err("--jobs is for several logs with --output-dir".into());
    }
    let log = args.log()?;
    let mut profile = replay_profile(log, globals.profile.as_deref())?;
    args.fit.apply_filter(&mut profile)?;
    match &args.output {
        Some(output) => {
            let options = args.fit.options()?;
            let slack = args.fit.slack(None)?;
            let target = args.emit.as_deref().map(FeedTarget::parse).transpose()?;
            let mut feed = target.as_ref().map(Feed::open).transpose()?;
            let summary = batch_to_file(BatchFile {
                profile: &profile,
                slack: &slack,
                input: log,
                output,
                force: args.force,
                progress: Progress::Hidden,
                options,
                feed: feed.as_mut(),
            });
            let sent = feed.map(Feed::finish);
            let summary = summary?;
            for (line, reason) in summary.bad_rows.iter().chain(&summary.notes) {
                note(&format!("{}: line {line}: {reason}", log.display()));
            }
            if let (Some(target), Some(c)) = (&target, sent) {
                note(&format!(
                    "cablescope: feed to {}: {} sent, {} dropped",
                    target.label(),
                    c.sent,
                    c.dropped
                ));
            }
            // With the feed on stdout, the summary goes to stderr.
            match target {
                Some(FeedTarget::Stdout) => {
                    note(batch_summary_text(&summary).trim_end());
                    Ok(())
                }
                _ => Ok(print_out(&batch_summary_text(&summary))?),
            }
        }
        None => Err("replay --headless needs --output OUT.csv (or --output-dir DIR)".into()),
    }
}

/// `replay LOG --headless --output OUT`: re-estimates every row (warm-started along the file)
/// into a new CSV in the session log's columns, with the profile copy beside it.
pub fn replay_headless(
    log: &Path,
    profile: &Profile,
    output: &Path,
    force: bool,
    options: EstimatorOptions,
    slack: &SlackChoice,
) -> Result<BatchSummary, String> {
    batch_to_file(BatchFile {
        profile,
        slack,
        input: log,
        output,
        force,
        progress: Progress::Hidden,
        options,
        feed: None,
    })
}
