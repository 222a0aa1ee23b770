//! Issue 25, items 2, 3 and 6: a gauge per cable and the devices' own formats, against real
//! pseudo-terminals (`fake-device --format F --channel CH`): three Mitutoyo gauges, one per
//! cable, make samples that estimate as the same readings typed in; readings received too far
//! apart are refused with that reason, never mixed; a plotter-format device on one port; and
//! every wrong combination of the options refused in one line.

use crate::support::{BIN, Reaped, TempDir, logs_in, read_csv, run_cli, spawn, wait_until};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A fake device, killed when the test ends.
type Device = Reaped;

/// Starts `fake-device` with `args`, keeping its link at `link`, and waits for the link.
pub(crate) fn device(link: &Path, args: &[&str]) -> Reaped {
    let child = spawn(
        Command::new(BIN)
            .arg("fake-device")
            .args(args)
            .arg("--link")
            .arg(link)
            .stdout(Stdio::null())
            .stderr(Stdio::null()),
    );
    let device = Reaped(child);
    assert!(
        wait_until(Duration::from_secs(20), Duration::from_millis(5), || {
            std::fs::symlink_metadata(link).is_ok()
        }),
        "no link {}",
        link.display()
    );
    device
}

fn links(dir: &TempDir) -> Vec<PathBuf> {
    (1..=3)
        .map(|j| dir.path().join(format!("gauge{j}")))
        .collect()
}

/// `stream` over the three gauges at `links`, with `extra` options: (exit, stderr, rows).
fn stream_gauges(
    dir: &TempDir,
    links: &[PathBuf],
    extra: &[&str],
) -> (i32, String, Vec<std::collections::HashMap<String, String>>) {
    let ports: Vec<String> = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!("d{}={}", j + 1, l.display()))
        .collect();
    stream_ports(dir, &ports, extra, "logs")
}

/// `stream` with a `--port` for each of `ports` (`d1=PATH[,...]`) and `extra`, logging into
/// `dir/name`: (exit, stderr, rows).
fn stream_ports(
    dir: &TempDir,
    ports: &[String],
    extra: &[&str],
    name: &str,
) -> (i32, String, Vec<std::collections::HashMap<String, String>>) {
    let logs = dir.path().join(name);
    let mut args = vec!["stream".to_string()];
    for p in ports {
        args.push("--port".into());
        args.push(p.clone());
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--log-dir".to_string(), logs.display().to_string()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run_cli(&refs);
    let rows = logs_in(&logs)
        .last()
        .map(|l| read_csv(l))
        .unwrap_or_default();
    (code, err, rows)
}

#[test]
fn three_mitutoyo_gauges_make_samples_that_estimate_as_typed_readings() {
    let dir = TempDir::new("gauges-mitutoyo");
    let links = links(&dir);
    let _devices: Vec<Device> = links
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let channel = format!("d{}", j + 1);
            device(
                l,
                &[
                    "--format",
                    "mitutoyo",
                    "--channel",
                    &channel,
                    "--rate",
                    "50",
                ],
            )
        })
        .collect();
    let (code, err, rows) =
        stream_gauges(&dir, &links, &["--format", "mitutoyo", "--samples", "40"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rows.len(), 40, "{err}");
    assert!(err.contains("d1 ") && err.contains("connected"), "{err}");
    for row in &rows {
        assert_eq!(row["status"], "converged", "{row:?}");
        assert_eq!(row["source"].split(' ').count(), 3, "{row:?}");
    }
    // The tensions of a few rows are those of the same readings given by hand.
    for row in rows.iter().step_by(13) {
        let d = format!("{},{},{}", row["d1"], row["d2"], row["d3"]);
        let (code, out, err) = run_cli(&["estimate", "--displacements", &d, "--json"]);
        assert_eq!(code, 0, "{err}");
        let typed: serde_json::Value = serde_json::from_str(&out).unwrap();
        for j in 0..3 {
            let streamed: f64 = row[&format!("T{}", j + 1)].parse().unwrap();
            let t = typed["tensions_n"][j].as_f64().unwrap();
            assert!((streamed - t).abs() < 1e-4, "T{}: {streamed} vs {t}", j + 1);
        }
    }
    // A Mitutoyo reading has three decimals: the log keeps them as received.
    assert!(
        rows.iter().all(|r| r["d1"].ends_with("000")),
        "{:?}",
        rows[0]
    );
}

