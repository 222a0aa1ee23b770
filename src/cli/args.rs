//! The command line's grammar: global options and the subcommands (clap derive).

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "cablescope",
    version,
    about = "Shape and tension estimation for cable-driven continuum robots"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Without a subcommand: the bench app's profile, a file or a built-in name.
    #[arg(long, default_value = "single-3")]
    pub profile: String,
    /// Without a subcommand: where the bench app writes its session logs.
    #[arg(long, default_value = "logs")]
    pub log_dir: std::path::PathBuf,
    /// Without a subcommand: stream the built-in demo (model displacements of a slow tension
    /// sweep around all sectors, 0.02 mm noise) into the app.
    #[arg(long, conflicts_with = "port")]
    pub demo: bool,
    /// Rate of `--demo` [Hz].
    #[arg(long, default_value_t = crate::stream::demo::DEFAULT_RATE, requires = "demo")]
    pub rate: f64,
    /// Without a subcommand: stream from this serial port (a device path, or a link to one).
    #[arg(long)]
    pub port: Option<String>,
    /// Baud rate of `--port`.
    #[arg(long, default_value_t = crate::stream::serial::DEFAULT_BAUD, requires = "port")]
    pub baud: u32,
}

#[derive(Subcommand)]
pub enum Command {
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
        /// Standard deviation of every displacement reading [mm] (default: the profile's
        /// `noise_mm`, 0.02 mm when it gives none).
        #[arg(long, allow_hyphen_values = true)]
        noise_mm: Option<f64>,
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
