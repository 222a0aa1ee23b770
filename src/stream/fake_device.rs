//! `cablescope fake-device`: a pseudo-terminal that streams the demo readings as a device on a
//! serial port would, so the serial path can be tried and tested without hardware.

use super::demo::{DemoGenerator, Pacer};
use super::formats::DeviceFormat;
use crate::model::{ChannelKind, Profile, Robot};
use crate::session::Units;
use serialport::SerialPort;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// What `fake-device` was asked to do.
#[derive(Debug, Clone)]
pub struct FakeDeviceOptions {
    /// The robot whose readings are streamed.
    pub profile: Profile,
    /// Good lines per second.
    pub rate_hz: f64,
    /// After every N good lines, one bad line.
    pub garbage_every: Option<u64>,
    /// A symlink kept pointing at the pty.
    pub link: Option<PathBuf>,
    /// Stop after this many good lines (None: until killed).
    pub lines: Option<u64>,
    /// The seed of the demo's noise.
    pub seed: u64,
    /// How the lines are written, and which channel alone a gauge sends.
    pub speaks: Speaks,
    /// Send a reading only when the format's request arrives (a polled gauge).
    pub polled: bool,
}

/// What a fake device sends: a format, and for a gauge the one channel it reads (an index
/// into the profile's channels).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Speaks {
    /// The line format the device writes.
    pub format: DeviceFormat,
    /// The channel a gauge sends alone (an index into the profile's channels); None: every
    /// channel.
    pub channel: Option<usize>,
}

impl Speaks {
    /// The line of reading `values` (every channel of `kinds`, in device units) at `t` \[s\].
    pub fn line(&self, t: f64, values: &[f64], kinds: &[ChannelKind], counts: &[bool]) -> String {
        let (values, kinds, counts) = match self.channel {
            Some(k) => (&values[k..=k], &kinds[k..=k], &counts[k..=k]),
            None => (values, kinds, counts),
        };
        match self.format {
            DeviceFormat::Csv => format_line_of(t, values, kinds, counts),
            DeviceFormat::Mitutoyo => format!("01A{:+09.3}\r", values[0]),
            DeviceFormat::Sylvac => format!("{:+.3}\r", values[0]),
            DeviceFormat::Plotter => {
                let pairs: Vec<String> = values
                    .iter()
                    .zip(kinds)
                    .map(|(v, k)| format!("{}:{v:.6}", k.name()))
                    .collect();
                format!("{}\r\n", pairs.join(" "))
            }
        }
    }
}

/// The bad lines a garbage line cycles through (for `channels` values per line).
pub fn garbage_line(k: u64, channels: usize) -> Vec<u8> {
    let numbers = |n: usize, v: &str| vec![v; n].join(",");
    match k % 6 {
        0 => format!("{}\r\n", numbers(channels + 1, "1.5")).into_bytes(),
        1 => format!("1.2.3,{}\r\n", numbers(channels.saturating_sub(1), "0.5")).into_bytes(),
        2 => format!("NaN,{}\r\n", numbers(channels.saturating_sub(1), "0.5")).into_bytes(),
        3 => b"\xff\xfe\x00\x1b[2J binary noise\r\n".to_vec(),
        4 => {
            let mut v = vec![b'7'; 5000];
            v.push(b'\n');
            v
        }
        _ => b"d1=0.1 d99=0.2 t=1\r\n".to_vec(),
    }
}

/// One line as a device sends it: `t=12.345 d1=9.170000 d2=...` (counts as whole numbers),
/// every value a sensing cable's.
pub fn format_line(t: f64, values: &[f64], counts: bool) -> String {
    let kinds: Vec<ChannelKind> = (0..values.len()).map(ChannelKind::Sensing).collect();
    let units = if counts {
        vec![true; values.len()]
    } else {
        vec![false; values.len()]
    };
    format_line_of(t, values, &kinds, &units)
}

/// One line of channels `kinds` as a device sends it: `t=12.345 d1=9.170000 ... a1=..
/// f1=.. px=..`, a value in counts (`counts[j]`) as a whole number.
pub fn format_line_of(t: f64, values: &[f64], kinds: &[ChannelKind], counts: &[bool]) -> String {
    let mut s = format!("t={t:.3}");
    for (j, v) in values.iter().enumerate() {
        let name = kinds
            .get(j)
            .map_or_else(|| format!("d{}", j + 1), |k| k.name());
        if counts.get(j).copied().unwrap_or(false) {
            s.push_str(&format!(" {name}={v:.0}"));
        } else {
            s.push_str(&format!(" {name}={v:.6}"));
        }
    }
    s.push_str("\r\n");
    s
}

