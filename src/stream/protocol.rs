//! The line protocol of a live stream (pure, no I/O): framing bytes into lines, parsing a line
//! into a sample, encoder counts to mm, and taring.
//!
//! One sample per line, ending in LF, CRLF or CR. Fields are separated by commas, semicolons, tabs
//! or spaces (runs of them count as one). A sample is either one plain number per channel in
//! the profile's channel order (`9.17,-4.48,-4.34`: the sensing cables, then the encoders, the
//! load cells and the tracker's x, y, z) or `key=value` pairs, one per channel (`d1..dN` for
//! the sensing cables, `aJ` for the encoder of actuating cable J, `fJ` for its load cell \[N\],
//! `px py pz` for the tracker's point), in any order, with an optional device time
//! `t=12.345` \[s\]. Empty lines, lines starting with `#` and a header line of names
//! (`d1,d2,d3`) are ignored. Anything else that is not a sample is a [`LineError`].

use crate::model::{ChannelKind, Profile};
pub use crate::session::Sample;

/// The longest line accepted, without its end of line \[bytes\].
pub const MAX_LINE: usize = 4096;

/// How many bytes of a bad line are kept for the errors log.
pub const KEPT_BYTES: usize = 200;

/// The largest reading a line may carry (mm or counts): an f64 integer is exact up to about
/// 9e15, and a log cell of it is at most 23 characters.
pub const MAX_VALUE: f64 = 1e15;

/// The largest device time `t` \[s\]: 1e10 s is 317 years (a Unix time in seconds is 1.7e9).
pub const MAX_DEVICE_TIME_S: f64 = 1e10;

/// Why a line is not a sample. A field is 1-based, counted from the line's start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LineError {
    /// The line is not UTF-8 text.
    #[error("not UTF-8")]
    NotUtf8,
    /// The line passed [`MAX_LINE`] bytes; the bytes seen of it.
    #[error(
        "over {MAX_LINE} bytes without an end of line ({0} bytes seen, the rest up to the next LF discarded)"
    )]
    TooLong(usize),
    /// The line has a plain number per channel, but not the right count.
    #[error("expected {expected} values ({names}), got {got}")]
    FieldCount {
        /// The number of channels.
        expected: usize,
        /// The number of values on the line.
        got: usize,
        /// The channels in order: `d1..d3`, `d1..d3, a1, a2, px, py, pz`.
        names: String,
    },
    /// A `key=value` line lacks channels: the keys missing, and every channel's.
    #[error("no {0}: a sample has every channel ({1})")]
    Missing(String, String),
    /// A field is not a number.
    #[error("field {field}: '{text}' is not a number")]
    NotANumber {
        /// The field, 1-based.
        field: usize,
        /// Its text (at most 40 characters).
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("field {field}: {text} is not a finite number")]
    NotFinite {
        /// The field, 1-based.
        field: usize,
        /// Its text (at most 40 characters).
        text: String,
    },
    /// A field's value is beyond [`MAX_VALUE`].
    #[error("field {field}: {text} is out of range (|value| up to {MAX_VALUE:e})")]
    OutOfRange {
        /// The field, 1-based.
        field: usize,
        /// Its text (at most 40 characters).
        text: String,
    },
    /// The device time `t` is beyond [`MAX_DEVICE_TIME_S`].
    #[error(
        "field {field}: device time t={text} is out of range (|t| up to {MAX_DEVICE_TIME_S:e} s)"
    )]
    DeviceTime {
        /// The field, 1-based.
        field: usize,
        /// Its value's text (at most 40 characters).
        text: String,
    },
    /// A key that is no channel of the profile: the key, and the channels there are.
    #[error("unknown key '{0}' (expected t or {1})")]
    UnknownKey(String, String),
    /// A key given twice on one line.
    #[error("key '{0}' appears twice")]
    DuplicateKey(String),
    /// A line with both `key=value` pairs and plain numbers.
    #[error("mixes key=value pairs and plain numbers")]
    Mixed,
    /// The device said it has no reading (Sylvac's `ERRn`, a Mitutoyo status other than A).
    #[error("device error: {0}")]
    Device(String),
    /// The readings of a sample assembled from several gauges were received too far apart.
    #[error(
        "readings {spread_ms:.0} ms apart ({first} to {last}), more than --max-skew-ms {max_ms:.0}: not mixed into one sample"
    )]
    Skew {
        /// The time between the first and the last reading received \[ms\].
        spread_ms: f64,
        /// The widest spread allowed, `--max-skew-ms` \[ms\].
        max_ms: f64,
        /// The channel received first (`d1`).
        first: String,
        /// The channel received last.
        last: String,
    },
}

