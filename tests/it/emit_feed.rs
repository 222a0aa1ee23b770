//! Issue 25, item 4: the live feed out (`--emit udp://HOST:PORT`, `--emit -`) on `stream`,
//! `replay --headless` and the app, on loopback only: every row of the 60 000 a 1 kHz, 60 s
//! stream makes reaches a UDP receiver in order with the log's values (sent here by the demo
//! at 10 kHz: the same rows ten times as fast, a harder test of the feed, and no minute of
//! waiting in CI; the suite ran the 1 kHz minute itself until 2026-12-22); a receiver that
//! never reads loses feed objects, counted, never rows of the log; bad targets are refused in
//! one line.

use crate::support::{self, TempDir, logs_in, read_csv, run_cli};
use serde_json::Value;
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

/// A loopback receiver: its address, and the datagrams it got (as JSON) once `stop` says so.
fn receiver() -> (
    String,
    mpsc::Sender<()>,
    std::thread::JoinHandle<Vec<Value>>,
) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    roomy(&socket);
    socket
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let address = format!("udp://{}", socket.local_addr().unwrap());
    let (stop, stopped) = mpsc::channel::<()>();
    let handle = std::thread::spawn(move || {
        let mut got = Vec::new();
        let mut buf = vec![0u8; 65536];
        loop {
            match socket.recv(&mut buf) {
                Ok(n) => got.push(serde_json::from_slice(&buf[..n]).expect("one JSON object")),
                Err(_) if stopped.try_recv().is_ok() => break,
                Err(_) => {}
            }
        }
        got
    });
    (address, stop, handle)
}

/// An 8 MB receive buffer for `socket` (SO_RCVBUFFORCE as root, else as much as
/// net.core.rmem_max allows): the feed is under test, not this receiver, and at the
/// default 208 kB the kernel dropped datagrams whenever the receiving thread waited a tenth of
/// a second for a core (34 of 59 992 once, beside the suite's other tests and a compile).
fn roomy(socket: &UdpSocket) {
    use std::os::fd::AsRawFd;
    let size: libc::c_int = 8 << 20;
    for option in [libc::SO_RCVBUFFORCE, libc::SO_RCVBUF] {
        // SAFETY: setsockopt on a socket this test owns, with a pointer to a c_int and its
        // size.
        let done = unsafe {
            libc::setsockopt(
                socket.as_raw_fd(),
                libc::SOL_SOCKET,
                option,
                (&size as *const libc::c_int).cast(),
                std::mem::size_of::<libc::c_int>() as libc::socklen_t,
            )
        };
        if done == 0 {
            return;
        }
    }
}

#[test]
fn a_receiver_gets_every_row_of_60_000_in_order_sent_at_10_khz() {
    let dir = TempDir::new("feed-udp");
    let logs = dir.path().join("logs");
    let (address, stop, handle) = receiver();
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        "10000",
        "--samples",
        "60000",
        "--emit",
        &address,
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    stop.send(()).unwrap();
    let got = handle.join().unwrap();
    let rows = read_csv(&logs_in(&logs)[0]);
    assert_eq!(rows.len(), 60_000, "every sample at 10 kHz logged");
    assert_eq!(got.len(), rows.len(), "{err}");
    assert!(
        err.contains(&format!("{} sent, 0 dropped", rows.len())),
        "{err}"
    );
    for (k, (object, row)) in got.iter().zip(&rows).enumerate() {
        assert_eq!(object["row"], k as u64 + 1, "in order");
        assert_eq!(object["timestamp"], row["timestamp"].as_str());
        match row["T1"].parse::<f64>() {
            // An estimated row: the keys of estimate --json, with the log's values.
            Ok(t1) => {
                let sent = object["tensions_n"][0].as_f64().unwrap();
                assert!((sent - t1).abs() < 5e-7, "row {k}: {sent} vs {t1}");
                assert_eq!(object["status"], row["status"].as_str());
                for key in [
                    "tensions_sd_n",
                    "slack",
                    "pinned",
                    "tip_mm",
                    "tip_sd_mm",
                    "disks",
                ] {
                    assert!(object.get(key).is_some(), "{key} in {object}");
                }
            }
            // A row without an estimate says why.
            Err(_) => {
                assert_eq!(object["status"], row["status"].as_str());
                assert_eq!(object["reason"], row["reason"].as_str());
            }
        }
    }
}