#[test]
fn readings_received_too_far_apart_are_refused_never_mixed() {
    let dir = TempDir::new("gauges-skew");
    let links = links(&dir);
    // Gauges read twice a second, the third 300 ms after the first two.
    let slow = ["--format", "sylvac", "--rate", "2"];
    let mut devices = vec![
        device(&links[0], &[&slow[..], &["--channel", "d1"]].concat()),
        device(&links[1], &[&slow[..], &["--channel", "d2"]].concat()),
    ];
    // Not a wait for anything: the third gauge's phase, 300 ms behind the first two, is what
    // the test is about.
    std::thread::sleep(Duration::from_millis(300));
    devices.push(device(
        &links[2],
        &[&slow[..], &["--channel", "d3"]].concat(),
    ));
    let (code, err, rows) =
        stream_gauges(&dir, &links, &["--format", "sylvac", "--duration", "3.5"]);
    assert_eq!(code, 0, "{err}");
    assert!(rows.is_empty(), "no mixed sample: {rows:?}");
    let logs = dir.path().join("logs");
    let errors_log = logs_in(&logs)[0].with_extension("errors.log");
    let errors = std::fs::read_to_string(errors_log).unwrap();
    let refused: Vec<&str> = errors.lines().filter(|l| l.contains("ms apart")).collect();
    assert!(refused.len() >= 3, "{errors}");
    assert!(
        refused
            .iter()
            .all(|l| l.contains("more than --max-skew-ms 100: not mixed")),
        "{errors}"
    );
    // The same gauges with room for their spread make samples.
    let (code, err, rows) = stream_gauges(
        &dir,
        &links,
        &[
            "--format",
            "sylvac",
            "--max-skew-ms",
            "450",
            "--samples",
            "3",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(rows.len(), 3, "{err}");
    drop(devices);

    // Gauges at 50 Hz are never more than 20 ms apart: accepted at the default 100 ms.
    let fast: Vec<Device> = links
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let channel = format!("d{}", j + 1);
            device(
                l,
                &["--format", "sylvac", "--channel", &channel, "--rate", "50"],
            )
        })
        .collect();
    let (code, err, rows) = stream_gauges(&dir, &links, &["--format", "sylvac", "--samples", "20"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rows.len(), 20, "{err}");
    drop(fast);
}

#[test]
fn a_plotter_device_sends_every_channel_on_one_port() {
    let dir = TempDir::new("gauges-plotter");
    let link = dir.path().join("arduino");
    let _d = device(&link, &["--format", "plotter", "--rate", "100"]);
    let logs = dir.path().join("logs");
    let (code, _, err) = run_cli(&[
        "stream",
        "--port",
        link.to_str().unwrap(),
        "--format",
        "plotter",
        "--samples",
        "25",
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert_eq!(rows.len(), 25);
    assert!(rows.iter().all(|r| r["status"] == "converged"), "{rows:?}");
}

#[test]
fn gauges_that_send_only_when_asked_are_polled() {
    let dir = TempDir::new("gauges-polled");
    let links = links(&dir);
    let formats = ["mitutoyo", "sylvac", "mitutoyo"];
    let _devices: Vec<Device> = links
        .iter()
        .zip(formats)
        .enumerate()
        .map(|(j, (l, f))| {
            let channel = format!("d{}", j + 1);
            device(l, &["--format", f, "--channel", &channel, "--polled"])
        })
        .collect();
    // Not asked, they say nothing: no sample in a second.
    let sylvac_port = format!("d2={},format=sylvac", links[1].display());
    let silent = run_polled(&dir, &links, &sylvac_port, &["--duration", "1"], "silent");
    assert_eq!(silent.0, 0, "{}", silent.1);
    assert!(silent.2.is_empty(), "{:?}", silent.2);
    // Asked every 20 ms (the sylvac port every 10 ms by its own poll=), every sample comes.
    let own_poll = format!("{sylvac_port},poll=10");
    let polled = run_polled(
        &dir,
        &links,
        &own_poll,
        &["--poll", "20", "--samples", "30"],
        "polled",
    );
    assert_eq!(polled.0, 0, "{}", polled.1);
    assert_eq!(polled.2.len(), 30, "{}", polled.1);
    assert!(
        polled.2.iter().all(|r| r["status"] == "converged"),
        "{:?}",
        polled.2[0]
    );
}

/// `stream` over three mitutoyo gauges, the second given as `second` (with its own
/// options), with `extra`: (exit, stderr, rows).
fn run_polled(
    dir: &TempDir,
    links: &[PathBuf],
    second: &str,
    extra: &[&str],
    name: &str,
) -> (i32, String, Vec<std::collections::HashMap<String, String>>) {
    let ports = [
        format!("d1={}", links[0].display()),
        second.to_string(),
        format!("d3={}", links[2].display()),
    ];
    let mut extra = extra.to_vec();
    extra.extend(["--format", "mitutoyo"]);
    stream_ports(dir, &ports, &extra, name)
}

#[test]
fn wrong_combinations_of_ports_and_formats_are_refused_in_one_line() {
    for (args, says) in [
        (
            vec!["stream", "--port", "/dev/null", "--format", "mitutoyo"],
            "--format mitutoyo sends one reading a line: give a port per channel",
        ),
        (
            vec!["stream", "--port", "d1=/dev/a", "--port", "d2=/dev/b"],
            "no port for d3",
        ),
        (
            vec!["stream", "--port", "/dev/a", "--port", "/dev/b"],
            "give each its channel",
        ),
        (
            vec!["stream", "--port", "/dev/a", "--format", "rs232"],
            "unknown format",
        ),
        (
            vec!["stream", "--port", "/dev/a", "--max-skew-ms", "50"],
            "--max-skew-ms is for a gauge per channel",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a",
                "--port",
                "d2=/b",
                "--port",
                "d3=/c",
                "--max-skew-ms",
                "0",
            ],
            "--max-skew-ms must be from",
        ),
        (
            vec!["stream", "--demo", "--format", "sylvac"],
            "of --port, not of --demo",
        ),
        (
            // The app takes a gauge per channel too, refusing as stream does.
            vec!["--port", "d1=/a", "--port", "d2=/b"],
            "no port for d3: a sample needs every reading",
        ),
        (
            vec!["stream", "--port", "/dev/a", "--poll", "50"],
            "--poll is for a gauge per channel",
        ),
        (
            vec![
                "stream", "--port", "d1=/a", "--port", "d2=/b", "--port", "d3=/c", "--format",
                "mitutoyo", "--poll", "0",
            ],
            "--poll must be a number of ms from 1 to 60000",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a,poll=20",
                "--port",
                "d2=/b",
                "--port",
                "d3=/c",
            ],
            "a csv device sends on its own and has no request to poll it with",
        ),
        (
            vec![
                "stream", "--port", "d1=/a", "--port", "d1=/b", "--port", "d3=/c",
            ],
            "--port d1=/b: d1 has a port already (/a)",
        ),
        (
            vec![
                "stream", "--port", "d1=/a", "--port", "d2=/a", "--port", "d3=/c",
            ],
            "--port d2=/a: /a is the port of d1 already",
        ),
        (
            vec![
                "stream", "--port", "d1=/a", "--port", "d2=/b", "--port", "d7=/c",
            ],
            "--port d7=/c: d7 is not a reading of the profile single-3 (d1, d2, d3)",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a,bits=9",
                "--port",
                "d2=/b",
                "--port",
                "d3=/c",
            ],
            "--port d1=/a,bits=9: bits=9: data bits must be 5, 6, 7 or 8",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a",
                "--port",
                "d2=/b,parity=mark",
                "--port",
                "d3=/c",
            ],
            "parity=mark: parity must be none, even or odd",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a",
                "--port",
                "d2=/b",
                "--port",
                "d3=/c,stop=0",
            ],
            "stop=0: stop bits must be 1 or 2",
        ),
        (
            vec![
                "stream",
                "--port",
                "d1=/a,format=sylvac,request=dtr",
                "--port",
                "d2=/b",
                "--port",
                "d3=/c",
            ],
            "request=dtr drops DTR to ask a Sylvac gauge for a reading",
        ),
        (
            vec!["stream", "--port", "d1=/a", "--data-bits", "4"],
            "--data-bits must be 5, 6, 7 or 8 (got 4)",
        ),
        (
            vec!["stream", "--port", "d1=/a", "--parity", "space"],
            "--parity must be none, even or odd (got space)",
        ),
        (
            vec!["stream", "--port", "d1=/a", "--stop-bits", "3"],
            "--stop-bits must be 1 or 2 (got 3)",
        ),
        (
            // A single port takes the framing options (stream_pty), not a gauge's poll.
            vec!["stream", "--port", "/dev/a", "--poll", "100"],
            "--poll is for a gauge per channel",
        ),
        (
            vec!["stream", "--demo", "--stop-bits", "2"],
            "--stop-bits is of --port, not of --demo",
        ),
        (
            vec!["fake-device", "--polled"],
            "--polled: a csv device sends on its own",
        ),
        (vec!["fake-device", "--format", "sylvac"], "add --channel"),
        (
            vec!["fake-device", "--channel", "d9"],
            "--channel d9: not a reading",
        ),
        (
            vec!["estimate", "--displacements", "1,2,3", "--format", "csv"],
            "unexpected argument '--format'",
        ),
        (
            // The app takes stream's device options (tui_gauges), not for the demo.
            vec!["--demo", "--format", "sylvac"],
            "--format is of --port, not of --demo",
        ),
    ] {
        let (code, out, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// The line a Mitutoyo gauge sends for `mm`.
fn mitutoyo_line(mm: f64) -> String {
    format!("01A{mm:+09.3}\r")
}

#[test]
fn one_gauge_unplugged_and_replugged_loses_no_row_of_the_other_two_and_the_status_says_which() {
    use crate::stream_pty::{Proc, pty_at};
    use std::io::Write;
    let dir = TempDir::new("gauges-replug");
    let links = links(&dir);
    let logs = dir.path().join("logs");
    // Three gauges the test drives: each step every live gauge sends one reading.
    let mut ptys: Vec<Option<_>> = links.iter().map(|l| Some(pty_at(l))).collect();
    let ports: Vec<String> = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!("--port=d{}={}", j + 1, l.display()))
        .collect();
    let (steps, unplugged) = (90, 30..60);
    let samples = steps.to_string();
    let mut args: Vec<&str> = vec!["stream"];
    args.extend(ports.iter().map(String::as_str));
    args.extend(["--format", "mitutoyo", "--samples", &samples]);
    args.extend(["--log-dir", logs.to_str().unwrap()]);
    let mut logger = Proc::start(&args);
    logger.wait_for(": connected", 3);
    let reading = |j: usize, k: usize| [9.17, -4.48, -4.34][j] + [1e-3, 0.0, -1e-3][j] * k as f64;
    for k in 0..steps {
        if k == unplugged.start {
            // d2 unplugged: its device (and the link to it) gone, as a USB gauge's node goes.
            ptys[1] = None;
            std::fs::remove_file(&links[1]).unwrap();
            logger.wait_for("disconnected: d2", 1);
        }
        if k == unplugged.start + 5 {
            logger.wait_for("d2 OUT since", 1);
        }
        if k == unplugged.end {
            ptys[1] = Some(pty_at(&links[1]));
            logger.wait_for(": connected", 4);
        }
        for (j, pty) in ptys.iter_mut().enumerate() {
            if let Some((master, _)) = pty {
                master
                    .write_all(mitutoyo_line(reading(j, k)).as_bytes())
                    .unwrap();
            }
        }
        std::thread::sleep(Duration::from_millis(40));
    }
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);
    let seen = logger.seen.join("\n");
    assert!(seen.contains("d2 live"), "{seen}");
    assert!(
        seen.contains("without the reading of a gauge that was out"),
        "{seen}"
    );

    let rows = read_csv(&logs_in(&logs)[0]);
    assert_eq!(rows.len(), steps, "{seen}");
    // Every reading of d1 and d3 is in the log, once, in order.
    for (k, row) in rows.iter().enumerate() {
        for j in [0, 2] {
            let logged: f64 = row[&format!("d{}", j + 1)].parse().unwrap();
            assert!((logged - reading(j, k)).abs() < 5e-4, "row {k}: {row:?}");
        }
        let t = |name: &str| row[name].parse::<f64>().ok();
        let (t1, t3) = (t("t_d1_s").unwrap(), t("t_d3_s").unwrap());
        assert!((t1 - t3).abs() < 0.1 && t1 <= t("elapsed_s").unwrap() + 1e-3);
    }
    // While d2 was out: its cells empty, the row logged and not estimated, saying why.
    let without: Vec<usize> = (0..steps).filter(|&k| rows[k]["d2"].is_empty()).collect();
    assert!(
        without.first() == Some(&unplugged.start) && without.len() >= unplugged.len(),
        "{without:?}"
    );
    // At most the first step after the replug can still be without it.
    assert!(*without.last().unwrap() <= unplugged.end, "{without:?}");
    for &k in &without {
        let row = &rows[k];
        assert_eq!(row["status"], "not estimated", "{row:?}");
        assert!(row["reason"].contains("no reading of d2"), "{row:?}");
        assert_eq!(row["t_d2_s"], "");
    }
    for (k, row) in rows
        .iter()
        .enumerate()
        .filter(|(k, _)| !without.contains(k))
    {
        assert_eq!(row["status"], "converged", "row {k}: {row:?}");
        assert!(!row["t_d2_s"].is_empty());
    }
}