/// What one line is.
#[derive(Debug, Clone, PartialEq)]
pub enum Parsed {
    /// A sample of every channel.
    Sample(Sample),
    /// A comment, a header of names or an empty line.
    Ignored,
}

fn is_separator(c: char) -> bool {
    matches!(c, ',' | ';' | '\t' | ' ')
}

/// A name of a header line: a letter, then letters, digits or `_`; not a number like `nan`.
fn is_name(token: &str) -> bool {
    let mut chars = token.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && token.parse::<f64>().is_err()
}

/// Parses a finite number of at most [`MAX_VALUE`]; `field` is 1-based, for the message.
pub(crate) fn number(text: &str, field: usize) -> Result<f64, LineError> {
    let quoted = || text.chars().take(40).collect();
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= MAX_VALUE => Ok(v),
        Ok(v) if v.is_finite() => Err(LineError::OutOfRange {
            field,
            text: quoted(),
        }),
        Ok(_) => Err(LineError::NotFinite {
            field,
            text: quoted(),
        }),
        Err(_) => Err(LineError::NotANumber {
            field,
            text: quoted(),
        }),
    }
}

/// The channels a line carries, in order, with their keys (`d1`, `a2`, `f1`, `px`).
#[derive(Debug, Clone, PartialEq)]
pub struct LineLayout {
    keys: Vec<String>,
    /// `d1..d3, a1, a2`: the channels for a message.
    names: String,
}

impl LineLayout {
    /// The channels of a profile ([`Profile::channels`]).
    pub fn for_profile(profile: &Profile) -> LineLayout {
        LineLayout::of(&profile.channels())
    }

    /// Channels `kinds`, in order.
    pub fn of(kinds: &[ChannelKind]) -> LineLayout {
        let sensing = kinds
            .iter()
            .take_while(|k| matches!(k, ChannelKind::Sensing(_)))
            .count();
        let mut parts = Vec::new();
        match sensing {
            0 => {}
            1 => parts.push("d1".to_string()),
            n => parts.push(format!("d1..d{n}")),
        }
        parts.extend(kinds[sensing..].iter().map(|k| k.name()));
        LineLayout {
            keys: kinds.iter().map(|k| k.name()).collect(),
            names: parts.join(", "),
        }
    }

    /// `channels` sensing cables, `d1..dN`.
    pub fn sensing(channels: usize) -> LineLayout {
        LineLayout::of(&(0..channels).map(ChannelKind::Sensing).collect::<Vec<_>>())
    }

    /// How many values a sample has.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Whether a sample has no value (a profile without channels).
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The channel of key `key` (lower case), 0-based.
    fn slot(&self, key: &str) -> Option<usize> {
        self.keys.iter().position(|k| k == key)
    }

    /// The channels for a message: `d1..d3, a1, a2`.
    pub fn names(&self) -> &str {
        &self.names
    }
}

/// Parses one line (without its LF; a trailing CR is allowed) of a stream of `channels`
/// sensing cables, `d1..dN` (see [`parse_line_of`] for other channels).
pub fn parse_line(line: &[u8], channels: usize) -> Result<Parsed, LineError> {
    parse_line_of(line, &LineLayout::sensing(channels))
}

