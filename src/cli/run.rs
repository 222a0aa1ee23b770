//! From a command line to an exit status: parsing (clap's errors as one line), the
//! subcommands, and what the process says when it ends. `main` is [`exit_code`]; the tests
//! call [`run_args`] in-process.

use super::args::{Cli, Command};
use super::calibrate::CalibrateArgs;
use super::globals::Globals;
use super::plot::PlotArgs;
use super::{app, calibrate, estimate, fake_device, plot, replay, simulate, stream};
use crate::session::console::{STDOUT_CLOSED, note, stderr_failed};
use clap::Parser;
use std::ffi::OsString;

/// The exit status of a command line: 0 when done (or when stdout's reader went away), 2 with
/// one `cablescope:` line on stderr when refused or failed.
pub fn exit_code<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match run_args(args) {
        Ok(()) if stderr_failed() => 2,
        Ok(()) => 0,
        Err(e) if e == STDOUT_CLOSED => 0,
        Err(e) => {
            note(&format!("cablescope: {}", one_line(&e)));
            2
        }
    }
}

/// Runs a command line (the program name first): Ok when done, else the message (one line
/// once [`one_line`] has joined it; [`STDOUT_CLOSED`] when stdout's reader went away).
pub fn run_args<I, T>(args: I) -> Result<(), String>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => return clap_result(&e),
    };
    dispatch(&cli)
}

/// The subcommand of a parsed command line.
fn dispatch(cli: &Cli) -> Result<(), String> {
    let top = &cli.globals;
    app::refuse_app_options(cli, cli.command.is_some())?;
    let profile_only = |own: &super::globals::ProfileOpt, what: &str| {
        top.for_subcommand(own.globals(), &["--profile"], what)
    };
    match &cli.command {
        Some(Command::Simulate {
            tensions,
            json,
            profile,
        }) => simulate::run(&profile_only(profile, "simulate")?, tensions, *json),
        Some(Command::Estimate {
            displacements,
            profile,
            slack,
            json,
            input,
            output,
            output_dir,
            jobs,
            force,
            fit,
        }) => {
            let g = profile_only(profile, "estimate")?;
            if !input.is_empty() {
                super::clean_up_on_signals()?;
            }
            estimate::run(&estimate::EstimateArgs {
                profile: g.profile.as_deref(),
                displacements: displacements.as_deref(),
                slack: slack.as_deref(),
                json: *json,
                input,
                fit,
                output: output.as_deref(),
                output_dir: output_dir.as_deref(),
                jobs: *jobs,
                force: *force,
            })
        }
        Some(Command::Stream(args)) => {
            let every = super::globals::APP_OPTIONS;
            stream::run(
                &top.for_subcommand(args.app.clone(), &every, "stream")?,
                args,
            )
        }
        Some(Command::FakeDevice(args)) => {
            let own = Globals {
                profile: args.profile.clone(),
                rate: args.rate,
                ..Globals::default()
            };
            let g = top.for_subcommand(own, &["--profile", "--rate"], "fake-device")?;
            fake_device::run(&g, args)
        }
        Some(Command::Replay(args)) => {
            let own = Globals {
                profile: args.profile.clone(),
                log_dir: args.log_dir.clone(),
                ..Globals::default()
            };
            if args.headless {
                let g = top.for_subcommand(own, &["--profile"], "replay --headless")?;
                super::clean_up_on_signals()?;
                replay::run(&g, args)
            } else {
                app::replay(
                    &top.for_subcommand(own, &["--profile", "--log-dir"], "replay")?,
                    args,
                )
            }
        }
        Some(Command::Calibrate(args)) => {
            let own = Globals {
                profile: Some(args.profile.clone()).filter(|p| !p.trim().is_empty()),
                ..Globals::default()
            };
            let g = top.for_subcommand(own, &["--profile"], "calibrate")?;
            let args = &CalibrateArgs {
                profile: g.profile.unwrap_or_default(),
                ..args.clone()
            };
            if args.profile.trim().is_empty() {
                return Err("calibrate needs --profile (the profile to calibrate)".to_string());
            }
            // Its inputs are read whole: only regular files (a FIFO would block, /dev/zero
            // never end).
            for input in &args.input {
                crate::session::input::open_input(input)?;
            }
            super::clean_up_on_signals()?;
            calibrate::run(args)
        }
        Some(Command::Plot(args)) => {
            let own = Globals {
                profile: args.profile.clone(),
                ..Globals::default()
            };
            let g = top.for_subcommand(own, &["--profile"], "plot")?;
            let args = &PlotArgs {
                profile: g.profile,
                ..args.clone()
            };
            super::clean_up_on_signals()?;
            plot::run(args)
        }
        None => app::run(top, cli.max_tension_n, cli.emit.as_deref(), &cli.device),
    }
}

/// A message on one line.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `--help`/`--version` printed (Ok); any other clap error as one line.
fn clap_result(e: &clap::Error) -> Result<(), String> {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        return e
            .print()
            .map_err(|e| crate::session::console::stdout_error(e).to_string());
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
    Err(format!("{message} (see cablescope --help)"))
}

/// A net under the `print!` family, for code that still prints with it: a failed print
/// (which panics) ends the process as a failed write should, not with a panic message: a
/// closed stdout pipe quietly with status 0, anything else with one `cablescope:` line and
/// status 2. Any other panic goes to the hook before it.
pub fn catch_print_failures() {
    let before = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        for stream in ["stdout", "stderr"] {
            if let Some(why) = message.strip_prefix(&format!("failed printing to {stream}: ")) {
                if stream == "stdout" && why.contains("Broken pipe") {
                    std::process::exit(0);
                }
                note(&format!("cablescope: {stream}: {why}"));
                std::process::exit(2);
            }
        }
        before(info);
    }));
}
