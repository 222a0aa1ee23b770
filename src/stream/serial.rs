//! The serial-port source: a reader thread per port that frames lines, reports a disconnect
//! and reopens the port every second until the device is back.

use super::control::{CommandError, ModemLine, PortCommand, PortControl, pending};
use super::formats::DeviceFormat;
use super::protocol::LineLayout;
use super::source::{LineReader, Outlet, SourceEvent, SourceHandle};
use super::source_error::SourceError;
use std::io::ErrorKind;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

/// Default baud rate of `--baud`.
pub const DEFAULT_BAUD: u32 = 115_200;
/// The baud rates a serial port may be opened with.
pub const BAUD_RANGE: (u32, u32) = (50, 4_000_000);

/// An error naming `--baud` unless `baud` is within [`BAUD_RANGE`].
pub fn check_baud(baud: u32) -> Result<(), SourceError> {
    if (BAUD_RANGE.0..=BAUD_RANGE.1).contains(&baud) {
        Ok(())
    } else {
        Err(SourceError::Baud {
            baud,
            range: BAUD_RANGE,
        })
    }
}

/// Parity of a serial port's characters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parity {
    /// No parity bit.
    #[default]
    None,
    /// Odd parity.
    Odd,
    /// Even parity.
    Even,
}

impl Parity {
    /// `none`, `odd`, `even` (also `n`, `o`, `e`), any case.
    pub fn parse(text: &str) -> Option<Parity> {
        match text.trim().to_ascii_lowercase().as_str() {
            "none" | "n" => Some(Parity::None),
            "odd" | "o" => Some(Parity::Odd),
            "even" | "e" => Some(Parity::Even),
            _ => None,
        }
    }

    /// `none`, `odd` or `even`, as `parity=` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Parity::None => "none",
            Parity::Odd => "odd",
            Parity::Even => "even",
        }
    }

    /// `N`, `O` or `E`, as in `7E2`.
    pub fn letter(self) -> char {
        match self {
            Parity::None => 'N',
            Parity::Odd => 'O',
            Parity::Even => 'E',
        }
    }
}

/// How a port's characters are framed: data bits, parity, stop bits (`8N1`, `7E2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Framing {
    /// Data bits, 5 to 8.
    pub data_bits: u8,
    /// The parity bit.
    pub parity: Parity,
    /// Stop bits, 1 or 2.
    pub stop_bits: u8,
}

impl Default for Framing {
    fn default() -> Framing {
        Framing::EIGHT_N_ONE
    }
}

impl Framing {
    /// 8 data bits, no parity, 1 stop bit: most devices.
    pub const EIGHT_N_ONE: Framing = Framing {
        data_bits: 8,
        parity: Parity::None,
        stop_bits: 1,
    };

    /// `8N1`, `7E2`.
    pub fn label(self) -> String {
        format!(
            "{}{}{}",
            self.data_bits,
            self.parity.letter(),
            self.stop_bits
        )
    }
}

/// `5`..`8` data bits.
pub fn parse_data_bits(text: &str) -> Option<u8> {
    text.trim().parse().ok().filter(|b| (5..=8).contains(b))
}

/// `1` or `2` stop bits.
pub fn parse_stop_bits(text: &str) -> Option<u8> {
    text.trim().parse().ok().filter(|b| matches!(b, 1 | 2))
}

/// The baud rate and framing a device of `format` talks at unless told otherwise: a Mitutoyo
/// gauge 9600 8N1, a Sylvac gauge 4800 7E2 (their makers' defaults), any other
/// [`DEFAULT_BAUD`] 8N1.
pub fn serial_defaults(format: DeviceFormat) -> (u32, Framing) {
    match format {
        DeviceFormat::Mitutoyo => (9600, Framing::EIGHT_N_ONE),
        DeviceFormat::Sylvac => (
            4800,
            Framing {
                data_bits: 7,
                parity: Parity::Even,
                stop_bits: 2,
            },
        ),
        DeviceFormat::Csv | DeviceFormat::Plotter => (DEFAULT_BAUD, Framing::EIGHT_N_ONE),
    }
}

/// The port of `path` as it is opened: its baud, framing and read timeout.
fn port_builder(
    path: &str,
    baud: u32,
    framing: Framing,
    timeout: Duration,
) -> serialport::SerialPortBuilder {
    let data_bits = match framing.data_bits {
        5 => serialport::DataBits::Five,
        6 => serialport::DataBits::Six,
        7 => serialport::DataBits::Seven,
        _ => serialport::DataBits::Eight,
    };
    let parity = match framing.parity {
        Parity::None => serialport::Parity::None,
        Parity::Odd => serialport::Parity::Odd,
        Parity::Even => serialport::Parity::Even,
    };
    let stop_bits = match framing.stop_bits {
        2 => serialport::StopBits::Two,
        _ => serialport::StopBits::One,
    };
    serialport::new(path, baud)
        .data_bits(data_bits)
        .parity(parity)
        .stop_bits(stop_bits)
        .timeout(timeout)
}

