//! Commands to a port while it streams (docs/streams.md, "Sending to a port"): text written to
//! the device (a zero, a request) and its DTR and RTS lines set. A port is owned by its reader
//! thread; a command reaches that thread over a channel of its own ([`PortControl`]), is
//! carried out between two reads, and comes back as a [`super::SourceEvent::Command`] saying
//! how it went: no lock is taken on the readings' path.

use std::sync::mpsc::{Receiver, Sender, TryRecvError};

/// One of a port's modem-control lines the operator sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModemLine {
    /// Data Terminal Ready.
    Dtr,
    /// Request To Send.
    Rts,
}

impl ModemLine {
    /// `DTR`, `RTS`.
    pub fn name(self) -> &'static str {
        match self {
            ModemLine::Dtr => "DTR",
            ModemLine::Rts => "RTS",
        }
    }
}

/// What a port is asked to do.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PortCommand {
    /// Write these bytes to the device.
    Send(Vec<u8>),
    /// Raise (true) or drop (false) a modem line.
    Set(ModemLine, bool),
}

impl PortCommand {
    /// `sent "1\r"`, `DTR off`, as a message says what was done.
    pub fn describe(&self) -> String {
        match self {
            PortCommand::Send(bytes) => format!("sent \"{}\"", escaped(bytes)),
            PortCommand::Set(line, on) => format!("{} {}", line.name(), on_off(*on)),
        }
    }
}

/// `on` or `off`.
pub fn on_off(on: bool) -> &'static str {
    if on { "on" } else { "off" }
}

/// Why a command to a port was not carried out; each message is one line naming the port.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CommandError {
    /// The port is not open now (unplugged, or not found yet).
    #[error(
        "{path} is not open now (unplugged or not found; retried every second): {what} not done"
    )]
    NotOpen {
        /// The port.
        path: String,
        /// What was asked (`sent "1\r"`, `DTR off`).
        what: String,
    },
    /// The device did not take the bytes.
    #[error("{path}: cannot send ({message})")]
    Write {
        /// The port.
        path: String,
        /// The system's reason.
        message: String,
    },
    /// The port refused to set the line (a pseudo-terminal has no modem lines).
    #[error(
        "{path}: cannot set {} {} ({message}); a pseudo-terminal and some adapters have no modem lines",
        line.name(),
        on_off(*on)
    )]
    Modem {
        /// The port.
        path: String,
        /// The line.
        line: ModemLine,
        /// The level asked for.
        on: bool,
        /// The system's reason.
        message: String,
    },
    /// The port's reader thread has ended (the source stopped).
    #[error("{path}: the port's reader has ended; nothing sent")]
    Ended {
        /// The port.
        path: String,
    },
    /// No port of that number in the source.
    #[error("the source has no port {0}")]
    NoPort(usize),
}

/// The way into one port's reader thread: what the port is, and the channel its commands go
/// over.
#[derive(Debug, Clone)]
pub struct PortControl {
    /// The port's path.
    pub path: String,
    tx: Sender<PortCommand>,
}

impl PortControl {
    /// The control of the port at `path`, and the end its reader thread takes commands from.
    pub fn new(path: &str) -> (PortControl, Receiver<PortCommand>) {
        let (tx, rx) = std::sync::mpsc::channel();
        let control = PortControl {
            path: path.to_string(),
            tx,
        };
        (control, rx)
    }

    /// Hands `command` to the reader thread (its outcome comes as a source event); an error
    /// when the thread has ended.
    pub fn send(&self, command: PortCommand) -> Result<(), CommandError> {
        self.tx.send(command).map_err(|_| CommandError::Ended {
            path: self.path.clone(),
        })
    }
}

/// The commands waiting for a reader thread, oldest first (none once every control is gone).
pub fn pending(commands: &Receiver<PortCommand>) -> Vec<PortCommand> {
    let mut out = Vec::new();
    loop {
        match commands.try_recv() {
            Ok(c) => out.push(c),
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => return out,
        }
    }
}

/// A text typed to send that is not what it means.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EscapeError {
    /// A backslash before a character that is no escape.
    #[error("\\{0} is no escape: type \\r, \\n, \\t, \\\\ or \\xHH")]
    Unknown(String),
    /// `\x` not followed by two hex digits.
    #[error("\\x{0} needs two hex digits (\\x0d)")]
    Hex(String),
    /// Nothing to send.
    #[error("nothing to send: type the text (\\r for a carriage return)")]
    Empty,
}

/// The bytes of `text` as typed to send: `\r`, `\n`, `\t`, `\\` and `\xHH` stand for their
/// bytes, every other character for its UTF-8.
pub fn unescape(text: &str) -> Result<Vec<u8>, EscapeError> {
    let mut out = Vec::new();
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            let mut buf = [0u8; 4];
            out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
            continue;
        }
        match chars.next() {
            Some('r') => out.push(b'\r'),
            Some('n') => out.push(b'\n'),
            Some('t') => out.push(b'\t'),
            Some('\\') => out.push(b'\\'),
            Some('x') => {
                let hex: String = chars.by_ref().take(2).collect();
                match u8::from_str_radix(&hex, 16) {
                    Ok(b) if hex.len() == 2 => out.push(b),
                    _ => return Err(EscapeError::Hex(hex)),
                }
            }
            Some(other) => return Err(EscapeError::Unknown(other.to_string())),
            None => return Err(EscapeError::Unknown(String::new())),
        }
    }
    if out.is_empty() {
        return Err(EscapeError::Empty);
    }
    Ok(out)
}

/// `bytes` as [`unescape`] takes them back: printable ASCII as it is, CR, LF, tab and the
/// backslash escaped, any other byte `\xHH`.
pub fn escaped(bytes: &[u8]) -> String {
    let mut out = String::new();
    for &b in bytes {
        match b {
            b'\r' => out.push_str("\\r"),
            b'\n' => out.push_str("\\n"),
            b'\t' => out.push_str("\\t"),
            b'\\' => out.push_str("\\\\"),
            b' '..=b'~' => out.push(char::from(b)),
            other => out.push_str(&format!("\\x{other:02x}")),
        }
    }
    out
}