#[test]
fn each_ports_serial_settings_reach_it_and_a_dtr_request_is_tried() {
    use crate::stream_pty::{Proc, pty_at};
    use std::os::fd::AsRawFd;
    let dir = TempDir::new("gauges-framing");
    let links = links(&dir);
    let ptys: Vec<_> = links.iter().map(|l| pty_at(l)).collect();
    let port = |j: usize, own: &str| format!("--port=d{}={}{own}", j + 1, links[j].display());
    let ports = [
        port(0, ""),
        port(1, ",stop=1"),
        port(2, ",poll=50,request=dtr"),
    ];
    let logs = dir.path().join("logs");
    let mut args = vec!["stream", "--format", "sylvac", "--duration", "2"];
    args.extend(ports.iter().map(String::as_str));
    args.extend(["--log-dir", logs.to_str().unwrap()]);
    let mut logger = Proc::start(&args);
    logger.wait_for(": connected", 2);
    // A pseudo-terminal keeps 8 data bits and no parity whatever it is told; its stop bits
    // are the port's as opened: a Sylvac's 2 by default, 1 where the port says so.
    let stop_bits = |j: usize| {
        let (_, slave) = &ptys[j];
        // SAFETY: tcgetattr on a descriptor the port owns, into a termios of its own.
        let mut t: libc::termios = unsafe { std::mem::zeroed() };
        assert_eq!(unsafe { libc::tcgetattr(slave.as_raw_fd(), &mut t) }, 0);
        if t.c_cflag & libc::CSTOPB != 0 { 2 } else { 1 }
    };
    let opened =
        crate::support::wait_until(Duration::from_secs(10), Duration::from_millis(10), || {
            stop_bits(0) == 2
        });
    assert!(opened, "d1 was not opened with 2 stop bits");
    assert_eq!(stop_bits(1), 1);
    // The DTR request is made: a pseudo-terminal has no modem lines, and says so.
    logger.wait_for("cannot drop DTR to ask for a reading", 1);
    assert!(logger.wait_exit().success(), "{:?}", logger.seen);
}

