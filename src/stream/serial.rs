//! The serial-port source: a reader thread per port that frames lines, reports a disconnect
//! and reopens the port every second until the device is back.

use super::formats::DeviceFormat;
use super::protocol::LineLayout;
use super::source::{LineReader, Outlet, SourceEvent, SourceHandle};
use super::source_error::SourceError;
use std::io::{ErrorKind, Read, Write};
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

/// How often a missing device is looked for again.
pub const RETRY: Duration = Duration::from_secs(1);

/// Starts reading `path` at `baud`, expecting lines of `layout`'s channels in the line
/// protocol.
pub fn spawn_serial(path: &str, baud: u32, layout: LineLayout) -> std::io::Result<SourceHandle> {
    spawn_serial_as(path, baud, layout, DeviceFormat::Csv, Buffered::Keep, None)
}

/// What a port does with the bytes the device sent before it was opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffered {
    /// Read them: every line the device sent is a sample (one device of every channel).
    Keep,
    /// Drop them: a gauge's reading of unknown age must never join a sample of fresh ones.
    Discard,
}

/// A gauge read on demand: `request` written to it every `every`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Poll {
    /// How often a reading is asked for.
    pub every: Duration,
    /// The bytes that ask (the format's [`DeviceFormat::request`]).
    pub request: &'static [u8],
}

/// [`spawn_serial`] for a device that sends lines of `format`, with what was `buffered`
/// before each open kept or dropped, and asked for each reading when it is `poll`ed.
pub fn spawn_serial_as(
    path: &str,
    baud: u32,
    layout: LineLayout,
    format: DeviceFormat,
    buffered: Buffered,
    poll: Option<Poll>,
) -> std::io::Result<SourceHandle> {
    let owned = path.to_string();
    SourceHandle::spawn(path, move |outlet| {
        let reader = LineReader::with_format(layout, format);
        read_port(&owned, baud, reader, buffered, poll, &outlet)
    })
}

fn read_port(
    path: &str,
    baud: u32,
    mut reader: LineReader,
    buffered: Buffered,
    poll: Option<Poll>,
    outlet: &Outlet,
) {
    let mut reported_missing = false;
    // A read waits at most this long, so that a poll is sent on time.
    let wait = poll.map_or(Duration::from_millis(100), |p| {
        (p.every / 2).clamp(Duration::from_millis(1), Duration::from_millis(100))
    });
    while !outlet.stopped() {
        let port = serialport::new(path, baud).timeout(wait).open_native();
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
                if !outlet.sleep(RETRY) {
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
        if !outlet.send(SourceEvent::Connected(path.to_string())) {
            return;
        }
        let reason = read_until_error(&mut port, &mut reader, poll, outlet);
        reader.reset();
        drop(port);
        match reason {
            Some(reason) => {
                let msg = format!("{path}: {reason}; retrying every second");
                if !outlet.send(SourceEvent::Disconnected(msg)) || !outlet.sleep(RETRY) {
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
/// reading every `poll.every` when the device is polled.
fn read_until_error(
    port: &mut (impl Read + Write),
    reader: &mut LineReader,
    poll: Option<Poll>,
    outlet: &Outlet,
) -> Option<String> {
    let mut buf = [0u8; 4096];
    let mut next_poll = Instant::now();
    while !outlet.stopped() {
        if let Some(p) = poll
            && Instant::now() >= next_poll
        {
            match port.write_all(p.request).and_then(|()| port.flush()) {
                Ok(()) => {}
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
                Err(e) => return Some(format!("cannot send the request ({e})")),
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
