//! The settings file (docs/streams.md, "Remembered ports"): the last ports opened, each with
//! its format, baud and framing, in `$XDG_CONFIG_HOME/cablescope/settings.toml` (else
//! `~/.config/cablescope/settings.toml`), for the app's port prompt and `stream` to offer
//! again. Nothing needs the file: a missing one is no settings; a broken one is one message
//! and is never overwritten (it may be the operator's own edit).

use super::formats::DeviceFormat;
use super::serial::{BAUD_RANGE, Framing, Parity, parse_data_bits, parse_stop_bits};
use super::spec::SourceSpec;
use crate::session::Sample;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The settings file's name in its folder.
pub const SETTINGS_FILE: &str = "cablescope/settings.toml";

/// Why the settings file cannot be read or written; every message is one line naming it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// The file exists and cannot be read.
    #[error("{path}: cannot read the settings ({message})")]
    Read {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
    /// The file is not settings this program can read.
    #[error("{path}: {message}; the settings are not used")]
    Broken {
        /// The file.
        path: String,
        /// What is wrong, with its line.
        message: String,
    },
    /// The file is broken, so it is kept as it is and nothing is remembered.
    #[error("{path}: {message}; not overwritten (fix or remove it to have the ports remembered)")]
    NotOverwritten {
        /// The file.
        path: String,
        /// What is wrong, with its line.
        message: String,
    },
    /// The file or its folder cannot be written.
    #[error("{path}: cannot save the settings ({message})")]
    Write {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

/// What is wrong with a settings file's text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum Problem {
    /// Not UTF-8.
    #[error("not UTF-8 text")]
    NotText,
    /// Not TOML of the file's keys (at a line, when known).
    #[error("{}{message}", line.map_or_else(String::new, |l| format!("line {l}: ")))]
    Syntax {
        /// The line, 1-based.
        line: Option<usize>,
        /// The TOML reader's message.
        message: String,
    },
    /// A value of the `n`-th `[[port]]` out of its range.
    #[error("[[port]] {n}: {key} = {value}: {takes}")]
    Value {
        /// The table's number, 1-based.
        n: usize,
        /// The key.
        key: &'static str,
        /// Its value as written.
        value: String,
        /// What it takes.
        takes: String,
    },
}

/// One port remembered: what `--port` and its options said.
#[derive(Debug, Clone, PartialEq)]
pub struct RememberedPort {
    /// The channel of a gauge per channel (`d2`); None: one port of every channel.
    pub channel: Option<String>,
    /// The port's path.
    pub path: String,
    /// Its device's format.
    pub format: DeviceFormat,
    /// Its baud rate.
    pub baud: u32,
    /// Its data bits, parity and stop bits.
    pub framing: Framing,
}

impl RememberedPort {
    /// The port as `--port` takes it: `d1=/dev/ttyUSB0,format=mitutoyo,baud=9600,bits=8,
    /// parity=none,stop=1` for a gauge, the path alone for a port of every channel (its
    /// format and baud then go to `--format` and `--baud`).
    pub fn port_spec(&self) -> String {
        match &self.channel {
            None => self.path.clone(),
            Some(channel) => format!(
                "{channel}={},format={},baud={},bits={},parity={},stop={}",
                self.path,
                self.format.name(),
                self.baud,
                self.framing.data_bits,
                self.framing.parity.name(),
                self.framing.stop_bits
            ),
        }
    }
}

/// What the settings file remembers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Settings {
    /// The last ports opened together, in the profile's channel order.
    pub ports: Vec<RememberedPort>,
}

impl Settings {
    /// The ports of `source` (none for the demo).
    pub fn of_source(source: &SourceSpec) -> Option<Settings> {
        let ports = match source {
            SourceSpec::Serial {
                path,
                baud,
                format,
                framing,
            } => vec![RememberedPort {
                channel: None,
                path: path.clone(),
                format: *format,
                baud: *baud,
                framing: *framing,
            }],
            SourceSpec::Gauges { ports, .. } => ports
                .iter()
                .map(|p| RememberedPort {
                    channel: Some(p.channel.name()),
                    path: p.path.clone(),
                    format: p.format,
                    baud: p.baud,
                    framing: p.framing,
                })
                .collect(),
            SourceSpec::Demo { .. } => return None,
        };
        Some(Settings { ports })
    }
}

/// Remembering a source's ports once they gave a whole sample (the first with every
/// reading), as `stream` and the app both do: saved once per source.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Remember {
    /// The settings file (None: nothing is remembered).
    path: Option<PathBuf>,
    /// Whether the ports were saved (or tried) already.
    done: bool,
}

impl Remember {
    /// Remembers into the settings file at `path` (None: not at all).
    pub fn to(path: Option<PathBuf>) -> Remember {
        Remember { path, done: false }
    }

    /// Whether a sample may still be the one that saves the ports.
    pub fn waiting(&self) -> bool {
        !self.done && self.path.is_some()
    }

    /// Saves the ports of `source` (asked for only then) the first time `sample` has every
    /// reading; the saved settings, or why they could not be saved (once).
    pub fn sample(
        &mut self,
        sample: &Sample,
        source: impl FnOnce() -> Option<SourceSpec>,
    ) -> Result<Option<Settings>, SettingsError> {
        if !self.waiting() || !sample.missing().is_empty() {
            return Ok(None);
        }
        self.done = true;
        match (&self.path, source().as_ref().and_then(Settings::of_source)) {
            (Some(path), Some(settings)) => save(path, &settings).map(|()| Some(settings)),
            _ => Ok(None),
        }
    }
}

/// The file as written: plain values, checked on the way in.
#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SettingsFile {
    #[serde(default, rename = "port", skip_serializing_if = "Vec::is_empty")]
    ports: Vec<PortEntry>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PortEntry {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    channel: Option<String>,
    path: String,
    format: String,
    baud: u32,
    data_bits: u8,
    parity: String,
    stop_bits: u8,
}