#[test]
fn the_ports_that_gave_a_sample_are_remembered_and_a_broken_settings_file_is_kept() {
    use crate::support::output;
    let dir = TempDir::new("gauges-remember");
    let links = links(&dir);
    let _devices: Vec<Device> = links
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let channel = format!("d{}", j + 1);
            device(
                l,
                &["--format", "sylvac", "--channel", &channel, "--rate", "50"],
            )
        })
        .collect();
    let config = dir.path().join("config");
    let settings = config.join("cablescope/settings.toml");
    let run = |ports: &[String], name: &str| {
        let mut c = Command::new(BIN);
        c.env("XDG_CONFIG_HOME", &config)
            .args(["stream", "--format", "sylvac", "--samples", "5"])
            .args(ports.iter().map(|p| format!("--port={p}")))
            .arg("--log-dir")
            .arg(dir.path().join(name));
        let out = output(&mut c);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let ports: Vec<String> = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!("d{}={}", j + 1, l.display()))
        .collect();
    // Refused (d1 twice): nothing opened, nothing remembered.
    let twice = [&ports[..], &ports[..1]].concat();
    assert_eq!(run(&twice, "refused").0, Some(2));
    assert!(!settings.exists());
    let (code, err) = run(&ports, "first");
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&settings).unwrap();
    for l in &links {
        assert!(
            text.contains(&format!("path = \"{}\"", l.display())),
            "{text}"
        );
    }
    assert!(
        text.contains("format = \"sylvac\"") && text.contains("baud = 4800"),
        "{text}"
    );
    assert!(
        text.contains("parity = \"even\"") && text.contains("stop_bits = 2"),
        "{text}"
    );

    // An edit that broke it: said in one line, the stream goes on, the file stays as it is.
    let broken = text.replace("baud = 4800", "baud = fast");
    std::fs::write(&settings, &broken).unwrap();
    let (code, err) = run(&ports, "second");
    assert_eq!(code, Some(0), "{err}");
    let said: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("settings.toml"))
        .collect();
    assert_eq!(said.len(), 1, "{err}");
    assert!(said[0].contains("not overwritten"), "{err}");
    assert_eq!(std::fs::read_to_string(&settings).unwrap(), broken);
}
