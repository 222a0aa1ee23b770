//! The `cablescope` command: parses the command line and hands over to the library.

use cablescope::cli;
use cablescope::tui::LiveSpec;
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
    /// Without a subcommand: the bench app's profile, a file or a built-in name.
    #[arg(long, default_value = "single-3")]
    profile: String,
    /// Without a subcommand: where the bench app writes its session logs.
    #[arg(long, default_value = "logs")]
    log_dir: std::path::PathBuf,
    /// Without a subcommand: stream the built-in demo (model displacements of a slow tension
    /// sweep around all sectors, 0.02 mm noise) into the app.
    #[arg(long, conflicts_with = "port")]
    demo: bool,
    /// Rate of `--demo` [Hz].
    #[arg(long, default_value_t = cablescope::io::demo::DEFAULT_RATE, requires = "demo")]
    rate: f64,
    /// Without a subcommand: stream from this serial port (a device path, or a link to one).
    #[arg(long)]
    port: Option<String>,
    /// Baud rate of `--port`.
    #[arg(long, default_value_t = cablescope::io::serial::DEFAULT_BAUD, requires = "port")]
    baud: u32,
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
    /// Estimate tensions and shape from measured sensing-cable displacements: one reading,
    /// or a CSV file of them.
    Estimate {
        /// A profile file, or a built-in name (single-3, single-4, two-6).
        #[arg(long, default_value = "single-3")]
        profile: String,
        /// Measured sensing displacements in mm, comma-separated (one per sensing cable).
        #[arg(long, allow_hyphen_values = true)]
        displacements: Option<String>,
        /// Slack cables, 1-based, one per segment (e.g. 2, or 3,4); automatic when omitted.
        #[arg(long)]
        slack: Option<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// A CSV file with columns d1..dN (mm) to estimate row by row.
        #[arg(long)]
        input: Option<std::path::PathBuf>,
        /// Where the batch writes its results (CSV).
        #[arg(long)]
        output: Option<std::path::PathBuf>,
    },
    /// Estimate and log a live stream (a serial port, or the demo) with no UI.
    Stream(cablescope::io::commands::StreamArgs),
    /// Create a pseudo-terminal that streams the demo readings as a device would.
    FakeDevice(cablescope::io::commands::FakeDeviceArgs),
    /// Feed a recorded session log back through the estimator.
    Replay(cablescope::io::commands::ReplayArgs),
}

/// A one-line error for the user; exit status 2.
fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("cablescope: {msg}");
    ExitCode::from(2)
}

fn exit(result: Result<(), String>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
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
        }) => exit(cli::simulate(&profile, &tensions, json)),
        Some(Command::Estimate {
            profile,
            displacements,
            slack,
            json,
            input,
            output,
        }) => exit(cli::estimate(&cli::EstimateArgs {
            profile: &profile,
            displacements: displacements.as_deref(),
            slack: slack.as_deref(),
            json,
            input: input.as_deref(),
            output: output.as_deref(),
        })),
        Some(Command::Stream(args)) => exit(cablescope::io::commands::stream(&args)),
        Some(Command::FakeDevice(args)) => exit(cablescope::io::commands::fake_device(&args)),
        Some(Command::Replay(args)) if !args.headless => exit(cablescope::tui::run_replay(
            &args.log,
            args.profile.as_deref(),
            args.speed,
            &cli.log_dir,
        )),
        Some(Command::Replay(args)) => exit(cablescope::io::commands::replay(&args)),
        None => {
            let live = match (cli.demo, cli.port) {
                (true, _) if !(cli.rate.is_finite() && cli.rate > 0.0) => {
                    return fail("--rate must be a positive number of readings a second");
                }
                (true, _) => Some(LiveSpec::Demo { rate_hz: cli.rate }),
                (false, Some(path)) => Some(LiveSpec::Serial {
                    path,
                    baud: cli.baud,
                }),
                (false, None) => None,
            };
            exit(cablescope::tui::run(&cli.profile, &cli.log_dir, live))
        }
    }
}
