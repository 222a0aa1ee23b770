//! A gauge per channel (docs/streams.md, "A gauge per cable"): `--port d1=PATH --port
//! d2=PATH ...`, each port its own serial source (its own format and baud, reconnecting on its
//! own), and one thread that assembles their readings into samples. A sample is made when
//! every channel has a reading newer than the last sample; one whose readings were received
//! further apart than the largest skew is refused with that reason (a bad line in the errors
//! log), never mixed into one sample.

use super::formats::DeviceFormat;
use super::ports::{Link, PortBoard, PortState};
use super::protocol::{LineError, LineLayout};
use super::serial::{
    Buffered, Framing, Parity, Poll, Request, parse_data_bits, parse_stop_bits, serial_defaults,
    spawn_serial_as,
};
use super::source::{Outlet, SourceEvent, SourceHandle};
use super::source_error::{PortProblem, SourceError};
use crate::model::{ChannelKind, Profile};
use crate::session::Sample;
use std::time::Duration;
use time::OffsetDateTime;

/// The default `--max-skew-ms`.
pub const DEFAULT_MAX_SKEW_MS: f64 = 100.0;

/// How long an open gauge that is not polled may send nothing before it is shown silent:
/// ten times the largest skew (one second at the default 100 ms), at least 1 s.
pub fn silence_after(max_skew: Duration) -> Duration {
    (max_skew * 10).max(Duration::from_secs(1))
}

/// The range of `--max-skew-ms`.
pub const MAX_SKEW_RANGE_MS: (f64, f64) = (0.1, 60_000.0);

/// One gauge: the channel it reads, its port and how it talks.
#[derive(Debug, Clone, PartialEq)]
pub struct GaugePort {
    /// The channel the gauge reads.
    pub channel: ChannelKind,
    /// The port's path.
    pub path: String,
    /// Its baud rate.
    pub baud: u32,
    /// The gauge's line format.
    pub format: DeviceFormat,
    /// How often the gauge is asked for a reading (None: it sends on its own).
    pub poll: Option<Duration>,
    /// Data bits, parity and stop bits.
    pub framing: Framing,
    /// Whether a poll drops DTR (`request=dtr`, a Sylvac's other request) instead of
    /// writing the format's request line.
    pub by_dtr: bool,
}

impl GaugePort {
    /// `d2=/dev/ttyUSB1`, for messages and the log's `source`.
    pub fn label(&self) -> String {
        format!("{}={}", self.channel.name(), self.path)
    }

    /// How its port is opened and read: what the gauge sent before each open is dropped
    /// (its age is unknown), and a polled gauge is asked by its format's line or by DTR.
    pub fn link(&self) -> super::serial::Link {
        let request = match (self.by_dtr, self.format.request()) {
            (true, _) => Some(Request::DtrPulse),
            (false, line) => line.map(Request::Line),
        };
        super::serial::Link {
            baud: self.baud,
            framing: self.framing,
            buffered: Buffered::Discard,
            poll: self
                .poll
                .zip(request)
                .map(|(every, request)| Poll { every, request }),
        }
    }
}

/// How each port talks unless it says otherwise (`--format`, `--baud`, `--poll`,
/// `--data-bits`, `--parity`, `--stop-bits`); what none says is the format's own
/// ([`serial_defaults`]: a Mitutoyo gauge 9600 8N1, a Sylvac 4800 7E2).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PortDefaults {
    /// The line format.
    pub format: DeviceFormat,
    /// The baud rate (None: the format's).
    pub baud: Option<u32>,
    /// How often a gauge is asked for a reading (None: it sends on its own).
    pub poll: Option<Duration>,
    /// Data bits (None: the format's).
    pub data_bits: Option<u8>,
    /// Parity (None: the format's).
    pub parity: Option<Parity>,
    /// Stop bits (None: the format's).
    pub stop_bits: Option<u8>,
}

impl PortDefaults {
    /// The baud rate and framing these settings give, what they leave unsaid their format's
    /// own ([`serial_defaults`]).
    pub fn serial(&self) -> (u32, Framing) {
        let (baud, framing) = serial_defaults(self.format);
        (
            self.baud.unwrap_or(baud),
            Framing {
                data_bits: self.data_bits.unwrap_or(framing.data_bits),
                parity: self.parity.unwrap_or(framing.parity),
                stop_bits: self.stop_bits.unwrap_or(framing.stop_bits),
            },
        )
    }
}

/// The range of `--poll` and `poll=` \[ms\].
pub const POLL_RANGE_MS: (f64, f64) = (1.0, 60_000.0);

