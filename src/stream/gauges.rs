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
fn board_of(ports: &[GaugePort]) -> PortBoard {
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
struct Assembler<'a> {
    ports: &'a [GaugePort],
    max_skew: Duration,
    latest: Vec<Option<Latest>>,
    links: Vec<Link>,
    board: PortBoard,
    samples: u64,
    /// When each gauge was last heard from (a reading, a bad line, its port opening), and at
    /// what wall time; None while its port is not open.
    heard: Vec<Option<(std::time::Instant, OffsetDateTime)>>,
}

impl<'a> Assembler<'a> {
    fn new(ports: &'a [GaugePort], max_skew: Duration, board: PortBoard) -> Assembler<'a> {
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
    fn watch(&mut self, now: std::time::Instant) {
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
    fn take(&mut self, k: usize, event: SourceEvent, out: &mut Vec<SourceEvent>) {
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream::ports::describe_all;

    fn specs(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn ports_name_every_channel_once_in_the_profiles_order() {
        let p = Profile::builtin("single-3").unwrap();
        let ports = gauge_ports(
            &specs(&[
                "d3=/dev/c",
                "d1=/dev/a,format=sylvac,baud=4800",
                "d2=/dev/b",
            ]),
            &p,
            PortDefaults {
                format: DeviceFormat::Mitutoyo,
                baud: Some(9600),
                ..PortDefaults::default()
            },
        )
        .unwrap();
        let got: Vec<(String, u32, DeviceFormat)> = ports
            .iter()
            .map(|p| (p.label(), p.baud, p.format))
            .collect();
        assert_eq!(
            got,
            [
                ("d1=/dev/a".to_string(), 4800, DeviceFormat::Sylvac),
                ("d2=/dev/b".to_string(), 9600, DeviceFormat::Mitutoyo),
                ("d3=/dev/c".to_string(), 9600, DeviceFormat::Mitutoyo),
            ]
        );
        let err = |v: &[&str]| {
            gauge_ports(&specs(v), &p, PortDefaults::default())
                .unwrap_err()
                .to_string()
        };
        assert!(err(&["d1=/dev/a", "d2=/dev/b"]).starts_with("no port for d3"));
        assert!(err(&["d1=/dev/a", "d1=/dev/b", "d3=/dev/c"]).contains("has a port already"));
        assert!(err(&["d1=/dev/a", "d2=/dev/a", "d3=/dev/c"]).contains("is the port of d1"));
        assert!(err(&["d4=/dev/a"]).contains("d4 is not a reading of the profile single-3"));
        assert!(err(&["/dev/a", "/dev/b"]).contains("give each its channel"));
        assert!(err(&["d1=/dev/a,flow=rts"]).contains("'flow=rts' is not format=F, baud=N, bits="));
        assert!(err(&["d1=/dev/a,baud=7"]).contains("--baud must be"));
    }

    #[test]
    fn each_port_has_its_framing_from_its_own_keys_the_defaults_or_its_format() {
        let p = Profile::builtin("single-3").unwrap();
        let ports = gauge_ports(
            &specs(&[
                "d1=/dev/a,format=sylvac",
                "d2=/dev/b,format=mitutoyo",
                "d3=/dev/c,format=sylvac,baud=9600,bits=8,parity=none,stop=1,poll=100,request=dtr",
            ]),
            &p,
            PortDefaults::default(),
        )
        .unwrap();
        let got: Vec<(u32, String, bool)> = ports
            .iter()
            .map(|p| (p.baud, p.framing.label(), p.by_dtr))
            .collect();
        assert_eq!(
            got,
            [
                (4800, "7E2".to_string(), false),
                (9600, "8N1".to_string(), false),
                (9600, "8N1".to_string(), true),
            ]
        );
        // What reaches the port-opening code: the framing, and DTR as the request.
        let link = ports[2].link();
        assert_eq!(link.framing, ports[2].framing);
        assert_eq!(
            link.poll.map(|p| p.request),
            Some(super::super::serial::Request::DtrPulse)
        );
        assert_eq!(ports[0].link().buffered, Buffered::Discard);
        // The command line's defaults come before the format's, a port's own before both.
        let defaults = PortDefaults {
            format: DeviceFormat::Sylvac,
            data_bits: Some(8),
            parity: Some(Parity::Odd),
            ..PortDefaults::default()
        };
        let ports = gauge_ports(
            &specs(&["d1=/dev/a", "d2=/dev/b,parity=E", "d3=/dev/c,stop=1"]),
            &p,
            defaults,
        )
        .unwrap();
        let labels: Vec<String> = ports.iter().map(|p| p.framing.label()).collect();
        assert_eq!(labels, ["8O2", "8E2", "8O1"]);
        let err = |v: &str| {
            gauge_ports(&specs(&[v, "d2=/b", "d3=/c"]), &p, PortDefaults::default())
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("d1=/a,bits=9"),
            "--port d1=/a,bits=9: bits=9: data bits must be 5, 6, 7 or 8"
        );
        assert!(
            err("d1=/a,parity=mark").ends_with("parity=mark: parity must be none, even or odd")
        );
        assert!(err("d1=/a,stop=1.5").ends_with("stop=1.5: stop bits must be 1 or 2"));
        assert!(err("d1=/a,request=rts").ends_with("request=rts: request must be dtr or line"));
        for no_dtr in [
            "d1=/a,format=sylvac,request=dtr",
            "d1=/a,format=mitutoyo,poll=50,request=dtr",
        ] {
            assert!(
                err(no_dtr).contains("give it with format=sylvac and poll=MS"),
                "{no_dtr}"
            );
        }
    }

    /// Gauge `k`'s reading `value` received at `ms` after the epoch, through the assembler.
    fn read(a: &mut Assembler, k: usize, ms: i64, value: f64) -> Vec<SourceEvent> {
        let mut out = Vec::new();
        let event = SourceEvent::Sample {
            received: OffsetDateTime::UNIX_EPOCH + time::Duration::milliseconds(ms),
            line_no: 1,
            sample: Sample::of_line(None, vec![value]),
            applied_n: None,
        };
        a.take(k, event, &mut out);
        out
    }

    fn values(events: &[SourceEvent]) -> Vec<String> {
        events
            .iter()
            .map(|e| match e {
                SourceEvent::Sample { sample, .. } => format!("{:?}", sample.values),
                SourceEvent::BadLine { error, .. } => error.to_string(),
                SourceEvent::Disconnected(why) => format!("out: {why}"),
                other => format!("{other:?}"),
            })
            .collect()
    }

    fn three_gauges() -> Vec<GaugePort> {
        let p = Profile::builtin("single-3").unwrap();
        gauge_ports(
            &specs(&["d1=a", "d2=b", "d3=c"]),
            &p,
            PortDefaults::default(),
        )
        .unwrap()
    }

    #[test]
    fn readings_far_apart_are_refused_and_near_ones_make_a_sample() {
        let ports = three_gauges();
        let board = PortBoard::default();
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board);
        assert!(read(&mut a, 0, 0, 0.0).is_empty());
        assert!(read(&mut a, 1, 20, 20.0).is_empty());
        let made = read(&mut a, 2, 10, 10.0);
        assert_eq!(values(&made), ["[0.0, 20.0, 10.0]"]);
        let SourceEvent::Sample { sample, .. } = &made[0] else {
            unreachable!()
        };
        let ms: Vec<i128> = sample
            .received_each
            .iter()
            .map(|t| (t.unwrap() - OffsetDateTime::UNIX_EPOCH).whole_milliseconds())
            .collect();
        assert_eq!(ms, [0, 20, 10]);
        // Nothing new since from d2, d3: no second sample of the same readings.
        assert!(read(&mut a, 0, 1000, 1.0).is_empty());
        assert!(read(&mut a, 2, 1100, 3.0).is_empty());
        assert_eq!(
            values(&read(&mut a, 1, 1300, 2.0)),
            [
                "readings 300 ms apart (d1 to d2), more than --max-skew-ms 100: not mixed into one sample"
            ]
        );
        assert_eq!(a.samples, 2);
    }

    #[test]
    fn a_gauge_heard_from_for_longer_than_the_timeout_is_silent_until_it_reads_again() {
        let ports = three_gauges();
        let board = board_of(&ports);
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board.clone());
        assert_eq!(
            silence_after(Duration::from_millis(100)),
            Duration::from_secs(1)
        );
        assert_eq!(
            silence_after(Duration::from_millis(500)),
            Duration::from_secs(5)
        );
        let mut out = Vec::new();
        for k in 0..3 {
            a.take(k, SourceEvent::Connected(format!("g{k}")), &mut out);
        }
        let start = std::time::Instant::now();
        a.watch(start + Duration::from_millis(900));
        assert!(board.states().iter().all(|s| s.link == Link::Opening));
        read(&mut a, 0, 0, 1.0);
        read(&mut a, 2, 0, 3.0);
        // d2 last heard from 2 s ago (its port opening), the others just now.
        let long_ago = std::time::Instant::now().checked_sub(Duration::from_secs(2));
        a.heard[1] = long_ago.map(|t| (t, OffsetDateTime::UNIX_EPOCH));
        a.watch(std::time::Instant::now());
        let states = board.states();
        assert_eq!(states[0].link, Link::Live);
        assert!(
            states[1].describe() == "d2 silent since 00:00:00 UTC",
            "{}",
            describe_all(&states)
        );
        assert!(states[1].link.waited_for(), "samples still wait for it");
        assert!(read(&mut a, 0, 10, 1.1).is_empty(), "nothing mixed");
        assert_eq!(values(&read(&mut a, 1, 20, 2.0)), ["[1.1, 2.0, 3.0]"]);
        assert_eq!(board.states()[1].link, Link::Live);
        // An out gauge is out, not silent.
        a.take(2, SourceEvent::Disconnected("c: gone".into()), &mut out);
        a.watch(std::time::Instant::now() + Duration::from_secs(60));
        assert!(matches!(board.states()[2].link, Link::Out { .. }));
    }

    #[test]
    fn a_gauges_bad_line_says_its_channel_in_a_field_of_its_own_its_bytes_as_sent() {
        let ports = three_gauges();
        let mut a = Assembler::new(&ports, Duration::from_millis(100), PortBoard::default());
        let mut out = Vec::new();
        let bad = SourceEvent::BadLine {
            received: OffsetDateTime::UNIX_EPOCH,
            line_no: 7,
            bytes: b"01B+0000.000".to_vec(),
            error: LineError::Device("Mitutoyo status B".into()),
            channel: None,
        };
        a.take(1, bad, &mut out);
        let [
            SourceEvent::BadLine {
                line_no,
                bytes,
                channel,
                ..
            },
        ] = out.as_slice()
        else {
            panic!("{out:?}")
        };
        assert_eq!((*line_no, bytes.as_slice()), (7, &b"01B+0000.000"[..]));
        assert_eq!(*channel, Some(ChannelKind::Sensing(1)));
    }

    #[test]
    fn an_unplugged_gauge_is_missing_from_the_samples_of_the_others_until_it_reads_again() {
        let ports = three_gauges();
        let board = board_of(&ports);
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board.clone());
        for k in 0..3 {
            read(&mut a, k, 0, k as f64);
        }
        // d1 and d3 read, then d2 goes: the sample waiting for it is made without it.
        assert!(read(&mut a, 0, 100, 1.5).is_empty());
        assert!(read(&mut a, 2, 101, 3.5).is_empty());
        let mut out = Vec::new();
        a.take(1, SourceEvent::Disconnected("b: gone".into()), &mut out);
        assert_eq!(values(&out), ["out: d2: b: gone", "[1.5, NaN, 3.5]"]);
        assert!(describe_all(&board.states()).contains("d2 OUT since"));
        // While it is out every pair of the others is a sample; reconnected, still out.
        assert!(read(&mut a, 0, 120, 1.6).is_empty());
        assert_eq!(values(&read(&mut a, 2, 121, 3.6)), ["[1.6, NaN, 3.6]"]);
        out.clear();
        a.take(1, SourceEvent::Connected("b".into()), &mut out);
        assert!(board.states()[1].describe().ends_with("reconnected"));
        assert!(read(&mut a, 0, 140, 1.7).is_empty());
        let SourceEvent::Sample { sample, .. } = &read(&mut a, 2, 141, 3.7)[0] else {
            panic!()
        };
        assert_eq!(sample.missing(), [1]);
        assert_eq!(sample.received_each[1], None);
        // Its first reading makes it live: the samples wait for it again.
        assert!(read(&mut a, 1, 150, 2.8).is_empty());
        assert_eq!(board.states()[1].link, Link::Live);
        assert!(read(&mut a, 0, 160, 1.8).is_empty());
        assert_eq!(values(&read(&mut a, 2, 161, 3.8)), ["[1.8, 2.8, 3.8]"]);
    }
}
