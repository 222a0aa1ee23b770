//! The `cablescope` command: parses the command line and hands over to the library.

use cablescope::cli::args::{Cli, Command};
use cablescope::cli::{app, calibrate, estimate, fake_device, plot, replay, simulate, stream};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Simulate {
            profile,
            tensions,
            json,
        }) => simulate::run(profile, tensions, *json),
        Some(Command::Estimate {
            profile,
            displacements,
            slack,
            json,
            input,
            output,
            noise_mm,
        }) => estimate::run(&estimate::EstimateArgs {
            profile,
            displacements: displacements.as_deref(),
            slack: slack.as_deref(),
            json: *json,
            input: input.as_deref(),
            noise_mm: *noise_mm,
            output: output.as_deref(),
        }),
        Some(Command::Stream(args)) => stream::run(args),
        Some(Command::FakeDevice(args)) => fake_device::run(args),
        Some(Command::Replay(args)) if !args.headless => {
            app::replay(&args.log, args.profile.as_deref(), args.speed, &cli.log_dir)
        }
        Some(Command::Replay(args)) => replay::run(args),
        Some(Command::Calibrate(args)) => calibrate::run(args),
        Some(Command::Plot(args)) => plot::run(args),
        None => app::run(&cli),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cablescope: {e}");
            ExitCode::from(2)
        }
    }
}
