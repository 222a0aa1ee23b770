//! The `cablescope` command: parses the command line and hands over to the library.

use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use cablescope::report::SimulationReport;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "cablescope",
    version,
    about = "Shape and tension estimation for cable-driven continuum robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Solve the static model for given tensions: displacements, tip and disk angles.
    Simulate {
        /// A profile file, or a built-in name (single-3, single-4, two-6).
        #[arg(long, default_value = "single-3")]
        profile: String,
        /// Actuating cable tensions in N, comma-separated (one per actuating cable).
        #[arg(long, allow_hyphen_values = true)]
        tensions: String,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// A one-line error for the user; exit status 2.
fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("cablescope: {msg}");
    ExitCode::from(2)
}

/// Parses `5,0,0` (commas, optional spaces) into numbers, naming the bad field.
fn parse_list(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .enumerate()
        .map(|(i, f)| {
            let f = f.trim();
            f.parse::<f64>()
                .map_err(|_| format!("{what} {}: '{f}' is not a number", i + 1))
        })
        .collect()
}

fn simulate(profile: &str, tensions: &str, json: bool) -> ExitCode {
    let (profile, _) = match Profile::resolve(profile) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let tensions = match parse_list(tensions, "tension") {
        Ok(t) => t,
        Err(e) => return fail(e),
    };
    let robot = Robot::from_profile(&profile);
    match solve_equilibrium(&robot, &tensions, None, &SolverOptions::default()) {
        Ok(eq) => {
            let report = SimulationReport::new(&robot, &eq);
            if json {
                println!("{}", serde_json::to_string(&report).unwrap_or_default());
            } else {
                print!("{}", report.to_text());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Simulate {
            profile,
            tensions,
            json,
        }) => simulate(&profile, &tensions, json),
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            ExitCode::SUCCESS
        }
    }
}
