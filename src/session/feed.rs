//! The live feed out (`--emit udp://HOST:PORT` or `--emit -`): one JSON object per row, on one
//! line, for a controller or a script that follows the bench (docs/streams.md, "A live feed
//! out"). An estimated row carries the keys of `estimate --json`; every row its number, times,
//! status and reason, and the filter's tensions when the filter is on. Sending never holds up
//! the estimate or the log: the objects go through a bounded queue to a thread of their own,
//! and one that finds the queue full, or the receiver gone, is dropped and counted.

use super::report::EstimateReport;
use super::row::{LogRow, timestamp_rfc3339};
use crate::estimate::{Estimate, Estimator};
use serde::Serialize;
use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::time::{Duration, Instant};

/// Objects waiting to be sent, at most: about 4 s of a 1 kHz stream.
const QUEUE: usize = 4096;

/// How long the end of a run waits for the queue to drain into a receiver that reads.
const DRAIN: Duration = Duration::from_secs(2);

/// Hands one object to the receiver; false when it did not take it.
type Sink = Box<dyn FnMut(&[u8]) -> bool + Send>;

/// Where the feed goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FeedTarget {
    /// UDP datagrams, one object each, to this address.
    Udp(SocketAddr),
    /// JSON lines on standard output.
    Stdout,
}

impl FeedTarget {
    /// `udp://HOST:PORT` or `-`, refused in one line naming what is wrong.
    pub fn parse(text: &str) -> Result<FeedTarget, FeedError> {
        let text = text.trim();
        if text == "-" {
            return Ok(FeedTarget::Stdout);
        }
        let refuse = |problem| FeedError::Target {
            target: text.to_string(),
            problem,
        };
        let Some(address) = text.strip_prefix("udp://") else {
            return Err(refuse(TargetProblem::NotUdp));
        };
        let mut found = address
            .to_socket_addrs()
            .map_err(|e| refuse(TargetProblem::Resolve(e.to_string())))?;
        match found.next() {
            Some(a) if a.port() != 0 => Ok(FeedTarget::Udp(a)),
            Some(_) => Err(refuse(TargetProblem::PortZero)),
            None => Err(refuse(TargetProblem::NoAddress)),
        }
    }

    /// `udp://127.0.0.1:9870` or `stdout`, for messages.
    pub fn label(&self) -> String {
        match self {
            FeedTarget::Udp(a) => format!("udp://{a}"),
            FeedTarget::Stdout => "stdout".into(),
        }
    }
}

/// Why the live feed cannot start.
#[derive(Debug, thiserror::Error)]
pub enum FeedError {
    /// `--emit` names no target the feed can send to.
    #[error("--emit {target}: {problem}")]
    Target {
        /// The option's value as given.
        target: String,
        /// What is wrong with it.
        problem: TargetProblem,
    },
    /// The socket or the sending thread could not be made.
    #[error("--emit {target}: {source}")]
    Open {
        /// The target, as [`FeedTarget::label`] gives it.
        target: String,
        /// Why.
        source: std::io::Error,
    },
}

/// What is wrong with an `--emit` target.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetProblem {
    /// Neither `udp://HOST:PORT` nor `-`.
    #[error("give udp://HOST:PORT (for example udp://127.0.0.1:9870) or - (JSON lines on stdout)")]
    NotUdp,
    /// The host does not resolve; the resolver's message.
    #[error("{0}")]
    Resolve(String),
    /// Port 0.
    #[error("the port must not be 0")]
    PortZero,
    /// The host resolves to no address.
    #[error("the host has no address")]
    NoAddress,
}

/// How the feed went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FeedCounts {
    /// Objects handed to the receiver (a UDP datagram sent, a line written).
    pub sent: u64,
    /// Objects lost: the queue was full (the receiver slower than the stream) or the receiver
    /// refused them.
    pub dropped: u64,
}

#[derive(Debug, Default)]
struct Counters {
    sent: AtomicU64,
    dropped: AtomicU64,
    /// The sending thread has taken every object it will.
    done: AtomicBool,
}

/// The feed of one run.
pub struct Feed {
    queue: Option<SyncSender<Vec<u8>>>,
    counters: Arc<Counters>,
    /// A buffer of the object being made, reused.
    line: Vec<u8>,
    /// Rows given to [`Feed::send`].
    offered: u64,
}

