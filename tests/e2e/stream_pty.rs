//! Live streams through real pseudo-terminals: the `stream` logger against test-owned ptys and
//! the `fake-device` binary; unplug and replug; replay of a recorded log. Every wait is bounded
//! and every child is killed on every way out.

use crate::support::{self, TempDir, s};
use cablescope::estimate::{Estimate, Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::fake_device::{format_line, replace_link};
use cablescope::stream::protocol::{Parsed, parse_line};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_cablescope");
const TIMEOUT: Duration = Duration::from_secs(30);

pub(crate) fn close_on_exec(port: &serialport::TTYPort) {
    use std::os::fd::AsRawFd;
    // SAFETY: fcntl on a descriptor the port owns.
    unsafe { libc::fcntl(port.as_raw_fd(), libc::F_SETFD, libc::FD_CLOEXEC) };
}

/// A child process killed when dropped, with its stderr lines on a channel.
pub(crate) struct Proc {
    child: Child,
    stderr: Receiver<String>,
    pub(crate) seen: Vec<String>,
}

impl Proc {
    pub(crate) fn start(args: &[&str]) -> Proc {
        // A pty's descriptors must not leak into a child of a test running alongside (the
        // master would never close): made and started under the binary's one spawn lock.
        let _guard = support::spawn_lock();
        let mut child = support::isolated(&mut Command::new(BIN))
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start cablescope");
        let (tx, stderr) = channel();
        let err = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Proc {
            child,
            stderr,
            seen: Vec::new(),
        }
    }

    /// Waits for the `count`-th stderr line containing `text`.
    pub(crate) fn wait_for(&mut self, text: &str, count: usize) {
        let until = Instant::now() + TIMEOUT;
        while self.seen.iter().filter(|l| l.contains(text)).count() < count {
            let left = until.saturating_duration_since(Instant::now());
            match self.stderr.recv_timeout(left) {
                Ok(line) => self.seen.push(line),
                Err(_) => panic!("no '{text}' (#{count}) on stderr; saw {:?}", self.seen),
            }
        }
    }

    pub(crate) fn wait_exit(&mut self) -> ExitStatus {
        let until = Instant::now() + TIMEOUT;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                self.seen.extend(self.stderr.try_iter());
                return status;
            }
            assert!(
                Instant::now() < until,
                "still running; stderr {:?}",
                self.seen
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn signal(&self, sig: i32) {
        // SAFETY: kill(2) on the pid of our own child.
        unsafe { libc::kill(self.child.id() as i32, sig) };
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The headless logger of the device at `link`, logging into `logs`, with `extra` options.
fn logger(link: &Path, logs: &Path, extra: &[&str]) -> Proc {
    let mut args = vec!["stream", "--port", s(link), "--log-dir", s(logs)];
    args.extend_from_slice(extra);
    Proc::start(&args)
}

/// The rows of the only session CSV in `dir`, as header name -> cell maps.
fn session_rows(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let csv = session_csv(dir);
    let mut reader = csv::Reader::from_path(&csv).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("every complete row is valid CSV");
            header
                .iter()
                .zip(r.iter())
                .map(|(h, c)| (h.to_string(), c.to_string()))
                .collect()
        })
        .collect()
}

fn session_csv(dir: &Path) -> PathBuf {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.starts_with("session-") && name.ends_with(".csv")
        })
        .collect();
    assert_eq!(found.len(), 1, "one session log in {}", dir.display());
    found.remove(0)
}

fn cells(row: &std::collections::HashMap<String, String>, prefix: &str, n: usize) -> Vec<f64> {
    (1..=n)
        .map(|j| row[&format!("{prefix}{j}")].parse::<f64>().unwrap())
        .collect()
}

