//! Live sources of samples (serial port, demo) as threads that send [`SourceEvent`]s (a replay
//! is paced by its consumer, `super::replay`) over a bounded channel, and the byte-stream reader
//! they share.

use super::control::{CommandError, PortCommand, PortControl};
use super::formats::DeviceFormat;
use super::ports::{PortBoard, PortState};
use super::protocol::{Frame, LineError, LineFramer, LineLayout, Parsed};
use crate::model::ChannelKind;
use crate::session::Sample;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// Events a source can queue before it waits for the consumer (bounds memory).
pub const CHANNEL_CAPACITY: usize = 1 << 16;

/// What a source reports.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceEvent {
    /// A well-formed line (or a demo reading). `line_no` counts every line since the source
    /// started, good or bad, 1-based.
    Sample {
        /// When the line arrived.
        received: OffsetDateTime,
        /// The line's number since the source started, 1-based.
        line_no: u64,
        /// The sample.
        sample: Sample,
        /// The tensions that produced it, when the source knows them (the demo) \[N\].
        applied_n: Option<Vec<f64>>,
    },
    /// A line that is not a sample; `bytes` holds at most the first
    /// [`super::protocol::KEPT_BYTES`] of an over-long line.
    BadLine {
        /// When the line arrived.
        received: OffsetDateTime,
        /// The line's number since the source started, 1-based.
        line_no: u64,
        /// The line's bytes (at most [`super::protocol::KEPT_BYTES`] of an over-long line).
        bytes: Vec<u8>,
        /// Why it is not a sample.
        error: LineError,
        /// The channel of the gauge that sent it, with a gauge per channel (None: the line of
        /// a port of every channel, or a refusal of several gauges' readings).
        channel: Option<ChannelKind>,
    },
    /// The source is delivering (the port path, `demo`, or the replayed file).
    Connected(String),
    /// The device went away or cannot be opened; a serial source retries every second.
    Disconnected(String),
    /// A command to a port ([`super::control::PortCommand`]) carried out or refused by the
    /// thread that owns the port.
    Command {
        /// When it was carried out (or refused).
        at: OffsetDateTime,
        /// The port's number among the source's ([`SourceHandle::controls`]; 0 for one port).
        port: usize,
        /// What was asked.
        command: PortCommand,
        /// How it went.
        outcome: Result<(), CommandError>,
    },
    /// The source has nothing more (a replay at its end, or after a stop).
    Ended,
}

/// The sending side a source thread holds: the channel and the shared stop flag.
#[derive(Clone)]
pub struct Outlet {
    tx: SyncSender<SourceEvent>,
    stop: Arc<AtomicBool>,
}