/// `--poll MS` or `poll=MS` within [`POLL_RANGE_MS`].
pub fn parse_poll_ms(text: &str) -> Option<Duration> {
    let (lo, hi) = POLL_RANGE_MS;
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|ms| ms.is_finite() && (lo..=hi).contains(ms))
        .map(|ms| Duration::from_secs_f64(ms / 1e3))
}

/// The gauges of `--port CH=PATH[,format=F][,baud=N][,bits=B][,parity=P][,stop=S]
/// [,poll=MS][,request=dtr]` (one per channel of `profile`, each channel once), `defaults` for
/// a port that does not give its own.
pub fn gauge_ports(
    specs: &[String],
    profile: &Profile,
    defaults: PortDefaults,
) -> Result<Vec<GaugePort>, SourceError> {
    let kinds = profile.channels();
    let names: Vec<String> = kinds.iter().map(|k| k.name()).collect();
    let mut ports: Vec<GaugePort> = Vec::new();
    for spec in specs {
        let refuse = |problem| SourceError::Port {
            spec: spec.clone(),
            problem,
        };
        let (channel, rest) = spec
            .split_once('=')
            .ok_or_else(|| refuse(PortProblem::NoChannel))?;
        let channel = channel.trim().to_ascii_lowercase();
        let Some(k) = names.iter().position(|n| *n == channel) else {
            return Err(refuse(PortProblem::UnknownChannel {
                channel,
                profile: profile.name.clone(),
                names: names.join(", "),
            }));
        };
        let mut parts = rest.split(',');
        let path = parts.next().unwrap_or("").trim().to_string();
        if path.is_empty() {
            return Err(refuse(PortProblem::NoPath(channel)));
        }
        // The command line's settings, each overridden by the port's own.
        let mut own = defaults;
        let mut by_dtr = false;
        for option in parts {
            let bad = |key: &'static str, text: &str| {
                refuse(PortProblem::Setting {
                    key,
                    text: text.to_string(),
                })
            };
            match option.trim().split_once('=') {
                Some(("format", f)) => {
                    own.format = DeviceFormat::parse(f)
                        .map_err(|e| refuse(PortProblem::Format(Box::new(e))))?
                }
                Some(("baud", b)) => {
                    let given = b
                        .trim()
                        .parse()
                        .map_err(|_| refuse(PortProblem::BaudNotANumber(b.to_string())))?;
                    super::serial::check_baud(given)
                        .map_err(|e| refuse(PortProblem::Baud(Box::new(e))))?;
                    own.baud = Some(given);
                }
                Some(("bits", b)) => {
                    own.data_bits = Some(parse_data_bits(b).ok_or_else(|| bad("bits", b))?);
                }
                Some(("parity", p)) => {
                    own.parity = Some(Parity::parse(p).ok_or_else(|| bad("parity", p))?)
                }
                Some(("stop", b)) => {
                    own.stop_bits = Some(parse_stop_bits(b).ok_or_else(|| bad("stop", b))?);
                }
                Some(("request", r)) => match r.trim().to_ascii_lowercase().as_str() {
                    "dtr" => by_dtr = true,
                    "line" => by_dtr = false,
                    _ => return Err(bad("request", r)),
                },
                Some(("poll", ms)) => {
                    own.poll = Some(
                        parse_poll_ms(ms)
                            .ok_or_else(|| refuse(PortProblem::Poll(ms.to_string())))?,
                    );
                }
                _ => return Err(refuse(PortProblem::Option(option.to_string()))),
            }
        }
        if own.poll.is_some() && own.format.request().is_none() {
            return Err(refuse(PortProblem::NotPolled(own.format.name())));
        }
        if by_dtr && (own.format != DeviceFormat::Sylvac || own.poll.is_none()) {
            return Err(refuse(PortProblem::DtrRequest));
        }
        let (baud, framing) = own.serial();
        let port = GaugePort {
            channel: kinds[k],
            path,
            baud,
            format: own.format,
            poll: own.poll,
            framing,
            by_dtr,
        };
        if let Some(other) = ports.iter().find(|p| p.channel == port.channel) {
            return Err(refuse(PortProblem::ChannelTwice {
                channel,
                path: other.path.clone(),
            }));
        }
        if let Some(other) = ports.iter().find(|p| p.path == port.path) {
            return Err(refuse(PortProblem::PathTwice {
                path: port.path.clone(),
                channel: other.channel.name(),
            }));
        }
        ports.push(port);
    }
    let missing: Vec<&str> = names
        .iter()
        .filter(|n| !ports.iter().any(|p| p.channel.name() == **n))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        return Err(SourceError::MissingPorts {
            missing: missing.join(", "),
            profile: profile.name.clone(),
            names: names.join(", "),
        });
    }
    // In the profile's channel order, so that a sample's values are.
    ports.sort_by_key(|p| kinds.iter().position(|k| *k == p.channel));
    Ok(ports)
}