#[test]
fn a_receiver_that_never_reads_loses_feed_objects_never_log_rows() {
    let dir = TempDir::new("feed-stuck");
    let logs = dir.path().join("logs");
    // stdout is a pipe nobody reads: it fills after a few dozen lines.
    let mut child = Command::new(env!("CARGO_BIN_EXE_cablescope"))
        .args([
            "stream",
            "--demo",
            "--rate",
            "2000",
            "--samples",
            "8000",
            "--emit",
            "-",
            "--log-dir",
            logs.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let err = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap());
    let status = child.wait().unwrap();
    let err = err.join().unwrap();
    assert!(status.success(), "{err}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert_eq!(rows.len(), 8000, "{err}");
    let line = err.lines().find(|l| l.contains("feed to stdout")).unwrap();
    let numbers: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    let (sent, dropped) = (numbers[0], numbers[1]);
    assert_eq!(sent + dropped, 8000, "{line}");
    assert!(dropped > 3000, "{line}");
    drop(child.stdout.take());
}

#[test]
fn a_replay_feeds_every_row_as_json_lines_on_stdout() {
    let dir = TempDir::new("feed-replay");
    let logs = dir.path().join("logs");
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        "500",
        "--samples",
        "200",
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let log = logs_in(&logs).pop().unwrap();
    let out = dir.path().join("again.csv");
    let (code, stdout, err) = run_cli(&[
        "replay",
        log.to_str().unwrap(),
        "--headless",
        "--output",
        out.to_str().unwrap(),
        "--emit",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    let objects: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let rows = read_csv(&out);
    assert_eq!(objects.len(), 200);
    for (k, (o, r)) in objects.iter().zip(&rows).enumerate() {
        assert_eq!(o["row"], k as u64 + 1);
        // The recorded times go out with the row.
        assert_eq!(
            o["elapsed_s"].as_f64().unwrap(),
            r["elapsed_s"].parse::<f64>().unwrap()
        );
        let t1: f64 = r["T1"].parse().unwrap();
        assert!((o["tensions_n"][0].as_f64().unwrap() - t1).abs() < 5e-7);
    }
    // The summary went to stderr, not into the feed.
    assert!(err.contains("feed to stdout: 200 sent, 0 dropped"), "{err}");
    assert!(err.contains("rows"), "{err}");
}

#[test]
fn bad_targets_and_misplaced_feeds_are_refused_in_one_line() {
    for (args, says) in [
        (
            vec![
                "stream",
                "--demo",
                "--samples",
                "1",
                "--emit",
                "tcp://127.0.0.1:9",
            ],
            "give udp://HOST:PORT",
        ),
        (
            vec![
                "stream",
                "--demo",
                "--samples",
                "1",
                "--emit",
                "udp://127.0.0.1:0",
            ],
            "the port must not be 0",
        ),
        (vec!["--emit", "-"], "the app draws on the terminal"),
        (
            vec!["--emit", "udp://127.0.0.1:9870", "stream", "--demo"],
            "--emit before a subcommand is the bench app's",
        ),
        (vec!["replay", "x.csv", "--emit", "-"], "--headless"),
    ] {
        let (code, out, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn the_app_feeds_every_row_it_logs_typed_or_streamed() {
    use cablescope::session::{Feed, FeedTarget};
    let dir = TempDir::new("feed-app");
    let (address, stop, handle) = receiver();
    let mut app = support::app("single-3", dir.path());
    app.set_feed(Feed::open(&FeedTarget::parse(&address).unwrap()).unwrap());
    // The README's reading typed as a caliper would (each value and Enter).
    for value in ["9.17", "-4.48", "-4.34"] {
        support::type_text(&mut app, value);
        support::press(&mut app, crossterm::event::KeyCode::Enter);
    }
    assert_eq!(app.log_rows(), 1, "{:?}", app.message());
    // Wait until the feed's thread has sent it (a datagram sent is in the receiver's buffer).
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while app.feed().unwrap().counts().sent < 1 && std::time::Instant::now() < deadline {
        std::thread::yield_now();
    }
    stop.send(()).unwrap();
    let got = handle.join().unwrap();
    assert_eq!(got.len(), 1);
    let t1 = got[0]["tensions_n"][0].as_f64().unwrap();
    assert!((t1 - 4.97).abs() < 0.02, "{}", got[0]);
    assert_eq!(got[0]["measured_mm"][0], 9.17);
    assert_eq!(
        app.feed().unwrap().counts(),
        cablescope::session::FeedCounts {
            sent: 1,
            dropped: 0
        }
    );
}

/// `src/session/feed.rs`, unit by unit.
mod feed {
    use cablescope::session::feed::*;

    #[test]
    fn targets_are_a_udp_address_or_stdout() {
        assert_eq!(FeedTarget::parse("-").unwrap(), FeedTarget::Stdout);
        assert_eq!(
            FeedTarget::parse("udp://127.0.0.1:9870").unwrap(),
            FeedTarget::Udp("127.0.0.1:9870".parse().unwrap())
        );
        for bad in [
            "tcp://127.0.0.1:9870",
            "127.0.0.1:9870",
            "udp://127.0.0.1",
            "udp://127.0.0.1:0",
        ] {
            let e = FeedTarget::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with("--emit "), "{e}");
        }
    }
}
