//! What devices send (docs/streams.md, "Device formats"): the project's own line protocol
//! (`csv`), a Mitutoyo gauge's `01A+0000.123`, a Sylvac gauge's `+12.345` (and its `ERRn`), and
//! the Serial Plotter's `label:value` pairs that Arduino and Teensy encoder sketches print. A
//! gauge's format gives one reading a line: such a port reads one channel (`--port d2=PATH`).

use super::protocol::{LineError, LineLayout, Parsed, number, parse_line_of};
use super::source_error::SourceError;
use crate::session::Sample;

/// A device's line format (`--format`, or `format=` in a `--port CH=PATH,...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DeviceFormat {
    /// The line protocol: plain numbers in channel order, or `key=value` pairs.
    #[default]
    Csv,
    /// `01A+0000.123`: a two-digit channel, a status letter (A: a reading), the value in mm.
    Mitutoyo,
    /// `+12.345` in mm (a trailing `mm`, or `in` for inches, allowed); `ERRn` is a device error.
    Sylvac,
    /// `label:value` pairs separated by spaces, tabs or commas, the labels the channels'
    /// names (`d1:9.17 d2:-4.48 d3:-4.34`).
    Plotter,
}

impl DeviceFormat {
    /// Every format, in the order `--format` lists them.
    pub const ALL: [DeviceFormat; 4] = [
        DeviceFormat::Csv,
        DeviceFormat::Mitutoyo,
        DeviceFormat::Sylvac,
        DeviceFormat::Plotter,
    ];

    /// `csv`, `mitutoyo`, `sylvac` or `plotter`.
    pub fn name(self) -> &'static str {
        match self {
            DeviceFormat::Csv => "csv",
            DeviceFormat::Mitutoyo => "mitutoyo",
            DeviceFormat::Sylvac => "sylvac",
            DeviceFormat::Plotter => "plotter",
        }
    }

    /// The format named `text`, refused naming the known ones.
    pub fn parse(text: &str) -> Result<DeviceFormat, SourceError> {
        let t = text.trim().to_ascii_lowercase();
        DeviceFormat::ALL
            .into_iter()
            .find(|f| f.name() == t)
            .ok_or_else(|| SourceError::Format(text.to_string()))
    }

    /// What a gauge of this format is sent to ask for one reading (Mitutoyo's virtual-COM
    /// mode `1` CR, Sylvac's `?` CR); None for a device that streams on its own.
    pub fn request(self) -> Option<&'static [u8]> {
        match self {
            DeviceFormat::Mitutoyo => Some(b"1\r"),
            DeviceFormat::Sylvac => Some(b"?\r"),
            DeviceFormat::Csv | DeviceFormat::Plotter => None,
        }
    }

    /// Whether a line holds one reading (a gauge's format), so a port of it reads one channel.
    pub fn one_reading(self) -> bool {
        matches!(self, DeviceFormat::Mitutoyo | DeviceFormat::Sylvac)
    }

    /// Parses one line (without its end) of the channels of `layout` (one channel for a
    /// gauge's format).
    pub fn parse_line(self, line: &[u8], layout: &LineLayout) -> Result<Parsed, LineError> {
        match self {
            DeviceFormat::Csv => parse_line_of(line, layout),
            DeviceFormat::Plotter => {
                // `label:value` is the protocol's `key=value` with another separator.
                let keyed: Vec<u8> = line
                    .iter()
                    .map(|&b| if b == b':' { b'=' } else { b })
                    .collect();
                parse_line_of(&keyed, layout)
            }
            DeviceFormat::Mitutoyo | DeviceFormat::Sylvac => {
                let text = std::str::from_utf8(line).map_err(|_| LineError::NotUtf8)?;
                let text = text.trim();
                if text.is_empty() {
                    return Ok(Parsed::Ignored);
                }
                let value = if self == DeviceFormat::Mitutoyo {
                    mitutoyo(text)?
                } else {
                    sylvac(text)?
                };
                if layout.len() != 1 {
                    return Err(LineError::FieldCount {
                        expected: layout.len(),
                        got: 1,
                        names: layout.names().to_string(),
                    });
                }
                Ok(Parsed::Sample(Sample {
                    device_time: None,
                    values: vec![value],
                    received_each: Vec::new(),
                }))
            }
        }
    }
}

/// `01A+0000.123` (the value in mm; the unit is implied by the decimals).
fn mitutoyo(text: &str) -> Result<f64, LineError> {
    let short = || text.chars().take(40).collect::<String>();
    let bytes = text.as_bytes();
    if bytes.len() < 5 || !bytes[0].is_ascii_digit() || !bytes[1].is_ascii_digit() {
        return Err(LineError::NotANumber {
            field: 1,
            text: short(),
        });
    }
    match bytes[2] {
        b'A' => number(&text[3..], 1),
        status if status.is_ascii_alphabetic() => Err(LineError::Device(format!(
            "Mitutoyo status {} in {}",
            status as char,
            short()
        ))),
        _ => Err(LineError::NotANumber {
            field: 1,
            text: short(),
        }),
    }
}

/// `+12.345`, `-0.005 mm`, `+0.4860 in`; `ERR3` is a device error.
fn sylvac(text: &str) -> Result<f64, LineError> {
    if text.len() >= 3 && text[..3].eq_ignore_ascii_case("ERR") {
        return Err(LineError::Device(format!(
            "Sylvac {}",
            text.chars().take(40).collect::<String>()
        )));
    }
    let lower = text.to_ascii_lowercase();
    let (number_text, scale) = match lower.strip_suffix("in") {
        Some(rest) => (rest.trim(), 25.4),
        None => (lower.strip_suffix("mm").unwrap_or(&lower).trim(), 1.0),
    };
    number(number_text, 1).map(|v| v * scale)
}