impl PortEntry {
    fn of(p: &RememberedPort) -> PortEntry {
        PortEntry {
            channel: p.channel.clone(),
            path: p.path.clone(),
            format: p.format.name().to_string(),
            baud: p.baud,
            data_bits: p.framing.data_bits,
            parity: p.framing.parity.name().to_string(),
            stop_bits: p.framing.stop_bits,
        }
    }

    /// The port, or what is wrong with the `n`-th (1-based) `[[port]]`.
    fn checked(self, n: usize) -> Result<RememberedPort, Problem> {
        let bad = |key: &'static str, value: String, takes: &str| Problem::Value {
            n,
            key,
            value,
            takes: takes.to_string(),
        };
        if self.path.trim().is_empty() {
            return Err(bad("path", "\"\"".into(), "a port needs its path"));
        }
        if let Some(c) = &self.channel
            && c.trim().is_empty()
        {
            return Err(bad(
                "channel",
                "\"\"".into(),
                "a channel needs its name (d1)",
            ));
        }
        let format = DeviceFormat::parse(&self.format).map_err(|_| {
            bad(
                "format",
                format!("{:?}", self.format),
                "must be csv, mitutoyo, sylvac or plotter",
            )
        })?;
        if !(BAUD_RANGE.0..=BAUD_RANGE.1).contains(&self.baud) {
            return Err(bad(
                "baud",
                self.baud.to_string(),
                &format!("must be from {} to {}", BAUD_RANGE.0, BAUD_RANGE.1),
            ));
        }
        let data_bits = parse_data_bits(&self.data_bits.to_string()).ok_or_else(|| {
            bad(
                "data_bits",
                self.data_bits.to_string(),
                "must be 5, 6, 7 or 8",
            )
        })?;
        let parity = Parity::parse(&self.parity).ok_or_else(|| {
            bad(
                "parity",
                format!("{:?}", self.parity),
                "must be none, even or odd",
            )
        })?;
        let stop_bits = parse_stop_bits(&self.stop_bits.to_string())
            .ok_or_else(|| bad("stop_bits", self.stop_bits.to_string(), "must be 1 or 2"))?;
        Ok(RememberedPort {
            channel: self.channel,
            path: self.path,
            format,
            baud: self.baud,
            framing: Framing {
                data_bits,
                parity,
                stop_bits,
            },
        })
    }
}

/// Where the settings file is: `$XDG_CONFIG_HOME/cablescope/settings.toml` when that is an
/// absolute path, else `$HOME/.config/cablescope/settings.toml`; None without either.
pub fn settings_path() -> Option<PathBuf> {
    settings_path_from(
        std::env::var_os("XDG_CONFIG_HOME"),
        std::env::var_os("HOME"),
    )
}

/// [`settings_path`] of these values of `XDG_CONFIG_HOME` and `HOME`.
pub fn settings_path_from(xdg: Option<OsString>, home: Option<OsString>) -> Option<PathBuf> {
    let absolute = |v: Option<OsString>| v.map(PathBuf::from).filter(|p| p.is_absolute());
    absolute(xdg)
        .or_else(|| absolute(home).map(|h| h.join(".config")))
        .map(|dir| dir.join(SETTINGS_FILE))
}

/// The settings in `path`: None when there is no file.
pub fn load(path: &Path) -> Result<Option<Settings>, SettingsError> {
    let text = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(SettingsError::Read {
                path: path.display().to_string(),
                message: e.to_string(),
            });
        }
    };
    parse(&text)
        .map(Some)
        .map_err(|problem| SettingsError::Broken {
            path: path.display().to_string(),
            message: problem.to_string(),
        })
}

/// The settings of a file's bytes, or what is wrong with them (one line, with its line).
fn parse(bytes: &[u8]) -> Result<Settings, Problem> {
    let text = std::str::from_utf8(bytes).map_err(|_| Problem::NotText)?;
    let file: SettingsFile = toml::from_str(text).map_err(|e| Problem::Syntax {
        line: e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
        message: e.message().lines().next().unwrap_or("").trim().to_string(),
    })?;
    let ports = file
        .ports
        .into_iter()
        .enumerate()
        .map(|(k, p)| p.checked(k + 1))
        .collect::<Result<_, _>>()?;
    Ok(Settings { ports })
}

/// The text of the settings file of `settings`.
pub fn text_of(settings: &Settings) -> Result<String, toml::ser::Error> {
    let file = SettingsFile {
        ports: settings.ports.iter().map(PortEntry::of).collect(),
    };
    let body = toml::to_string(&file)?;
    Ok(format!(
        "# What cablescope remembers: the last ports opened (rewritten by cablescope; the\n\
         # app and stream work without this file).\n\n{body}"
    ))
}

/// Writes `settings` to `path` under a temporary name renamed into place (its folder made
/// when missing). A file there that is not settings this program reads is left as it is:
/// [`SettingsError::NotOverwritten`].
pub fn save(path: &Path, settings: &Settings) -> Result<(), SettingsError> {
    let shown = path.display().to_string();
    let write_err = |message: String| SettingsError::Write {
        path: shown.clone(),
        message,
    };
    match load(path) {
        Ok(_) => {}
        Err(SettingsError::Broken { path, message }) => {
            return Err(SettingsError::NotOverwritten { path, message });
        }
        Err(e) => return Err(e),
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| write_err(e.to_string()))?;
    }
    let text = text_of(settings).map_err(|e| write_err(e.to_string()))?;
    crate::session::write_file_atomically(path, text.as_bytes(), &[], true)
        .map(|_| ())
        .map_err(|e| write_err(e.to_string()))
}