/// Counts of what [`write_stream`] wrote.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Written {
    /// Good lines (samples) written.
    pub good: u64,
    /// Bad lines written.
    pub bad: u64,
}

/// Writes the demo stream to `out` at `opts.rate_hz` until `opts.lines` good lines (or
/// `stop`), in the device units of `units` (mm, or counts) and the format `opts.speaks`. Waits
/// while `out` is full (a write timing out is retried), as a device with flow control does.
pub fn write_stream(
    out: &mut impl Write,
    generator: &mut DemoGenerator,
    units: &Units,
    opts: &FakeDeviceOptions,
    stop: &AtomicBool,
) -> std::io::Result<Written> {
    let (rate_hz, garbage_every, lines, speaks) =
        (opts.rate_hz, opts.garbage_every, opts.lines, opts.speaks);
    let profile_units = generator.robot().reading_count();
    let counts: Vec<bool> = (0..units.channels()).map(|j| units.in_counts(j)).collect();
    let mut written = Written::default();
    let mut pacer = Pacer::new(rate_hz);
    while lines.is_none_or(|n| written.good < n) && !stop.load(Ordering::Relaxed) {
        let Some(t) = pacer.tick(None) else { break };
        let reading = generator.reading(t);
        let values = units.from_mm(&reading.measured_mm);
        write_fully(
            out,
            speaks.line(t, &values, units.kinds(), &counts).as_bytes(),
            stop,
        )?;
        written.good += 1;
        if garbage_every.is_some_and(|n| n > 0 && written.good % n == 0) {
            write_fully(out, &garbage_line(written.bad, profile_units), stop)?;
            written.bad += 1;
        }
    }
    out.flush().or_else(ignore_timeout)?;
    Ok(written)
}

/// A polled gauge: one reading (of the demo at the time since the start) for every request
/// line (the format's [`DeviceFormat::request`]) read from `port`, until `opts.lines` or
/// `stop`. Other lines are ignored, as a gauge ignores what it does not know.
pub fn answer_requests(
    port: &mut (impl std::io::Read + Write),
    generator: &mut DemoGenerator,
    units: &Units,
    opts: &FakeDeviceOptions,
    stop: &AtomicBool,
) -> std::io::Result<Written> {
    let request = opts.speaks.format.request().unwrap_or(b"\r");
    let request = request.trim_ascii();
    let counts: Vec<bool> = (0..units.channels()).map(|j| units.in_counts(j)).collect();
    let started = std::time::Instant::now();
    let mut written = Written::default();
    let mut line = Vec::new();
    let mut buf = [0u8; 256];
    while opts.lines.is_none_or(|n| written.good < n) && !stop.load(Ordering::Relaxed) {
        let n = match port.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::Interrupted) => continue,
            Err(e) => return Err(e),
        };
        for &b in &buf[..n] {
            if b != b'\r' && b != b'\n' {
                line.push(b);
                continue;
            }
            if line.trim_ascii() == request {
                let t = started.elapsed().as_secs_f64();
                let values = units.from_mm(&generator.reading(t).measured_mm);
                let text = opts.speaks.line(t, &values, units.kinds(), &counts);
                write_fully(port, text.as_bytes(), stop)?;
                written.good += 1;
            }
            line.clear();
        }
    }
    port.flush().or_else(ignore_timeout)?;
    Ok(written)
}

fn ignore_timeout(e: std::io::Error) -> std::io::Result<()> {
    if e.kind() == ErrorKind::TimedOut {
        Ok(())
    } else {
        Err(e)
    }
}