/// How long DTR is held low to ask a gauge for a reading (a Sylvac gauge sends on the edge).
pub const DTR_PULSE: Duration = Duration::from_millis(20);

/// How often a missing device is looked for again.
pub const RETRY: Duration = Duration::from_secs(1);

/// Starts reading `path` at `baud`, expecting lines of `layout`'s channels in the line
/// protocol.
pub fn spawn_serial(path: &str, baud: u32, layout: LineLayout) -> std::io::Result<SourceHandle> {
    let link = Link {
        baud,
        framing: Framing::EIGHT_N_ONE,
        buffered: Buffered::Keep,
        poll: None,
    };
    spawn_serial_as(path, link, layout, DeviceFormat::Csv)
}

/// How a port is opened and read: its baud and framing, what it does with what the device
/// sent before, and whether it is asked for each reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    /// The baud rate.
    pub baud: u32,
    /// Data bits, parity, stop bits.
    pub framing: Framing,
    /// What was sent before each open: kept or dropped.
    pub buffered: Buffered,
    /// How the device is asked for a reading, when it sends only when asked.
    pub poll: Option<Poll>,
}

/// What a port does with the bytes the device sent before it was opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffered {
    /// Read them: every line the device sent is a sample (one device of every channel).
    Keep,
    /// Drop them: a gauge's reading of unknown age must never join a sample of fresh ones.
    Discard,
}

/// A gauge read on demand: asked with `request` every `every`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Poll {
    /// How often a reading is asked for.
    pub every: Duration,
    /// How it is asked.
    pub request: Request,
}

/// How a gauge is asked for a reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// These bytes written to it (the format's [`DeviceFormat::request`]).
    Line(&'static [u8]),
    /// DTR dropped for [`DTR_PULSE`] and raised again (Sylvac's other request).
    DtrPulse,
}

/// [`spawn_serial`] for a device that sends lines of `format`, opened and read as `link`
/// says. The port takes commands ([`SourceHandle::command`], port 0) while it streams.
pub fn spawn_serial_as(
    path: &str,
    link: Link,
    layout: LineLayout,
    format: DeviceFormat,
) -> std::io::Result<SourceHandle> {
    let owned = path.to_string();
    let (control, commands) = PortControl::new(path);
    let handle = SourceHandle::spawn(path, move |outlet| {
        let reader = LineReader::with_format(layout, format);
        let mut owner = Owner {
            path: owned,
            commands,
            lines: Lines::default(),
        };
        read_port(&mut owner, link, reader, &outlet)
    })?;
    Ok(handle.with_controls(vec![control]))
}

/// The levels the operator set a port's modem lines to (None: as the port opened them), set
/// again each time the port is opened.
#[derive(Debug, Clone, Copy, Default)]
struct Lines {
    dtr: Option<bool>,
    rts: Option<bool>,
}

/// What the thread that owns a port keeps besides the port: its path, the commands it is
/// sent and the modem lines as they were set.
struct Owner {
    path: String,
    commands: Receiver<PortCommand>,
    lines: Lines,
}

impl Owner {
    /// Carries out the commands waiting on the open `port`, each reported; false when the
    /// outlet refuses (stop).
    fn serve(&mut self, port: &mut impl serialport::SerialPort, outlet: &Outlet) -> bool {
        pending(&self.commands).into_iter().all(|command| {
            let outcome = self.carry_out(port, &command);
            outlet.send(SourceEvent::Command {
                at: time::OffsetDateTime::now_utc(),
                port: 0,
                command,
                outcome,
            })
        })
    }

    fn carry_out(
        &mut self,
        port: &mut impl serialport::SerialPort,
        command: &PortCommand,
    ) -> Result<(), CommandError> {
        match command {
            PortCommand::Send(bytes) => {
                port.write_all(bytes)
                    .and_then(|()| port.flush())
                    .map_err(|e| CommandError::Write {
                        path: self.path.clone(),
                        message: e.to_string(),
                    })
            }
            PortCommand::Set(line, on) => {
                set_line(port, *line, *on).map_err(|e| CommandError::Modem {
                    path: self.path.clone(),
                    line: *line,
                    on: *on,
                    message: e.to_string(),
                })?;
                match line {
                    ModemLine::Dtr => self.lines.dtr = Some(*on),
                    ModemLine::Rts => self.lines.rts = Some(*on),
                }
                Ok(())
            }
        }
    }

    /// The lines set before, set again on the port just opened (best effort: a port that
    /// took them before takes them again).
    fn restore_lines(&self, port: &mut impl serialport::SerialPort) {
        for (line, on) in [
            (ModemLine::Dtr, self.lines.dtr),
            (ModemLine::Rts, self.lines.rts),
        ] {
            if let Some(on) = on {
                let _ = set_line(port, line, on);
            }
        }
    }

