//! `cablescope` with no subcommand, and `replay` without `--headless`: the bench app, started
//! on a live source when one is asked for.

use super::device_args::DeviceArgs;
use super::globals::Globals;
use super::replay::ReplayArgs;
use crate::session::FeedTarget;
use crate::stream::demo::DEFAULT_RATE;
use crate::tui::LiveSpec;

/// `--max-tension-n` and `--emit` before a subcommand are the app's: refused there (`stream`
/// and `replay` take their own `--emit` after the subcommand).
pub fn refuse_app_options(cli: &super::args::Cli, subcommand: bool) -> Result<(), String> {
    if cli.max_tension_n.is_some() && subcommand {
        return Err("--max-tension-n is the bench app's (no subcommand)".into());
    }
    if cli.emit.is_some() && subcommand {
        return Err(
            "--emit before a subcommand is the bench app's: give it after stream or replay \
             (cablescope stream --emit ...)"
                .into(),
        );
    }
    if let Some(flag) = cli.device.port_options_given().first()
        && subcommand
    {
        return Err(format!(
            "{flag} before a subcommand is the bench app's: give it after stream \
             (cablescope stream {flag} ...)"
        ));
    }
    Ok(())
}

/// The bench app with its options' profile, log folder and source (its ports opened as
/// `device` says, as `stream` does; the port prompt's defaults too), and the bars' full scale
/// `max_tension_n` (N) when the operator gives one.
pub fn run(
    g: &Globals,
    max_tension_n: Option<f64>,
    emit: Option<&str>,
    device: &DeviceArgs,
) -> Result<(), String> {
    let emit = emit.map(FeedTarget::parse).transpose()?;
    if emit == Some(FeedTarget::Stdout) {
        return Err(
            "--emit -: the app draws on the terminal; give --emit udp://HOST:PORT (stream \
             --emit - writes JSON lines with no UI)"
                .into(),
        );
    }
    if g.demo && !g.port.is_empty() {
        return Err("give either --demo or --port, not both".into());
    }
    if g.rate.is_some() && !g.demo {
        return Err("--rate is the rate of --demo: add --demo".into());
    }
    if g.baud.is_some() && g.port.is_empty() {
        return Err("--baud is the baud rate of --port: add --port".into());
    }
    if let Some(flag) = device.port_options_given().first()
        && g.demo
    {
        return Err(format!("{flag} is of --port, not of --demo"));
    }
    // Checked whatever the source, so that a bad value is named before anything else.
    let ports = device.port_options(g.baud)?;
    let live = match (g.demo, g.port.is_empty()) {
        (true, _) => Some(LiveSpec::Demo {
            rate_hz: g.rate.unwrap_or(DEFAULT_RATE),
        }),
        (false, false) => {
            let profile = super::profile(g.profile_or_default())?;
            let source = device.port_source(&ports, &g.port, &profile)?;
            Some(LiveSpec::of_source(source))
        }
        (false, true) => None,
    };
    Ok(crate::tui::run(
        g.profile_or_default(),
        &g.log_dir_or_default(),
        live,
        crate::tui::StartOptions {
            max_tension_n,
            emit,
            ports,
        },
    )?)
}

/// A recorded session log replayed into the app at its `--speed`.
pub fn replay(g: &Globals, args: &ReplayArgs) -> Result<(), String> {
    for (given, flag) in [
        (args.output.is_some(), "--output"),
        (args.output_dir.is_some(), "--output-dir"),
        (args.jobs.is_some(), "--jobs"),
        (args.force, "--force"),
    ] {
        if given {
            return Err(format!("{flag} is for replay --headless: add --headless"));
        }
    }
    let log = args.log()?;
    let fit = &args.fit;
    for (given, flag, key) in [
        (fit.noise_mm.is_some(), "--noise-mm", "n"),
        (fit.model_error_mm.is_some(), "--model-error-mm", "n"),
        (fit.driven.is_some(), "--driven", "d"),
    ] {
        if given {
            return Err(format!(
                "{flag} is for replay --headless; in the app's replay press {key}"
            ));
        }
    }
    Ok(crate::tui::run_replay(
        log,
        g.profile.as_deref(),
        args.speed,
        &g.log_dir_or_default(),
        |profile| fit.apply_filter(profile),
    )?)
}