/// Waits until the session CSV in `dir` has `rows` data rows.
fn wait_rows(dir: &Path, rows: usize) {
    let until = Instant::now() + TIMEOUT;
    loop {
        let have = std::fs::read_dir(dir)
            .ok()
            .and_then(|_| std::panic::catch_unwind(|| session_csv(dir)).ok())
            .and_then(|p| std::fs::read_to_string(p).ok())
            .map_or(0, |t| t.lines().count().saturating_sub(1));
        if have >= rows {
            return;
        }
        assert!(Instant::now() < until, "only {have} of {rows} rows logged");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `count` demo lines of single-3 in both line formats (`t= d1= ..` and plain `a,b,c`).
fn demo_lines(count: usize, seed: u64) -> Vec<String> {
    let mut generator = DemoGenerator::new(Robot::from_profile(&Profile::default_builtin()), seed);
    (0..count)
        .map(|k| {
            let r = generator.reading(k as f64 * 0.05);
            if k % 2 == 0 {
                format_line(r.t, &r.measured_mm, false)
            } else {
                let v: Vec<String> = r.measured_mm.iter().map(|d| format!("{d:.6}")).collect();
                format!("{}\n", v.join(","))
            }
        })
        .collect()
}

fn parsed(line: &str) -> Vec<f64> {
    match parse_line(line.trim_end_matches('\n').as_bytes(), 3) {
        Ok(Parsed::Sample(s)) => s.values,
        other => panic!("{line:?}: {other:?}"),
    }
}

/// Writes lines to the master side at about `rate` lines a second.
fn write_lines(master: &mut serialport::TTYPort, lines: &[String], rate: f64) {
    for line in lines {
        master.write_all(line.as_bytes()).expect("write to the pty");
        std::thread::sleep(Duration::from_secs_f64(1.0 / rate));
    }
}

/// The bytes written to the pty that no reader has taken yet (the port is raw: every byte).
fn unread(slave: &serialport::TTYPort) -> libc::c_int {
    use std::os::fd::AsRawFd;
    let mut n: libc::c_int = 0;
    // SAFETY: FIONREAD on a descriptor the port owns, into a c_int.
    let r = unsafe { libc::ioctl(slave.as_raw_fd(), libc::FIONREAD, &mut n) };
    assert_eq!(r, 0, "FIONREAD: {}", std::io::Error::last_os_error());
    n
}

pub(crate) fn pty_at(link: &Path) -> (serialport::TTYPort, serialport::TTYPort) {
    use serialport::SerialPort;
    // A pty's descriptors must not leak into a child of a test running alongside (the
    // master would never close): made and started under the binary's one spawn lock.
    let _guard = support::spawn_lock();
    let (master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal");
    close_on_exec(&master);
    close_on_exec(&slave);
    replace_link(link, Path::new(&slave.name().unwrap())).unwrap();
    (master, slave)
}

#[test]
fn a_single_ports_framing_options_reach_the_port() {
    use std::os::fd::AsRawFd;
    let dir = TempDir::new("pty-framing");
    let link = dir.path().join("device");
    let (mut master, slave) = pty_at(&link);
    let logs = dir.path().join("logs");
    let extra = ["--samples", "20", "--data-bits", "7", "--parity", "even"];
    let mut logger = logger(&link, &logs, &[&extra[..], &["--stop-bits", "2"]].concat());
    logger.wait_for("connected", 1);
    // A pseudo-terminal keeps 8 data bits and no parity whatever it is told; its stop bits
    // are the port's as opened.
    // SAFETY: tcgetattr on a descriptor the port owns, into a termios of its own.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::tcgetattr(slave.as_raw_fd(), &mut t) }, 0);
    assert_ne!(t.c_cflag & libc::CSTOPB, 0, "opened with 2 stop bits");
    write_lines(&mut master, &demo_lines(20, 3), 250.0);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);
    assert_eq!(session_rows(&logs).len(), 20);
}

#[test]
fn a_well_formed_stream_logs_one_row_per_line_with_the_estimators_tensions() {
    let dir = TempDir::new("pty-good");
    let link = dir.path().join("device");
    let (mut master, _slave) = pty_at(&link);
    let lines = demo_lines(200, 3);
    let logs = dir.path().join("logs");
    let mut logger = logger(&link, &logs, &["--samples", "200"]);
    logger.wait_for("connected", 1);
    write_lines(&mut master, &lines, 250.0);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);

    let rows = session_rows(&logs);
    assert_eq!(rows.len(), lines.len(), "one row per line");
    let estimator = Estimator::new(
        Robot::from_profile(&Profile::default_builtin()),
        EstimatorOptions::default(),
    )
    .unwrap();
    let mut warm: Option<Estimate> = None;
    for (k, (row, line)) in rows.iter().zip(&lines).enumerate() {
        let d = parsed(line);
        assert_eq!(cells(row, "d", 3), d, "row {k}: the displacements as sent");
        assert_eq!(row["source"], link.to_str().unwrap());
        assert_eq!(row["status"], "converged", "row {k}");
        let e = estimator
            .estimate(&d, &SlackChoice::Auto, warm.as_ref())
            .unwrap();
        let logged = cells(row, "T", 3);
        for (j, (got, want)) in logged.iter().zip(&e.tensions_n).enumerate() {
            assert!(
                (got - want).abs() <= 1e-6,
                "row {k} T{}: {got} vs {want}",
                j + 1
            );
        }
        warm = Some(e);
    }
}

#[test]
fn garbage_from_the_fake_device_is_counted_and_logged_and_good_lines_all_arrive() {
    let dir = TempDir::new("pty-garbage");
    let link = dir.path().join("device");
    let logs = dir.path().join("logs");
    // The logger first: it waits for the device, retrying every second.
    let mut logger = logger(&link, &logs, &[]);
    logger.wait_for("disconnected", 1);
    let mut device = Proc::start(&[
        "fake-device",
        "--rate",
        "400",
        "--garbage-every",
        "10",
        "--lines",
        "200",
        "--link",
        link.to_str().unwrap(),
    ]);
    assert!(device.wait_exit().success(), "{:?}", device.seen);
    assert!(!link.exists(), "the fake device removes its link");
    // The device went away: the logger notices, then a SIGTERM ends it with exit 0.
    logger.wait_for("disconnected", 2);
    logger.signal(libc::SIGTERM);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);

    // The fake device's readings are reproducible: regenerate them.
    let mut generator = DemoGenerator::new(Robot::from_profile(&Profile::default_builtin()), 1);
    let rows = session_rows(&logs);
    assert_eq!(rows.len(), 200, "every good line is a row");
    for (k, row) in rows.iter().enumerate() {
        let r = generator.reading(k as f64 / 400.0);
        let sent = parsed(&format_line(r.t, &r.measured_mm, false));
        assert_eq!(cells(row, "d", 3), sent, "row {k}");
        // The lines sent before the logger found the device arrive in one burst: some may be
        // logged as not estimated, none is dropped.
        let status = &row["status"];
        assert!(
            status == "converged" || status == "not estimated: the estimator was behind the stream",
            "row {k}: {status}"
        );
    }
    let errors_path = session_csv(&logs).with_extension("errors.log");
    let errors = std::fs::read_to_string(&errors_path).unwrap();
    let lines: Vec<&str> = errors.lines().collect();
    assert_eq!(
        lines.len(),
        20,
        "one garbage line after every 10 good ones:\n{errors}"
    );
    for kind in [
        "expected 3 values (d1..d3), got 4",
        "'1.2.3' is not a number",
        "NaN is not a finite number",
        "not UTF-8",
        "over 4096 bytes",
        "unknown key 'd99'",
    ] {
        assert!(errors.contains(kind), "{kind} missing from\n{errors}");
    }
    assert!(
        errors.contains("\\xff\\xfe\\x00\\x1b[2J"),
        "bytes escaped:\n{errors}"
    );
    assert!(
        lines.iter().all(|l| l.len() < 400),
        "long lines are cut in the errors log"
    );
    assert!(
        logger.seen.iter().any(|l| l.contains("20 bad lines")),
        "{:?}",
        logger.seen
    );
}

