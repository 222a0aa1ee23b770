//! The serial-port source: a reader thread per port that frames lines, reports a disconnect
//! and reopens the port every second until the device is back.

use super::formats::DeviceFormat;
use super::protocol::LineLayout;
use super::source::{LineReader, Outlet, SourceEvent, SourceHandle};
use super::source_error::SourceError;
use std::io::{ErrorKind, Read};
use std::time::Duration;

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
    spawn_serial_as(path, baud, layout, DeviceFormat::Csv, Buffered::Keep)
}

/// What a port does with the bytes the device sent before it was opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffered {
    /// Read them: every line the device sent is a sample (one device of every channel).
    Keep,
    /// Drop them: a gauge's reading of unknown age must never join a sample of fresh ones.
    Discard,
}

/// [`spawn_serial`] for a device that sends lines of `format`, with what was `buffered`
/// before each open kept or dropped.
pub fn spawn_serial_as(
    path: &str,
    baud: u32,
    layout: LineLayout,
    format: DeviceFormat,
    buffered: Buffered,
) -> std::io::Result<SourceHandle> {
    let owned = path.to_string();
    SourceHandle::spawn(path, move |outlet| {
        let reader = LineReader::with_format(layout, format);
        read_port(&owned, baud, reader, buffered, &outlet)
    })
}

fn read_port(path: &str, baud: u32, mut reader: LineReader, buffered: Buffered, outlet: &Outlet) {
    let mut reported_missing = false;
    while !outlet.stopped() {
        let port = serialport::new(path, baud)
            .timeout(Duration::from_millis(100))
            .open_native();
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
        let reason = read_until_error(&mut port, &mut reader, outlet);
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

/// Reads until the device fails (the reason) or a stop is asked for (None).
fn read_until_error(
    port: &mut impl Read,
    reader: &mut LineReader,
    outlet: &Outlet,
) -> Option<String> {
    let mut buf = [0u8; 4096];
    while !outlet.stopped() {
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
