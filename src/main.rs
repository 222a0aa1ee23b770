//! The `cablescope` command: parses the command line and hands over to the library. Every
//! refusal, clap's included, is one `cablescope: ...` line on stderr and exit status 2;
//! `--help` and `--version` print and exit 0.

use cablescope::cli::args::{Cli, Command};
use cablescope::cli::{app, calibrate, estimate, fake_device, plot, replay, simulate, stream};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    let g = &cli.globals;
    let refused = app::refuse_app_options(cli.max_tension_n, cli.command.is_some());
    let result = refused.and_then(|()| match &cli.command {
        Some(Command::Simulate { tensions, json }) => simulate::run(g, tensions, *json),
        Some(Command::Estimate {
            displacements,
            slack,
            json,
            input,
            output,
            force,
            fit,
        }) => estimate::run(&estimate::EstimateArgs {
            profile: g.profile.as_deref(),
            globals: g,
            displacements: displacements.as_deref(),
            slack: slack.as_deref(),
            json: *json,
            input: input.as_deref(),
            fit,
            output: output.as_deref(),
            force: *force,
        }),
        Some(Command::Stream(args)) => stream::run(g, args),
        Some(Command::FakeDevice(args)) => fake_device::run(g, args),
        Some(Command::Replay(args)) if !args.headless => app::replay(g, args),
        Some(Command::Replay(args)) => replay::run(g, args),
        Some(Command::Calibrate(args)) => g
            .refuse(
                &["--log-dir", "--demo", "--rate", "--port", "--baud"],
                "calibrate",
            )
            .and_then(|()| {
                if args.profile.trim().is_empty() {
                    Err("calibrate needs --profile (the profile to calibrate)".to_string())
                } else {
                    calibrate::run(args)
                }
            }),
        Some(Command::Plot(args)) => g
            .refuse(
                &["--log-dir", "--demo", "--rate", "--port", "--baud"],
                "plot",
            )
            .and_then(|()| plot::run(args)),
        None => app::run(g, cli.max_tension_n),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cablescope: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// A message on one line.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `--help`/`--version` printed with exit 0; any other clap error as one line, exit 2.
fn clap_exit(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let rendered = e.render().to_string();
    // The first paragraph is the error; the tips and usage after it are left out.
    let first = rendered.split("\n\n").next().unwrap_or("");
    let message = one_line(first.trim_start_matches("error:"));
    let message = if message.is_empty() {
        "the command line is not understood".to_string()
    } else {
        message
    };
    eprintln!("cablescope: {message} (see cablescope --help)");
    ExitCode::from(2)
}
