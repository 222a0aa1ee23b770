//! A gauge per channel (docs/streams.md, "A gauge per cable"): `--port d1=PATH --port
//! d2=PATH ...`, each port its own serial source (its own format and baud, reconnecting on its
//! own), and one thread that assembles their readings into samples. A sample is made when
//! every channel has a reading newer than the last sample; one whose readings were received
//! further apart than the largest skew is refused with that reason (a bad line in the errors
//! log), never mixed into one sample.

use super::formats::DeviceFormat;
use super::protocol::{LineError, LineLayout};
use super::serial::{Buffered, DEFAULT_BAUD, Poll, spawn_serial_as};
use super::source::{Outlet, SourceEvent, SourceHandle};
use super::source_error::{PortProblem, SourceError};
use crate::model::{ChannelKind, Profile};
use crate::session::Sample;
use std::time::Duration;
use time::OffsetDateTime;

/// The default `--max-skew-ms`.
pub const DEFAULT_MAX_SKEW_MS: f64 = 100.0;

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
}

impl GaugePort {
    /// `d2=/dev/ttyUSB1`, for messages and the log's `source`.
    pub fn label(&self) -> String {
        format!("{}={}", self.channel.name(), self.path)
    }
}

/// How each port talks unless it says otherwise (`--format`, `--baud`, `--poll`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PortDefaults {
    /// The line format.
    pub format: DeviceFormat,
    /// The baud rate (None: [`DEFAULT_BAUD`]).
    pub baud: Option<u32>,
    /// How often a gauge is asked for a reading (None: it sends on its own).
    pub poll: Option<Duration>,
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

/// The gauges of `--port CH=PATH[,format=F][,baud=N][,poll=MS]` (one per channel of
/// `profile`, each channel once), `defaults` for a port that does not give its own.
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
        let mut port = GaugePort {
            channel: kinds[k],
            path,
            baud: defaults.baud.unwrap_or(DEFAULT_BAUD),
            format: defaults.format,
            poll: defaults.poll,
        };
        for option in parts {
            match option.trim().split_once('=') {
                Some(("format", f)) => {
                    port.format = DeviceFormat::parse(f)
                        .map_err(|e| refuse(PortProblem::Format(Box::new(e))))?
                }
                Some(("baud", b)) => {
                    port.baud = b
                        .trim()
                        .parse()
                        .map_err(|_| refuse(PortProblem::BaudNotANumber(b.to_string())))?;
                    super::serial::check_baud(port.baud)
                        .map_err(|e| refuse(PortProblem::Baud(Box::new(e))))?;
                }
                Some(("poll", ms)) => {
                    port.poll = Some(
                        parse_poll_ms(ms)
                            .ok_or_else(|| refuse(PortProblem::Poll(ms.to_string())))?,
                    );
                }
                _ => return Err(refuse(PortProblem::Option(option.to_string()))),
            }
        }
        if port.poll.is_some() && port.format.request().is_none() {
            return Err(refuse(PortProblem::NotPolled(port.format.name())));
        }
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
/// their readings samples, refusing one spread over more than `max_skew`.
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
            p.baud,
            LineLayout::of(&[p.channel]),
            p.format,
            Buffered::Discard,
            p.poll
                .zip(p.format.request())
                .map(|(every, request)| Poll { every, request }),
        )?);
    }
    SourceHandle::spawn(&label, move |outlet| {
        assemble(&ports, &sources, max_skew, &outlet);
        for s in sources {
            s.join();
        }
    })
}

/// The latest reading of each gauge and whether the last sample used it.
struct Latest {
    value: f64,
    received: OffsetDateTime,
    fresh: bool,
}

fn assemble(ports: &[GaugePort], sources: &[SourceHandle], max_skew: Duration, outlet: &Outlet) {
    let mut latest: Vec<Option<Latest>> = ports.iter().map(|_| None).collect();
    let mut ended = vec![false; ports.len()];
    let mut samples = 0u64;
    while !outlet.stopped() && !ended.iter().all(|e| *e) {
        let mut idle = true;
        for (k, source) in sources.iter().enumerate() {
            while let Ok(event) = source.events().try_recv() {
                idle = false;
                let name = ports[k].channel.name();
                let forward = match event {
                    SourceEvent::Sample {
                        received, sample, ..
                    } => {
                        if let Some(&value) = sample.values.first() {
                            latest[k] = Some(Latest {
                                value,
                                received,
                                fresh: true,
                            });
                        }
                        sample_of(ports, &mut latest, max_skew, &mut samples)
                    }
                    SourceEvent::BadLine {
                        received,
                        line_no,
                        bytes,
                        error,
                    } => {
                        let mut tagged = format!("[{name} line {line_no}] ").into_bytes();
                        tagged.extend_from_slice(&bytes);
                        Some(SourceEvent::BadLine {
                            received,
                            line_no,
                            bytes: tagged,
                            error,
                        })
                    }
                    SourceEvent::Connected(what) => {
                        Some(SourceEvent::Connected(format!("{name} {what}")))
                    }
                    SourceEvent::Disconnected(why) => {
                        // A reading from before the outage never joins one from after it.
                        latest[k] = None;
                        Some(SourceEvent::Disconnected(format!("{name}: {why}")))
                    }
                    SourceEvent::Ended => {
                        ended[k] = true;
                        None
                    }
                };
                if let Some(e) = forward
                    && !outlet.send(e)
                {
                    return;
                }
            }
        }
        if idle && !outlet.sleep(Duration::from_millis(1)) {
            return;
        }
    }
}

