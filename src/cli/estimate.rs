//! `cablescope estimate`: one reading from the command line, or a batch over a CSV file.

use super::report::{EstimateReport, batch_summary_text};
use super::simulate::load_robot;
use super::{parse_list, parse_slack};
use crate::estimate::{Estimator, EstimatorOptions, SlackChoice};
use crate::session::{Units, run_batch};
use std::path::Path;

/// What `cablescope estimate` was asked to do.
pub struct EstimateArgs<'a> {
    pub profile: &'a str,
    pub displacements: Option<&'a str>,
    pub slack: Option<&'a str>,
    pub json: bool,
    pub input: Option<&'a Path>,
    pub output: Option<&'a Path>,
    /// `--noise-mm`: the standard deviation of every reading [mm].
    pub noise_mm: Option<f64>,
}

/// The estimator options of a command with `--noise-mm` (None: the profile's noise). Refuses
/// a noise that is not a positive finite number, naming the flag.
pub fn options_with_noise(noise_mm: Option<f64>) -> Result<EstimatorOptions, String> {
    if let Some(s) = noise_mm
        && !(s.is_finite() && s > 0.0)
    {
        return Err(format!(
            "--noise-mm must be a positive finite number of mm (got {s})"
        ));
    }
    Ok(EstimatorOptions::with_noise_mm(noise_mm))
}

/// `cablescope estimate`: one estimate, or a batch over a CSV file.
pub fn run(args: &EstimateArgs) -> Result<(), String> {
    let robot = load_robot(args.profile)?;
    let units = Units::for_profile(&super::profile(args.profile)?);
    let slack = parse_slack(args.slack)?;
    let options = options_with_noise(args.noise_mm)?;
    let estimator = Estimator::new(robot, options).map_err(|e| e.to_string())?;
    match (args.displacements, args.input, args.output) {
        (Some(d), None, None) => {
            let measured = units.correct(&parse_list(d, "displacement")?);
            let e = estimator
                .estimate(&measured, &slack, None)
                .map_err(|e| e.to_string())?;
            let report = EstimateReport::new(estimator.robot(), &e);
            if args.json {
                println!(
                    "{}",
                    serde_json::to_string(&report).map_err(|e| e.to_string())?
                );
            } else {
                print!("{}", report.to_text());
            }
            match e.quality.reason() {
                Some(reason) if !e.converged => Err(format!("estimate failed: {reason}")),
                _ => Ok(()),
            }
        }
        (None, Some(input), Some(output)) => batch(&estimator, &units, &slack, input, output),
        (None, Some(_), None) => Err("--input needs --output".into()),
        (None, None, _) => Err("give --displacements, or --input and --output".into()),
        (Some(_), _, _) => Err("give either --displacements or --input, not both".into()),
    }
}

fn batch(
    estimator: &Estimator,
    units: &Units,
    slack: &SlackChoice,
    input: &Path,
    output: &Path,
) -> Result<(), String> {
    let file_err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let reader = std::fs::File::open(input).map_err(|e| file_err(input, e))?;
    let writer = std::fs::File::create(output).map_err(|e| file_err(output, e))?;
    let bar = indicatif::ProgressBar::with_draw_target(
        None,
        indicatif::ProgressDrawTarget::stderr_with_hz(10),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let summary = run_batch(
        estimator,
        units,
        slack,
        std::io::BufReader::new(reader),
        std::io::BufWriter::new(writer),
        |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )
    .map_err(|e| format!("{}: {e}", input.display()))?;
    bar.finish_and_clear();
    for (row, reason) in &summary.bad_rows {
        eprintln!("{}: row {row}: {reason}", input.display());
    }
    print!("{}", batch_summary_text(&summary));
    Ok(())
}