    /// Refuses the commands waiting while the port is not open, each reported; false when
    /// the outlet refuses (stop).
    fn refuse(&self, outlet: &Outlet) -> bool {
        pending(&self.commands).into_iter().all(|command| {
            let outcome = Err(CommandError::NotOpen {
                path: self.path.clone(),
                what: command.describe(),
            });
            outlet.send(SourceEvent::Command {
                at: time::OffsetDateTime::now_utc(),
                port: 0,
                command,
                outcome,
            })
        })
    }

    /// Waits `d` before the port is looked for again, refusing the commands sent meanwhile;
    /// false when a stop came.
    fn wait(&self, d: Duration, outlet: &Outlet) -> bool {
        let until = Instant::now() + d;
        loop {
            if !self.refuse(outlet) {
                return false;
            }
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return true;
            }
            if !outlet.sleep(left.min(Duration::from_millis(50))) {
                return false;
            }
        }
    }
}

fn set_line(
    port: &mut impl serialport::SerialPort,
    line: ModemLine,
    on: bool,
) -> serialport::Result<()> {
    match line {
        ModemLine::Dtr => port.write_data_terminal_ready(on),
        ModemLine::Rts => port.write_request_to_send(on),
    }
}

fn read_port(owner: &mut Owner, link: Link, mut reader: LineReader, outlet: &Outlet) {
    let path = owner.path.clone();
    let path = path.as_str();
    let Link {
        baud,
        framing,
        buffered,
        poll,
    } = link;
    let mut reported_missing = false;
    // A read waits at most this long, so that a poll is sent (and DTR raised) on time.
    let wait = poll.map_or(Duration::from_millis(100), |p| {
        let most = match p.request {
            Request::Line(_) => Duration::from_millis(100),
            Request::DtrPulse => DTR_PULSE / 2,
        };
        (p.every / 2).clamp(Duration::from_millis(1), most)
    });
    while !outlet.stopped() {
        let port = port_builder(path, baud, framing, wait).open_native();
        let mut port = match port {
            Ok(p) => p,
            Err(e) => {
                if !reported_missing {
                    reported_missing = true;
                    let msg = format!("cannot open {path}: {e}; retrying every second");
                    if !outlet.send(SourceEvent::Disconnected(msg)) {
                        return;
                    }
                }
                if !owner.wait(RETRY, outlet) {
                    return;
                }
                continue;
            }
        };
        if buffered == Buffered::Discard {
            use serialport::SerialPort;
            // Best effort: a port that cannot be cleared is read as it is.
            let _ = port.clear(serialport::ClearBuffer::Input);
        }
        owner.restore_lines(&mut port);
        if !outlet.send(SourceEvent::Connected(path.to_string())) {
            return;
        }
        let reason = read_until_error(&mut port, &mut reader, poll, owner, outlet);
        reader.reset();
        drop(port);
        match reason {
            Some(reason) => {
                let msg = format!("{path}: {reason}; retrying every second");
                if !outlet.send(SourceEvent::Disconnected(msg)) || !owner.wait(RETRY, outlet) {
                    return;
                }
                // The next failed open is the same outage: do not report it twice.
                reported_missing = true;
            }
            None => return,
        }
    }
}

/// Reads until the device fails (the reason) or a stop is asked for (None), asking for a
/// reading every `poll.every` when the device is polled, and carrying out the commands
/// `owner` is sent between two reads.
fn read_until_error(
    port: &mut impl serialport::SerialPort,
    reader: &mut LineReader,
    poll: Option<Poll>,
    owner: &mut Owner,
    outlet: &Outlet,
) -> Option<String> {
    let mut buf = [0u8; 4096];
    let mut next_poll = Instant::now();
    // When DTR, dropped to ask for a reading, is to be raised again.
    let mut raise_dtr: Option<Instant> = None;
    while !outlet.stopped() {
        if !owner.serve(port, outlet) {
            return None;
        }
        if raise_dtr.is_some_and(|at| Instant::now() >= at) {
            raise_dtr = None;
            if let Err(e) = port.write_data_terminal_ready(true) {
                return Some(format!("cannot raise DTR ({e})"));
            }
        }
        if let Some(p) = poll
            && Instant::now() >= next_poll
        {
            match p.request {
                Request::Line(bytes) => match port.write_all(bytes).and_then(|()| port.flush()) {
                    Ok(()) => {}
                    Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
                    Err(e) => return Some(format!("cannot send the request ({e})")),
                },
                Request::DtrPulse if raise_dtr.is_none() => {
                    if let Err(e) = port.write_data_terminal_ready(false) {
                        return Some(format!("cannot drop DTR to ask for a reading ({e})"));
                    }
                    raise_dtr = Some(Instant::now() + DTR_PULSE);
                }
                Request::DtrPulse => {}
            }
            // On schedule, or from now when a request was late (never a burst of them).
            next_poll = (next_poll + p.every).max(Instant::now());
        }
        match port.read(&mut buf) {
            Ok(0) => return Some("the device closed the line".into()),
            Ok(n) => {
                if !reader.feed(&buf[..n], outlet) {
                    return None;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::Interrupted | ErrorKind::WouldBlock
                ) => {}
            Err(e) => return Some(format!("disconnected ({e})")),
        }
    }
    None
}
