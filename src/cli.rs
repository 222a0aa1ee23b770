//! The batch subcommands behind `src/main.rs`: `simulate` and `estimate`. Each returns a
//! one-line error for the user; main turns it into exit status 2.

use crate::batch::run_batch;
use crate::estimate::{Estimator, EstimatorOptions, SlackChoice};
use crate::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use crate::report::{EstimateReport, SimulationReport};
use std::path::Path;

/// Parses `5,0,0` (commas, optional spaces) into numbers, naming the bad field.
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, f)| {
            let f = f.trim();
            if f.is_empty() {
                return Err(format!("{what} {} is empty", i + 1));
            }
            f.parse::<f64>()
                .map_err(|_| format!("{what} {}: '{f}' is not a number", i + 1))
        })
        .collect()
}

fn load_robot(spec: &str) -> Result<Robot, String> {
    let (profile, _) = Profile::resolve(spec).map_err(|e| e.to_string())?;
    Ok(Robot::from_profile(&profile))
}

/// `cablescope simulate`.
pub fn simulate(profile: &str, tensions: &str, json: bool) -> Result<(), String> {
    let robot = load_robot(profile)?;
    let tensions = parse_list(tensions, "tension")?;
    let eq = solve_equilibrium(&robot, &tensions, None, &SolverOptions::default())
        .map_err(|e| e.to_string())?;
    let report = SimulationReport::new(&robot, &eq);
    if json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", report.to_text());
    }
    Ok(())
}

/// `--slack 2` or `--slack 3,4` (1-based cable numbers) into a choice.
pub fn parse_slack(text: Option<&str>) -> Result<SlackChoice, String> {
    let Some(text) = text else {
        return Ok(SlackChoice::Auto);
    };
    if text.trim().eq_ignore_ascii_case("auto") {
        return Ok(SlackChoice::Auto);
    }
    text.split([',', ';'])
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(format!("slack cable '{}' is not a cable number", f.trim())),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(SlackChoice::Fixed)
}

/// What `cablescope estimate` was asked to do.
pub struct EstimateArgs<'a> {
    pub profile: &'a str,
    pub displacements: Option<&'a str>,
    pub slack: Option<&'a str>,
    pub json: bool,
    pub input: Option<&'a Path>,
    pub output: Option<&'a Path>,
}

/// `cablescope estimate`: one estimate, or a batch over a CSV file.
pub fn estimate(args: &EstimateArgs) -> Result<(), String> {
    let robot = load_robot(args.profile)?;
    let slack = parse_slack(args.slack)?;
    let estimator =
        Estimator::new(robot, EstimatorOptions::default()).map_err(|e| e.to_string())?;
    match (args.displacements, args.input, args.output) {
        (Some(d), None, None) => {
            let measured = parse_list(d, "displacement")?;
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
        (None, Some(input), Some(output)) => batch(&estimator, &slack, input, output),
        (None, Some(_), None) => Err("--input needs --output".into()),
        (None, None, _) => Err("give --displacements, or --input and --output".into()),
        (Some(_), _, _) => Err("give either --displacements or --input, not both".into()),
    }
}

fn batch(
    estimator: &Estimator,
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
    print!("{}", summary.to_text());
    Ok(())
}