/// One row of the feed.
#[derive(Serialize)]
struct FeedObject<'a> {
    /// The row's number in the run, from 1.
    row: u64,
    timestamp: String,
    elapsed_s: f64,
    device_t_s: Option<f64>,
    /// The row's status and reason when it has no estimate (an estimate gives its own).
    #[serde(skip_serializing_if = "Option::is_none")]
    status: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<&'a str>,
    /// The readings as received, when the row has no estimate.
    #[serde(skip_serializing_if = "Option::is_none")]
    readings: Option<&'a [f64]>,
    #[serde(flatten)]
    estimate: Option<EstimateReport>,
    /// The filter's tensions, when the filter is on.
    #[serde(skip_serializing_if = "Option::is_none")]
    filtered: Option<FilteredObject<'a>>,
}

#[derive(Serialize)]
struct FilteredObject<'a> {
    tensions_n: &'a [f64],
    tensions_sd_n: &'a [Option<f64>],
    /// The cables whose filter started again at this row, 1-based.
    restarted: Vec<usize>,
}

impl Feed {
    /// Opens the feed to `target` (a UDP socket of its own; stdout as it is).
    pub fn open(target: &FeedTarget) -> Result<Feed, FeedError> {
        let fail = |source| FeedError::Open {
            target: target.label(),
            source,
        };
        let (tx, rx) = sync_channel::<Vec<u8>>(QUEUE);
        let counters = Arc::new(Counters::default());
        let sink: Sink = match target {
            FeedTarget::Udp(to) => {
                let local: SocketAddr = if to.is_ipv4() {
                    ([0, 0, 0, 0], 0).into()
                } else {
                    (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
                };
                let socket = UdpSocket::bind(local).map_err(fail)?;
                let to = *to;
                // A datagram the socket cannot take at once is lost, never waited for.
                socket.set_nonblocking(true).map_err(fail)?;
                Box::new(move |bytes: &[u8]| socket.send_to(bytes, to).is_ok())
            }
            FeedTarget::Stdout => {
                let mut out = std::io::stdout();
                let mut open = true;
                Box::new(move |bytes: &[u8]| {
                    open = open && out.write_all(bytes).and_then(|()| out.flush()).is_ok();
                    open
                })
            }
        };
        let c = Arc::clone(&counters);
        std::thread::Builder::new()
            .name("feed".into())
            .spawn(move || send_all(rx, sink, &c))
            .map_err(fail)?;
        Ok(Feed {
            queue: Some(tx),
            counters,
            line: Vec::new(),
            offered: 0,
        })
    }

    /// Where the feed goes.
    /// Queues the next row (numbered from 1 in the order given; its estimate by `estimator`,
    /// when it has one); a full queue drops it, counted.
    pub fn send(&mut self, row: &LogRow, estimate: Option<(&Estimator, &Estimate)>) {
        let Some(queue) = &self.queue else {
            return;
        };
        self.offered += 1;
        let m = &row.meta;
        let report = estimate.map(|(est, e)| EstimateReport::new(est, e));
        let object = FeedObject {
            row: self.offered,
            timestamp: timestamp_rfc3339(m.timestamp),
            elapsed_s: m.elapsed_s,
            device_t_s: m.device_t_s,
            status: report.is_none().then_some(row.status.as_str()),
            reason: report.is_none().then_some(row.reason.as_str()),
            readings: report.is_none().then_some(m.measured_mm.as_slice()),
            estimate: report,
            filtered: row.filtered.as_ref().map(|f| FilteredObject {
                tensions_n: &f.tensions_n,
                tensions_sd_n: &f.sd_n,
                restarted: f.restarted.iter().map(|j| j + 1).collect(),
            }),
        };
        self.line.clear();
        if serde_json::to_writer(&mut self.line, &object).is_err() {
            self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        self.line.push(b'\n');
        match queue.try_send(self.line.clone()) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// What was sent and dropped so far.
    pub fn counts(&self) -> FeedCounts {
        FeedCounts {
            sent: self.counters.sent.load(Ordering::Relaxed),
            dropped: self.counters.dropped.load(Ordering::Relaxed),
        }
    }

    /// Ends the feed: what is queued goes out while the receiver takes it, for at most
    /// 2 s (a receiver that stopped reading is not waited for); what is left counts
    /// as dropped.
    pub fn finish(mut self) -> FeedCounts {
        self.queue = None;
        let until = Instant::now() + DRAIN;
        while !self.counters.done.load(Ordering::Acquire) && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(5));
        }
        // Whatever was not handed over by now is lost.
        let sent = self.counters.sent.load(Ordering::Acquire);
        FeedCounts {
            sent,
            dropped: self.offered.saturating_sub(sent),
        }
    }
}

/// The sending thread: every queued object to `sink` until the queue closes.
fn send_all(rx: Receiver<Vec<u8>>, mut sink: Sink, c: &Counters) {
    for bytes in rx {
        if sink(&bytes) {
            c.sent.fetch_add(1, Ordering::Relaxed);
        } else {
            c.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
    c.done.store(true, Ordering::Release);
}