/// Parses one line (without its LF; a trailing CR is allowed) of a stream of the channels of
/// `layout`.
pub fn parse_line_of(line: &[u8], layout: &LineLayout) -> Result<Parsed, LineError> {
    let channels = layout.len();
    let text = std::str::from_utf8(line).map_err(|_| LineError::NotUtf8)?;
    let text = text.trim_end_matches('\r').trim();
    if text.is_empty() || text.starts_with('#') {
        return Ok(Parsed::Ignored);
    }
    let tokens: Vec<&str> = text.split(is_separator).filter(|t| !t.is_empty()).collect();
    let keyed = tokens.iter().filter(|t| t.contains('=')).count();
    if keyed == 0 {
        if tokens.iter().all(|t| is_name(t)) {
            return Ok(Parsed::Ignored);
        }
        if tokens.len() != channels {
            return Err(LineError::FieldCount {
                expected: channels,
                got: tokens.len(),
                names: layout.names().to_string(),
            });
        }
        let values = tokens
            .iter()
            .enumerate()
            .map(|(i, t)| number(t, i + 1))
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(Parsed::Sample(Sample {
            device_time: None,
            values,
            received_each: Vec::new(),
        }));
    }
    if keyed != tokens.len() {
        return Err(LineError::Mixed);
    }
    let mut values: Vec<Option<f64>> = vec![None; channels];
    let mut device_time = None;
    for (i, token) in tokens.iter().enumerate() {
        let (key, value) = token.split_once('=').unwrap_or((token, ""));
        let key_lc = key.trim().to_ascii_lowercase();
        let v = number(value.trim(), i + 1)?;
        let slot = if key_lc == "t" {
            if v.abs() > MAX_DEVICE_TIME_S {
                return Err(LineError::DeviceTime {
                    field: i + 1,
                    text: value.trim().chars().take(40).collect(),
                });
            }
            &mut device_time
        } else {
            match layout.slot(&key_lc) {
                Some(j) => &mut values[j],
                None => {
                    return Err(LineError::UnknownKey(
                        key.chars().take(40).collect(),
                        layout.names().to_string(),
                    ));
                }
            }
        };
        if slot.replace(v).is_some() {
            return Err(LineError::DuplicateKey(key.to_string()));
        }
    }
    let missing: Vec<&str> = values
        .iter()
        .zip(&layout.keys)
        .filter(|(v, _)| v.is_none())
        .map(|(_, k)| k.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(LineError::Missing(
            missing.join(", "),
            layout.names().to_string(),
        ));
    }
    Ok(Parsed::Sample(Sample {
        device_time,
        values: values.into_iter().flatten().collect(),
        received_each: Vec::new(),
    }))
}

/// What the framer found in the bytes.
#[derive(Debug, Clone, PartialEq)]
pub enum Frame {
    /// A complete line, without its end (LF, CR LF or CR).
    Line(Vec<u8>),
    /// A line longer than [`MAX_LINE`]: its first [`KEPT_BYTES`] bytes and the bytes seen of it
    /// when it passed the cap (the rest, up to the next LF, is discarded unseen).
    TooLong {
        /// Its first [`KEPT_BYTES`] bytes.
        start: Vec<u8>,
        /// The bytes seen of it when it passed the cap.
        length: usize,
    },
}

/// Splits a byte stream into lines ending in LF, CR LF or a CR alone (a device that ends
/// its lines with CR only). Holds at most [`MAX_LINE`] bytes whatever it is fed: an
/// over-long line is reported once, when it passes the cap, and the rest of it (up to the
/// next end of line) is discarded.
#[derive(Debug, Default)]
pub struct LineFramer {
    buf: Vec<u8>,
    /// Inside an over-long line: bytes discarded so far.
    discarding: Option<usize>,
    /// The last line ended with a CR: an LF first in the next bytes is part of its end.
    after_cr: bool,
}

impl LineFramer {
    /// A framer with no bytes held.
    pub fn new() -> LineFramer {
        LineFramer::default()
    }

    /// Feeds bytes; calls `out` for every complete line and every over-long one.
    pub fn feed(&mut self, mut data: &[u8], mut out: impl FnMut(Frame)) {
        while !data.is_empty() {
            if std::mem::take(&mut self.after_cr) && data[0] == b'\n' {
                data = &data[1..];
                continue;
            }
            let newline = data.iter().position(|&b| b == b'\n' || b == b'\r');
            let (chunk, rest, ended) = match newline {
                Some(i) => {
                    self.after_cr = data[i] == b'\r';
                    (&data[..i], &data[i + 1..], true)
                }
                None => (data, &data[data.len()..], false),
            };
            data = rest;
            if let Some(n) = &mut self.discarding {
                *n += chunk.len();
                if ended {
                    self.discarding = None;
                }
                continue;
            }
            if self.buf.len() + chunk.len() > MAX_LINE {
                let length = self.buf.len() + chunk.len();
                let mut start = std::mem::take(&mut self.buf);
                start.extend_from_slice(&chunk[..chunk.len().min(KEPT_BYTES)]);
                start.truncate(KEPT_BYTES);
                out(Frame::TooLong { start, length });
                self.buf = Vec::new();
                if !ended {
                    self.discarding = Some(0);
                }
                continue;
            }
            self.buf.extend_from_slice(chunk);
            if ended {
                out(Frame::Line(std::mem::take(&mut self.buf)));
            }
        }
    }

    /// Forgets a partial line (the device went away mid-line: it is never half-used).
    pub fn reset(&mut self) {
        self.buf.clear();
        self.discarding = None;
        self.after_cr = false;
    }

    /// Bytes of the partial line held.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }
}
