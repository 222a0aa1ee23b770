//! Why a live source cannot be set up: a rate, a baud, a format or a `--port` the stream
//! refuses before anything is opened. Each message is one line naming the option.

/// A source setting refused before anything is opened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SourceError {
    /// A baud rate outside the range a port may be opened with.
    #[error("--baud must be from {} to {} (got {baud})", range.0, range.1)]
    Baud {
        /// The baud rate given.
        baud: u32,
        /// The range it must be in (`serial::BAUD_RANGE`).
        range: (u32, u32),
    },
    /// A rate outside its range, or not finite \[Hz\].
    #[error("--rate must be a number of Hz from {} to {} (got {rate_hz})", range.0, range.1)]
    Rate {
        /// The rate given \[Hz\].
        rate_hz: f64,
        /// The range it must be in (`demo::RATE_RANGE_HZ`) \[Hz\].
        range: (f64, f64),
    },
    /// A device format no parser knows.
    #[error("--format {0}: unknown format (known: csv, mitutoyo, sylvac, plotter)")]
    Format(String),
    /// One `--port CH=PATH[,format=F][,baud=N]` that cannot be used.
    #[error("--port {spec}: {problem}")]
    Port {
        /// The option's value as given.
        spec: String,
        /// What is wrong with it.
        problem: PortProblem,
    },
    /// A format of one reading a line for a single port of a profile of several channels.
    #[error(
        "--format {0} sends one reading a line: give a port per channel (--port d1=PATH --port d2=PATH ...)"
    )]
    OneReading(&'static str),
    /// No port given.
    #[error("give the port: --port PATH, or --port CH=PATH per channel")]
    NoPort,
    /// Channels of the profile no `--port` reads.
    #[error(
        "no port for {missing}: a sample needs every reading of the profile {profile} ({names}), give --port CH=PATH for each"
    )]
    MissingPorts {
        /// The channels without a port, comma-separated.
        missing: String,
        /// The profile's name.
        profile: String,
        /// Every channel of the profile, comma-separated.
        names: String,
    },
}

/// What a port's setting `key` takes.
fn setting_range(key: &str) -> &'static str {
    match key {
        "bits" => "data bits must be 5, 6, 7 or 8",
        "parity" => "parity must be none, even or odd",
        "stop" => "stop bits must be 1 or 2",
        _ => "request must be dtr or line",
    }
}

/// What is wrong with one `--port` of several.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PortProblem {
    /// No `CH=` before the path.
    #[error("with several ports give each its channel, --port d1=PATH")]
    NoChannel,
    /// A channel the profile does not have.
    #[error("{channel} is not a reading of the profile {profile} ({names})")]
    UnknownChannel {
        /// The channel given.
        channel: String,
        /// The profile's name.
        profile: String,
        /// Every channel of the profile, comma-separated.
        names: String,
    },
    /// Nothing after `CH=`.
    #[error("no port path after {0}=")]
    NoPath(String),
    /// `format=` names no format.
    #[error("{0}")]
    Format(Box<SourceError>),
    /// `baud=` is not a whole number.
    #[error("baud={0} is not a whole number")]
    BaudNotANumber(String),
    /// `baud=` is outside `serial::BAUD_RANGE`.
    #[error("{0}")]
    Baud(Box<SourceError>),
    /// An option other than those a port takes.
    #[error(
        "'{0}' is not format=F, baud=N, bits=5..8, parity=none|even|odd, stop=1|2, poll=MS or request=dtr"
    )]
    Option(String),
    /// `bits=`, `parity=`, `stop=` or `request=` with a value it does not take.
    #[error("{key}={text}: {}", setting_range(key))]
    Setting {
        /// The key.
        key: &'static str,
        /// Its value as given.
        text: String,
    },
    /// `request=dtr` for a gauge that is not a polled Sylvac.
    #[error(
        "request=dtr drops DTR to ask a Sylvac gauge for a reading: give it with format=sylvac and poll=MS"
    )]
    DtrRequest,
    /// `poll=` is not a number of ms in range.
    #[error("poll={0} must be a number of ms from 1 to 60000")]
    Poll(String),
    /// A poll for a device that streams on its own.
    #[error(
        "a {0} device sends on its own and has no request to poll it with (poll is for mitutoyo and sylvac gauges)"
    )]
    NotPolled(&'static str),
    /// A second port for one channel.
    #[error("{channel} has a port already ({path})")]
    ChannelTwice {
        /// The channel.
        channel: String,
        /// The port it has.
        path: String,
    },
    /// One port given for two channels.
    #[error("{path} is the port of {channel} already (one program, one channel, one port)")]
    PathTwice {
        /// The port.
        path: String,
        /// The channel it reads already.
        channel: String,
    },
}