/// Starts every gauge of `ports` (in the profile's channel order) and the thread that makes
/// their readings samples, refusing one spread over more than `max_skew`. The handle's
/// [`SourceHandle::ports`] says what each port is doing.
pub fn spawn_gauges(ports: Vec<GaugePort>, max_skew: Duration) -> std::io::Result<SourceHandle> {
    let label = ports
        .iter()
        .map(GaugePort::label)
        .collect::<Vec<_>>()
        .join(" ");
    let mut sources = Vec::with_capacity(ports.len());
    for p in &ports {
        sources.push(spawn_serial_as(
            &p.path,
            p.link(),
            LineLayout::of(&[p.channel]),
            p.format,
        )?);
    }
    // Each gauge's port takes commands through its own reader; the handle lists them in the
    // profile's channel order, as the ports are.
    let controls = sources
        .iter()
        .flat_map(|s| s.controls().iter().cloned())
        .collect();
    let board = board_of(&ports);
    let shown = board.clone();
    let handle = SourceHandle::spawn(&label, move |outlet| {
        let mut gauges = Assembler::new(&ports, max_skew, board);
        gauges.run(&sources, &outlet);
        for s in sources {
            s.join();
        }
    })?;
    Ok(handle.with_ports(shown).with_controls(controls))
}

/// The states of `ports`, every one opening.
pub fn board_of(ports: &[GaugePort]) -> PortBoard {
    PortBoard::new(
        ports
            .iter()
            .map(|p| PortState {
                channel: p.channel.name(),
                path: p.path.clone(),
                link: Link::Opening,
            })
            .collect(),
    )
}

/// The latest reading of each gauge and whether the last sample used it.
struct Latest {
    value: f64,
    received: OffsetDateTime,
    fresh: bool,
}

/// The readings of every gauge on their way to samples: a sample is made when every gauge
/// that is not out has a fresh reading; the readings of an out gauge are missing from it (the
/// row is logged, not estimated), so an unplugged gauge never costs the others a row.
pub struct Assembler<'a> {
    ports: &'a [GaugePort],
    max_skew: Duration,
    latest: Vec<Option<Latest>>,
    links: Vec<Link>,
    board: PortBoard,
    /// Samples made so far.
    pub samples: u64,
    /// When each gauge was last heard from (a reading, a bad line, its port opening), and at
    /// what wall time; None while its port is not open.
    pub heard: Vec<Option<(std::time::Instant, OffsetDateTime)>>,
}

