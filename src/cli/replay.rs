//! `cablescope replay --headless`: a recorded session log re-estimated into a new CSV (the
//! app's replay is in `tui`).

use super::report::batch_summary_text;
use crate::estimate::{Estimator, EstimatorOptions, SlackChoice};
use crate::model::{Profile, Robot};
use crate::session::{BatchSummary, Units, replay_profile, run_batch};
use std::path::{Path, PathBuf};

/// `cablescope replay`: feed a recorded session log back through the estimator.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The session log (CSV).
    pub log: PathBuf,
    /// A profile file or built-in name (default: the profile copy beside the log).
    #[arg(long)]
    pub profile: Option<String>,
    /// Replay speed in the app (2 = twice as fast as recorded).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Write the re-estimated log instead of showing it in the app.
    #[arg(long, requires = "output")]
    pub headless: bool,
    /// Where `--headless` writes the re-estimated log (a new file).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Standard deviation of every displacement reading [mm] (default: the profile's).
    #[arg(long, allow_hyphen_values = true)]
    pub noise_mm: Option<f64>,
}

/// `cablescope replay`.
pub fn run(args: &ReplayArgs) -> Result<(), String> {
    let profile = replay_profile(&args.log, args.profile.as_deref())?;
    match (&args.output, args.headless) {
        (Some(output), true) => {
            let options = super::estimate::options_with_noise(args.noise_mm)?;
            let summary = replay_headless(&args.log, &profile, output, options)?;
            print!("{}", batch_summary_text(&summary));
            Ok(())
        }
        _ => Err("replay in the app is not available yet: use --headless --output OUT.csv".into()),
    }
}

/// `replay LOG --headless --output OUT`: re-estimates every row (warm-started along the file)
/// into a new CSV with the session log's result columns.
pub fn replay_headless(
    log: &Path,
    profile: &Profile,
    output: &Path,
    options: EstimatorOptions,
) -> Result<BatchSummary, String> {
    let estimator =
        Estimator::new(Robot::from_profile(profile), options).map_err(|e| e.to_string())?;
    let input = std::fs::File::open(log).map_err(|e| format!("{}: {e}", log.display()))?;
    let out = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(output)
        .map_err(|e| format!("{}: {e}", output.display()))?;
    run_batch(
        &estimator,
        &Units::for_profile(profile),
        &SlackChoice::Auto,
        std::io::BufReader::new(input),
        std::io::BufWriter::new(out),
        |_, _| {},
    )
    .map_err(|e| format!("{}: {e}", log.display()))
}