#[test]
fn unplugging_and_replugging_the_device_continues_the_log_without_loss_or_doubling() {
    let dir = TempDir::new("pty-replug");
    let link = dir.path().join("device");
    let logs = dir.path().join("logs");
    let lines = demo_lines(120, 5);
    let (first, second) = lines.split_at(60);
    let (mut master, slave) = pty_at(&link);
    let mut logger = logger(&link, &logs, &["--samples", "120"]);
    logger.wait_for("connected", 1);
    write_lines(&mut master, first, 300.0);
    wait_rows(&logs, first.len());
    // Unplug in the middle of a line: that half line must never be logged.
    master.write_all(b"1.0,2.0").unwrap();
    // Unplugged once the logger has read it (nothing left unread in the pty's input queue).
    let read = support::wait_until(TIMEOUT, Duration::from_millis(5), || unread(&slave) == 0);
    assert!(read, "the logger did not read the half line");
    drop(master);
    drop(slave);
    logger.wait_for("disconnected", 1);

    let (mut master, _slave) = pty_at(&link);
    logger.wait_for("connected", 2);
    write_lines(&mut master, second, 300.0);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);

    let rows = session_rows(&logs);
    assert_eq!(rows.len(), lines.len());
    for (k, (row, line)) in rows.iter().zip(&lines).enumerate() {
        assert_eq!(cells(row, "d", 3), parsed(line), "row {k}");
    }
}

#[test]
fn replaying_a_recorded_log_reproduces_its_tensions() {
    let dir = TempDir::new("replay");
    let logs = dir.path().join("logs");
    let mut logger = Proc::start(&[
        "stream",
        "--demo",
        "--rate",
        "200",
        "--samples",
        "150",
        "--profile",
        "two-6",
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);
    let recorded = session_rows(&logs);
    assert_eq!(recorded.len(), 150);

    let out = dir.path().join("replayed.csv");
    let mut replay = Proc::start(&[
        "replay",
        session_csv(&logs).to_str().unwrap(),
        "--headless",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(replay.wait_exit().success(), "{:?}", replay.seen);
    let mut reader = csv::Reader::from_path(&out).unwrap();
    let header = reader.headers().unwrap().clone();
    let replayed: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(replayed.len(), recorded.len());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut largest = 0.0f64;
    for (k, (old, new)) in recorded.iter().zip(&replayed).enumerate() {
        assert_eq!(old["status"], "converged", "row {k}");
        assert_eq!(&new[col("status")], "converged", "row {k}");
        for j in 1..=6 {
            let a: f64 = old[&format!("T{j}")].parse().unwrap();
            let b: f64 = new[col(&format!("T{j}"))].parse().unwrap();
            largest = largest.max((a - b).abs());
        }
        assert_eq!(old["applied_T1"], new[col("applied_T1")], "copied through");
    }
    // The log keeps 6 decimals of d: re-estimating from them moves tensions by far less
    // than the 0.02 mm noise does.
    assert!(largest < 1e-3, "largest tension difference {largest} N");
}