impl<'a> Assembler<'a> {
    /// An assembler of `ports`' readings, mixing readings at most `max_skew` apart into a
    /// sample, and telling `board` what each port is doing.
    pub fn new(ports: &'a [GaugePort], max_skew: Duration, board: PortBoard) -> Assembler<'a> {
        Assembler {
            ports,
            max_skew,
            latest: ports.iter().map(|_| None).collect(),
            links: vec![Link::Opening; ports.len()],
            board,
            samples: 0,
            heard: vec![None; ports.len()],
        }
    }

    /// Shows silent each open gauge that is not polled and has sent nothing for longer than
    /// [`silence_after`] by `now` (a polled one is reported by its requests going unanswered).
    pub fn watch(&mut self, now: std::time::Instant) {
        let after = silence_after(self.max_skew);
        for k in 0..self.ports.len() {
            let Some((at, wall)) = self.heard[k] else {
                continue;
            };
            let quiet = self.ports[k].poll.is_none() && now.saturating_duration_since(at) > after;
            if quiet && matches!(self.links[k], Link::Live | Link::Opening) {
                self.set_link(k, Link::Silent { since: wall });
            }
        }
    }

    fn hear(&mut self, k: usize) {
        self.heard[k] = Some((std::time::Instant::now(), OffsetDateTime::now_utc()));
        if matches!(self.links[k], Link::Silent { .. }) {
            self.set_link(k, Link::Live);
        }
    }

    fn set_link(&mut self, k: usize, link: Link) {
        if self.links[k] != link {
            self.board.set(k, link.clone());
            self.links[k] = link;
        }
    }

    fn run(&mut self, sources: &[SourceHandle], outlet: &Outlet) {
        let mut ended = vec![false; sources.len()];
        let mut out = Vec::new();
        while !outlet.stopped() && !ended.iter().all(|e| *e) {
            let mut idle = true;
            for (k, source) in sources.iter().enumerate() {
                while let Ok(event) = source.events().try_recv() {
                    idle = false;
                    if matches!(event, SourceEvent::Ended) {
                        ended[k] = true;
                    }
                    self.take(k, event, &mut out);
                    if !out.drain(..).all(|e| outlet.send(e)) {
                        return;
                    }
                }
            }
            self.watch(std::time::Instant::now());
            if idle && !outlet.sleep(Duration::from_millis(1)) {
                return;
            }
        }
    }

    /// Takes one event of gauge `k`; what goes on to the consumer into `out`.
    pub fn take(&mut self, k: usize, event: SourceEvent, out: &mut Vec<SourceEvent>) {
        let name = self.ports[k].channel.name();
        let forward = match event {
            SourceEvent::Sample {
                received, sample, ..
            } => {
                let Some(&value) = sample.values.first() else {
                    return;
                };
                self.hear(k);
                self.latest[k] = Some(Latest {
                    value,
                    received,
                    fresh: true,
                });
                self.set_link(k, Link::Live);
                self.sample()
            }
            SourceEvent::BadLine {
                received,
                line_no,
                bytes,
                error,
                ..
            } => {
                self.hear(k);
                Some(SourceEvent::BadLine {
                    received,
                    line_no,
                    bytes,
                    error,
                    channel: Some(self.ports[k].channel),
                })
            }
            SourceEvent::Connected(what) => {
                self.hear(k);
                if let Link::Out { since, .. } = self.links[k] {
                    self.set_link(
                        k,
                        Link::Out {
                            since,
                            reconnected: true,
                        },
                    );
                }
                Some(SourceEvent::Connected(format!("{name} {what}")))
            }
            SourceEvent::Disconnected(why) => {
                // A reading from before the outage never joins one from after it.
                self.latest[k] = None;
                self.heard[k] = None;
                if self.links[k].waited_for() {
                    self.set_link(
                        k,
                        Link::Out {
                            since: OffsetDateTime::now_utc(),
                            reconnected: false,
                        },
                    );
                }
                // The outage is reported first; then, as the others may have been waiting
                // for it, the sample of their readings without it.
                out.push(SourceEvent::Disconnected(format!("{name}: {why}")));
                self.sample()
            }
            SourceEvent::Command {
                at,
                command,
                outcome,
                ..
            } => Some(SourceEvent::Command {
                at,
                port: k,
                command,
                outcome,
            }),
            SourceEvent::Ended => None,
        };
        out.extend(forward);
    }

    /// The sample of the latest readings once every gauge not out has a fresh one (an out
    /// gauge's reading NaN, its reception time None): accepted when they were received
    /// within `max_skew`, else a bad line that says how far apart.
    fn sample(&mut self) -> Option<SourceEvent> {
        let present: Vec<usize> = (0..self.ports.len())
            .filter(|&k| self.links[k].waited_for())
            .collect();
        let fresh = |k: &usize| self.latest[*k].as_ref().is_some_and(|l| l.fresh);
        if present.is_empty() || !present.iter().all(fresh) {
            return None;
        }
        let received_at = |k: usize| self.latest[k].as_ref().map(|l| l.received);
        let first = *present.iter().min_by_key(|&&k| received_at(k))?;
        let last = *present.iter().max_by_key(|&&k| received_at(k))?;
        let (t_first, received) = (received_at(first)?, received_at(last)?);
        let mut values = vec![f64::NAN; self.ports.len()];
        let mut received_each = vec![None; self.ports.len()];
        for &k in &present {
            if let Some(l) = self.latest[k].as_mut() {
                values[k] = l.value;
                received_each[k] = Some(l.received);
                l.fresh = false;
            }
        }
        self.samples += 1;
        let spread_ms = (received - t_first).as_seconds_f64() * 1e3;
        let max_ms = self.max_skew.as_secs_f64() * 1e3;
        if spread_ms > max_ms {
            let text = self
                .ports
                .iter()
                .zip(&values)
                .map(|(p, v)| match v.is_finite() {
                    true => format!("{}={v}", p.channel.name()),
                    false => format!("{}=(out)", p.channel.name()),
                })
                .collect::<Vec<_>>()
                .join(" ");
            return Some(SourceEvent::BadLine {
                received,
                line_no: self.samples,
                bytes: text.into_bytes(),
                error: LineError::Skew {
                    spread_ms,
                    max_ms,
                    first: self.ports[first].channel.name(),
                    last: self.ports[last].channel.name(),
                },
                channel: None,
            });
        }
        Some(SourceEvent::Sample {
            received,
            line_no: self.samples,
            sample: Sample {
                device_time: None,
                values,
                received_each,
            },
            applied_n: None,
        })
    }
}