/// `write_all` that retries while the other side is not reading.
fn write_fully(out: &mut impl Write, mut bytes: &[u8], stop: &AtomicBool) -> std::io::Result<()> {
    while !bytes.is_empty() {
        match out.write(bytes) {
            Ok(0) => return Err(ErrorKind::WriteZero.into()),
            Ok(n) => bytes = &bytes[n..],
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::Interrupted | ErrorKind::WouldBlock
                ) =>
            {
                if stop.load(Ordering::Relaxed) {
                    return Err(e);
                }
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Whether `link` is a fake device's link: a symbolic link into `/dev/pts/` (the pty of an
/// earlier run, which may be gone).
pub fn is_fake_device_link(link: &Path) -> bool {
    std::fs::symlink_metadata(link).is_ok_and(|m| m.file_type().is_symlink())
        && std::fs::read_link(link).is_ok_and(|t| t.starts_with("/dev/pts/"))
}

/// Points `link` at `target`: a new link, or one replacing atomically the fake device's own
/// earlier link. Anything else at `link` (a file, a folder, another link) is never touched.
pub fn replace_link(link: &Path, target: &Path) -> std::io::Result<()> {
    let exists = std::fs::symlink_metadata(link).is_ok();
    if exists && !is_fake_device_link(link) {
        return Err(std::io::Error::new(
            ErrorKind::AlreadyExists,
            "exists and is not a fake device's link; choose another name",
        ));
    }
    if !exists {
        // A new name: created only if still free.
        return std::os::unix::fs::symlink(target, link);
    }
    let name = link
        .file_name()
        .map_or_else(|| "link".into(), |n| n.to_string_lossy().into_owned());
    let tmp = link.with_file_name(format!(".{name}.{}.cablescope-link", std::process::id()));
    if std::fs::symlink_metadata(&tmp).is_ok() && !is_fake_device_link(&tmp) {
        return Err(std::io::Error::new(
            ErrorKind::AlreadyExists,
            format!("{} exists; choose another name", tmp.display()),
        ));
    }
    let _ = std::fs::remove_file(&tmp);
    std::os::unix::fs::symlink(target, &tmp)?;
    std::fs::rename(&tmp, link)
}

/// Removes `link` if it still points at `target` (the link this run made).
fn remove_own_link(link: &Path, target: &Path) {
    if std::fs::read_link(link).is_ok_and(|t| t == target) {
        let _ = std::fs::remove_file(link);
    }
}

/// Why the fake device stopped before its lines were written.
#[derive(Debug, thiserror::Error)]
pub enum FakeDeviceError {
    /// No pseudo-terminal could be made, or set up.
    #[error("cannot create a pseudo-terminal: {0}")]
    Pty(serialport::Error),
    /// The pseudo-terminal has no path to give the reader.
    #[error("the pseudo-terminal has no path")]
    NoPath,
    /// `--link` could not be made.
    #[error("{}: cannot make the link: {source}", link.display())]
    Link {
        /// The link asked for.
        link: std::path::PathBuf,
        /// Why it could not be made.
        source: std::io::Error,
    },
    /// The pty's path could not be printed.
    #[error("{0}")]
    Stdout(#[from] crate::session::console::StdoutError),
    /// Writing to the pseudo-terminal failed.
    #[error("{path}: {source}")]
    Write {
        /// The pty's path.
        path: String,
        /// The failure.
        source: std::io::Error,
    },
}

/// Runs the fake device until `lines` or `stop`; prints the pty's path on stdout first.
pub fn run_fake_device(
    opts: &FakeDeviceOptions,
    stop: &AtomicBool,
) -> Result<Written, FakeDeviceError> {
    let (mut master, slave) = serialport::TTYPort::pair().map_err(FakeDeviceError::Pty)?;
    master
        .set_timeout(Duration::from_millis(100))
        .map_err(FakeDeviceError::Pty)?;
    let path = slave.name().ok_or(FakeDeviceError::NoPath)?;
    if let Some(link) = &opts.link {
        replace_link(link, Path::new(&path)).map_err(|source| FakeDeviceError::Link {
            link: link.clone(),
            source,
        })?;
    }
    if let Err(e) = crate::session::console::print_out(&format!("{path}\n")) {
        if let Some(link) = &opts.link {
            remove_own_link(link, Path::new(&path));
        }
        return Err(e.into());
    }
    let mut generator = DemoGenerator::new(Robot::from_profile(&opts.profile), opts.seed);
    let units = Units::for_profile(&opts.profile);
    let result = if opts.polled {
        answer_requests(&mut master, &mut generator, &units, opts, stop)
    } else {
        write_stream(&mut master, &mut generator, &units, opts, stop)
    };
    if opts.lines.is_some() && !stop.load(Ordering::Relaxed) {
        // Let the reader take what is buffered before the pty goes away.
        let _ = master.flush();
        std::thread::sleep(Duration::from_millis(500));
    }
    if let Some(link) = &opts.link {
        remove_own_link(link, Path::new(&path));
    }
    drop(slave);
    result.or_else(|e| {
        if stop.load(Ordering::Relaxed) {
            Ok(Written::default())
        } else {
            Err(FakeDeviceError::Write { path, source: e })
        }
    })
}
