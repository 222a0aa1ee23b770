//! The command line's grammar: the app's options and the subcommands (clap derive).
//!
//! Each subcommand has its own options; the app's (`--profile`, `--log-dir`, `--demo`,
//! `--rate`, `--port`, `--baud`) given before a subcommand are its own when it takes them, and
//! refused when it does not (`Globals::for_subcommand`, in `globals.rs`), never ignored.
//! Numbers are checked when parsed (rates and bauds within the stream layer's bounds) and
//! may be negative where that is meaningful.

pub use super::globals::Globals;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// The command line: a subcommand (none starts the app) and the app's options.
#[derive(Parser)]
#[command(
    name = "cablescope",
    version,
    about = "Shape and tension estimation for cable-driven continuum robots"
)]
pub struct Cli {
    /// The subcommand; None starts the app.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The app's options (a subcommand's own when it takes them).
    #[command(flatten)]
    pub globals: Globals,
    /// The app's full scale of the tension bars (N) for the whole session, rounded up to 1,
    /// 2 or 5 times a power of ten [default: the profile's max_tension_n, else 10].
    #[arg(long, value_parser = super::globals::parse_positive, allow_hyphen_values = true)]
    pub max_tension_n: Option<f64>,
    /// The app's live feed out: every row logged also goes, as one JSON object (the keys of
    /// estimate --json), to udp://HOST:PORT.
    #[arg(long)]
    pub emit: Option<String>,
    /// The app's ports' device (as `stream` takes it): its format, framing, poll and, with a
    /// gauge per channel, the largest skew; also the defaults of the port prompt (`s`).
    #[command(flatten)]
    pub device: super::device_args::DeviceArgs,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Solve the static model for given tensions: displacements, tip and disk angles.
    Simulate {
        /// Actuating cable tensions in N, comma-separated (one per actuating cable).
        #[arg(long, allow_hyphen_values = true)]
        tensions: String,
        /// The robot.
        #[command(flatten)]
        profile: super::globals::ProfileOpt,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Estimate tensions and shape from measured sensing-cable displacements: one reading,
    /// or a CSV file of them.
    Estimate {
        /// Measured sensing displacements in mm, comma-separated (one per sensing cable).
        #[arg(long, allow_hyphen_values = true)]
        displacements: Option<String>,
        /// The robot.
        #[command(flatten)]
        profile: super::globals::ProfileOpt,
        /// Slack cables, 1-based, one per segment (e.g. 2, or 3,4); automatic when omitted.
        #[arg(long)]
        slack: Option<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// CSV files with columns d1..dN (mm) to estimate row by row (each file's robot:
        /// --profile, or the profile copy beside it); several with --output-dir.
        #[arg(long, num_args = 1..)]
        input: Vec<PathBuf>,
        /// Where the batch writes its results (CSV, with the profile copy beside it).
        #[arg(long, conflicts_with = "output_dir")]
        output: Option<PathBuf>,
        /// Where several --input files are written, each named as its input.
        #[arg(long)]
        output_dir: Option<PathBuf>,
        /// Files re-estimated at once with --output-dir (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Replace an existing output file.
        #[arg(long)]
        force: bool,
        /// The noise, model error and driven cables of the fit.
        #[command(flatten)]
        fit: super::fit_args::FitArgs,
    },
    /// Estimate and log a live stream (a serial port, or the demo) with no UI.
    Stream(super::stream::StreamArgs),
    /// Create a pseudo-terminal that streams the demo readings as a device would.
    FakeDevice(super::fake_device::FakeDeviceArgs),
    /// Feed a recorded session log back through the estimator.
    Replay(super::replay::ReplayArgs),
    /// Fit the profile (friction, stiffness, gravity roll, reading gains and offsets) to runs
    /// with known tensions, cross-validate it, and write the calibrated profile.
    Calibrate(super::calibrate::CalibrateArgs),
    /// Figures of session logs: tensions, estimated against applied, fit quality, tip path,
    /// displacements, and a one-page A4 summary (SVG, or PNG).
    Plot(super::plot::PlotArgs),
}