/// The sample of the latest readings once every gauge has a fresh one: accepted when they
/// were received within `max_skew`, else a bad line that says how far apart.
fn sample_of(
    ports: &[GaugePort],
    latest: &mut [Option<Latest>],
    max_skew: Duration,
    samples: &mut u64,
) -> Option<SourceEvent> {
    if !latest.iter().all(|l| l.as_ref().is_some_and(|l| l.fresh)) {
        return None;
    }
    let readings: Vec<&Latest> = latest.iter().flatten().collect();
    let (first, last) = readings
        .iter()
        .enumerate()
        .fold((0, 0), |(lo, hi), (k, l)| {
            (
                if l.received < readings[lo].received {
                    k
                } else {
                    lo
                },
                if l.received > readings[hi].received {
                    k
                } else {
                    hi
                },
            )
        });
    let spread = readings[last].received - readings[first].received;
    let values: Vec<f64> = readings.iter().map(|l| l.value).collect();
    let received = readings[last].received;
    for l in latest.iter_mut().flatten() {
        l.fresh = false;
    }
    *samples += 1;
    let spread_ms = spread.as_seconds_f64() * 1e3;
    if spread_ms > max_skew.as_secs_f64() * 1e3 {
        let text = ports
            .iter()
            .zip(&values)
            .map(|(p, v)| format!("{}={v}", p.channel.name()))
            .collect::<Vec<_>>()
            .join(" ");
        return Some(SourceEvent::BadLine {
            received,
            line_no: *samples,
            bytes: text.into_bytes(),
            error: LineError::Skew {
                spread_ms,
                max_ms: max_skew.as_secs_f64() * 1e3,
                first: ports[first].channel.name(),
                last: ports[last].channel.name(),
            },
        });
    }
    Some(SourceEvent::Sample {
        received,
        line_no: *samples,
        sample: Sample {
            device_time: None,
            values,
        },
        applied_n: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
                poll: None,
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
        assert!(err(&["d1=/dev/a,parity=even"]).contains("is not format=F, baud=N or poll=MS"));
        assert!(err(&["d1=/dev/a,baud=7"]).contains("--baud must be"));
    }

    fn reading(ms: i64) -> Option<Latest> {
        Some(Latest {
            value: ms as f64,
            received: OffsetDateTime::UNIX_EPOCH + time::Duration::milliseconds(ms),
            fresh: true,
        })
    }

    #[test]
    fn readings_far_apart_are_refused_and_near_ones_make_a_sample() {
        let p = Profile::builtin("single-3").unwrap();
        let ports = gauge_ports(
            &specs(&["d1=a", "d2=b", "d3=c"]),
            &p,
            PortDefaults::default(),
        )
        .unwrap();
        let skew = Duration::from_millis(100);
        let mut n = 0;
        let mut latest = vec![reading(0), reading(20), None];
        assert!(sample_of(&ports, &mut latest, skew, &mut n).is_none());
        latest[2] = reading(10);
        match sample_of(&ports, &mut latest, skew, &mut n) {
            Some(SourceEvent::Sample { sample, .. }) => {
                assert_eq!(sample.values, [0.0, 20.0, 10.0])
            }
            other => panic!("{other:?}"),
        }
        // Nothing new since: no second sample of the same readings.
        assert!(sample_of(&ports, &mut latest, skew, &mut n).is_none());
        latest = vec![reading(1000), reading(1300), reading(1100)];
        match sample_of(&ports, &mut latest, skew, &mut n) {
            Some(SourceEvent::BadLine { error, .. }) => assert_eq!(
                error.to_string(),
                "readings 300 ms apart (d1 to d2), more than --max-skew-ms 100: not mixed into one sample"
            ),
            other => panic!("{other:?}"),
        }
        assert_eq!(n, 2);
    }
}
