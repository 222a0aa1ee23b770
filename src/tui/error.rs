//! Why the app cannot start, and why a value typed into it is refused: each message is one
//! line for the operator (the command line prints the first, the status line the second).

use crate::estimate::EstimateError;
use crate::model::ProfileError;
use crate::model::profile::OutOfRange;
use crate::session::feed::FeedError;
use crate::session::input::FileError;

/// Why the app did not start, or stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The profile cannot be loaded.
    #[error("{0}")]
    Profile(#[from] ProfileError),
    /// The estimator refuses the profile's settings.
    #[error("{0}")]
    Estimate(#[from] EstimateError),
    /// The log to replay cannot be read.
    #[error("{0}")]
    Recording(#[from] FileError),
    /// The live feed cannot start.
    #[error("{0}")]
    Feed(#[from] FeedError),
    /// A setting of the command line that the app refuses (the message says which).
    #[error("{0}")]
    Option(String),
    /// The log to replay has no row.
    #[error("{}: no row to replay", .0.display())]
    NothingToReplay(std::path::PathBuf),
    /// Standard output is not a terminal.
    #[error("the bench app needs a terminal (use a subcommand for batch work)")]
    NoTerminal,
    /// The terminal could not be set up, drawn on or restored.
    #[error("terminal: {0}")]
    Terminal(std::io::Error),
    /// The live source could not start.
    #[error("cannot start {label}: {source}")]
    Source {
        /// The source, as the header names it.
        label: String,
        /// Why.
        source: std::io::Error,
    },
    /// A replay's rows are fed by the app, not by a thread.
    #[error("{0}: a replay is fed by the app, not a thread")]
    NotThreaded(String),
}

/// Why an export was not written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// What was typed is refused (no path).
    #[error("{0}")]
    Refused(#[from] Refused),
    /// The file could not be written.
    #[error("{0}")]
    Write(#[from] crate::session::LogError),
}

/// A value typed into a field or a prompt that is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    /// A reading left empty.
    #[error("{0} is empty")]
    Empty(String),
    /// Not a number.
    #[error("{name}: '{text}' is not a number")]
    NotANumber {
        /// The field.
        name: String,
        /// What was typed.
        text: String,
    },
    /// Infinite or NaN.
    #[error("{name}: '{text}' is not a finite number")]
    NotFinite {
        /// The field.
        name: String,
        /// What was typed.
        text: String,
    },
    /// A negative tension.
    #[error("{name}: a cable tension cannot be negative ({text} N)")]
    NegativeTension {
        /// The field.
        name: String,
        /// What was typed.
        text: String,
    },
    /// A number of mm outside its range (the noise, the model error).
    #[error("the {what} {range}")]
    Range {
        /// `noise` or `model error`.
        what: &'static str,
        /// The value and its range.
        range: OutOfRange,
    },
    /// Not a number of mm.
    #[error("the {what}: '{text}' is not a number of mm")]
    NotMm {
        /// `noise` or `model error`.
        what: &'static str,
        /// What was typed (its first 20 characters).
        text: String,
    },
    /// Not a cable number.
    #[error("'{0}' is not a cable number (1, 2, ...)")]
    NotACable(String),
    /// No device path.
    #[error("type the device path (e.g. /dev/ttyUSB0 or a fake-device link)")]
    NoPath,
    /// A baud rate that is not a whole number.
    #[error("baud rate '{0}' is not a whole number")]
    Baud(String),
    /// A device path that does not exist (yet), of the ports typed (the second).
    #[error("{0} does not exist; Enter again to wait for it to appear")]
    Missing(String, String),
    /// Gauges per channel the prompt cannot open, and why.
    #[error("{0}")]
    Ports(String),
    /// No file path for the export.
    #[error("type a file path for the export")]
    NoExportPath,
    /// No profile path typed.
    #[error("type the path of a profile file")]
    NoProfilePath,
    /// A profile path that is no file.
    #[error("{0}: no such file")]
    NoProfileFile(String),
    /// A profile file that is no usable profile: why, on one line.
    #[error("{0}")]
    Profile(String),
}