impl Outlet {
    /// Queues an event, waiting while the channel is full. False when the consumer is gone or
    /// a stop was asked for: the source should end.
    pub fn send(&self, mut event: SourceEvent) -> bool {
        loop {
            match self.tx.try_send(event) {
                Ok(()) => return true,
                Err(TrySendError::Disconnected(_)) => return false,
                Err(TrySendError::Full(e)) => {
                    if self.stopped() {
                        return false;
                    }
                    event = e;
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
    }

    /// Whether a stop was asked for.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Sleeps `d` in short steps; false when a stop came meanwhile.
    pub fn sleep(&self, d: Duration) -> bool {
        let until = Instant::now() + d;
        while !self.stopped() {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return true;
            }
            std::thread::sleep(left.min(Duration::from_millis(50)));
        }
        false
    }
}

/// A running source: its events, and a way to stop it (also on drop).
pub struct SourceHandle {
    events: Receiver<SourceEvent>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    label: String,
    ports: Option<PortBoard>,
    controls: Vec<PortControl>,
}

impl SourceHandle {
    /// Starts `body` on its own thread; `label` names the source in logs (the port path).
    pub fn spawn(
        label: &str,
        body: impl FnOnce(Outlet) + Send + 'static,
    ) -> std::io::Result<SourceHandle> {
        let (tx, events) = sync_channel(CHANNEL_CAPACITY);
        let stop = Arc::new(AtomicBool::new(false));
        let outlet = Outlet {
            tx,
            stop: stop.clone(),
        };
        let thread = std::thread::Builder::new()
            .name(format!("source {label}"))
            .spawn(move || {
                let done = outlet.clone();
                body(outlet);
                done.send(SourceEvent::Ended);
            })?;
        Ok(SourceHandle {
            events,
            stop,
            thread: Some(thread),
            label: label.to_string(),
            ports: None,
            controls: Vec::new(),
        })
    }

    /// The handle of a source of several ports whose states `board` keeps.
    pub fn with_ports(mut self, board: PortBoard) -> SourceHandle {
        self.ports = Some(board);
        self
    }

    /// The handle whose ports take commands through `controls` (in the source's order).
    pub fn with_controls(mut self, controls: Vec<PortControl>) -> SourceHandle {
        self.controls = controls;
        self
    }

    /// The ports that take commands, in the source's order (none: the demo, a replay).
    pub fn controls(&self) -> &[PortControl] {
        &self.controls
    }

    /// Hands `command` to port `port`'s reader thread; its outcome comes as a
    /// [`SourceEvent::Command`]. An error when there is no such port or its thread ended.
    pub fn command(&self, port: usize, command: PortCommand) -> Result<(), CommandError> {
        self.controls
            .get(port)
            .ok_or(CommandError::NoPort(port))?
            .send(command)
    }

    /// What each port of a gauge per channel is doing now (None: a source of one port).
    pub fn ports(&self) -> Option<Vec<PortState>> {
        self.ports.as_ref().map(PortBoard::states)
    }

    /// The events the source sends, in order.
    pub fn events(&self) -> &Receiver<SourceEvent> {
        &self.events
    }

    /// The source's name in logs (the port path, `demo`).
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Asks the thread to end (it does within about 100 ms) without waiting for it.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Stops the thread and waits for it.
    pub fn join(mut self) {
        self.stop();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for SourceHandle {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Turns the bytes of a device into events: frames lines, parses them, numbers them.
pub struct LineReader {
    framer: LineFramer,
    layout: LineLayout,
    format: DeviceFormat,
    line_no: u64,
}

impl LineReader {
    /// A reader of lines of `layout`'s channels in the line protocol.
    pub fn new(layout: LineLayout) -> LineReader {
        LineReader::with_format(layout, DeviceFormat::Csv)
    }

    /// A reader of lines of `layout`'s channels as a device of `format` sends them.
    pub fn with_format(layout: LineLayout, format: DeviceFormat) -> LineReader {
        LineReader {
            framer: LineFramer::new(),
            layout,
            format,
            line_no: 0,
        }
    }

    /// Feeds bytes just read; sends an event per sample or bad line. False when the outlet
    /// refuses (stop).
    pub fn feed(&mut self, data: &[u8], outlet: &Outlet) -> bool {
        let mut events = Vec::new();
        let received = OffsetDateTime::now_utc();
        let layout = &self.layout;
        let format = self.format;
        let line_no = &mut self.line_no;
        self.framer.feed(data, |frame| {
            *line_no += 1;
            let event = match frame {
                Frame::Line(bytes) => match format.parse_line(&bytes, layout) {
                    Ok(Parsed::Sample(sample)) => Some(SourceEvent::Sample {
                        received,
                        line_no: *line_no,
                        sample,
                        applied_n: None,
                    }),
                    Ok(Parsed::Ignored) => None,
                    Err(error) => Some(SourceEvent::BadLine {
                        received,
                        line_no: *line_no,
                        bytes,
                        error,
                        channel: None,
                    }),
                },
                Frame::TooLong { start, length } => Some(SourceEvent::BadLine {
                    received,
                    line_no: *line_no,
                    bytes: start,
                    error: LineError::TooLong(length),
                    channel: None,
                }),
            };
            events.extend(event);
        });
        events.into_iter().all(|e| outlet.send(e))
    }

    /// The device went away: a partial line is dropped, never half-used or doubled.
    pub fn reset(&mut self) {
        self.framer.reset();
    }
}
