//! Issue 9: output files are never destroyed or left half-written; growing logs hold only
//! whole rows; `fake-device --link` replaces only its own link; a file's robot is known.

use crate::support::{
    self, TempDir, batch, demo_log, file_names, logs_in, one_line, run_cli, s, wait_child,
};
use std::time::{Duration, Instant};

/// Three single-3 readings (the reference case of the README and two more).
const SINGLE3_INPUT: &str = "profile,note,d1,d2,d3\n\
single-3,first,9.17,-4.48,-4.34\n\
single-3,,4.32,6.94,-9.29\n\
single-3,,0.5,0.2,-0.6\n";

#[test]
fn batch_output_onto_its_input_is_refused_and_the_input_kept() {
    let dir = TempDir::new("int-same");
    let a = dir.path().join("a.csv");
    std::fs::write(&a, SINGLE3_INPUT).unwrap();
    for extra in [&[][..], &["--force"][..]] {
        let mut args = vec![
            "estimate",
            "--profile",
            "single-3",
            "--input",
            s(&a),
            "--output",
            s(&a),
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = run_cli(&args);
        assert_eq!(code, 2, "{err}");
        let line = one_line(&err);
        assert!(line.contains("a.csv") && line.contains("input"), "{line}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), SINGLE3_INPUT);
    }
    // A hard link is the same file under another name: refused even with --force.
    let b = dir.path().join("b.csv");
    std::fs::hard_link(&a, &b).unwrap();
    let (code, _, err) = run_cli(&[
        "estimate",
        "--profile",
        "single-3",
        "--input",
        s(&a),
        "--output",
        s(&b),
        "--force",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("b.csv"), "{err}");
    assert_eq!(std::fs::read_to_string(&a).unwrap(), SINGLE3_INPUT);
}

#[test]
fn an_existing_output_is_kept_unless_force() {
    let dir = TempDir::new("int-force");
    let a = dir.path().join("a.csv");
    let out = dir.path().join("out.csv");
    std::fs::write(&a, SINGLE3_INPUT).unwrap();
    std::fs::write(&out, "precious\n").unwrap();
    let args = [
        "estimate",
        "--profile",
        "single-3",
        "--input",
        s(&a),
        "--output",
        s(&out),
    ];
    let (code, _, err) = run_cli(&args);
    assert_eq!(code, 2, "{err}");
    let line = one_line(&err);
    assert!(
        line.contains("out.csv") && line.contains("--force"),
        "{line}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious\n");

    let mut forced = args.to_vec();
    forced.push("--force");
    let (code, _, err) = run_cli(&forced);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 4, "{text}");
    assert!(text.starts_with("timestamp,"), "{text}");
    // Nothing but the input, the output and the output's profile copy.
    assert_eq!(
        file_names(dir.path()),
        ["a.csv", "out.csv", "out.profile.toml"]
    );
}

#[test]
fn a_failed_batch_leaves_no_output_file() {
    let dir = TempDir::new("int-failed");
    let a = dir.path().join("a.csv");
    std::fs::write(&a, "x,y\n1,2\n").unwrap();
    let out = dir.path().join("out.csv");
    let (code, _, err) = batch(&a, &out);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("d1"), "{err}");
    assert_eq!(
        file_names(dir.path()),
        ["a.csv"],
        "no output, no temporary file"
    );
}

#[test]
fn an_unwritable_output_is_named() {
    let dir = TempDir::new("int-full");
    let a = dir.path().join("a.csv");
    std::fs::write(&a, SINGLE3_INPUT).unwrap();
    let (code, _, err) = run_cli(&[
        "estimate",
        "--profile",
        "single-3",
        "--input",
        s(&a),
        "--output",
        "/dev/full",
        "--force",
    ]);
    assert_eq!(code, 2, "{err}");
    let line = one_line(&err);
    assert!(line.contains("/dev/full"), "{line}");
    assert!(
        !line.contains("a.csv"),
        "names the output, not the input: {line}"
    );
    let missing = dir.path().join("no-such-folder").join("o.csv");
    let (code, _, err) = batch(&a, &missing);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("no-such-folder"), "{err}");
}

#[test]
fn replay_output_is_refused_over_files_and_writes_the_profile_copy() {
    let dir = TempDir::new("int-replay");
    let log = demo_log(dir.path(), "two-6", 5);
    let out = dir.path().join("re.csv");
    std::fs::write(&out, "precious\n").unwrap();
    let (code, _, err) = run_cli(&["replay", s(&log), "--headless", "--output", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("re.csv"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious\n");
    let (code, _, err) = run_cli(&["replay", s(&log), "--headless", "--output", s(&log)]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("input"), "{err}");

    std::fs::remove_file(&out).unwrap();
    let (code, _, err) = run_cli(&["replay", s(&log), "--headless", "--output", s(&out)]);
    assert_eq!(code, 0, "{err}");
    let copy = dir.path().join("re.profile.toml");
    let original = cablescope::session::profile_beside(&log);
    assert_eq!(
        std::fs::read(&copy).unwrap(),
        std::fs::read(&original).unwrap(),
        "the replay's profile copy is the log's"
    );
    // The replay of the replay knows its robot from that copy.
    let again = dir.path().join("re2.csv");
    let (code, _, err) = run_cli(&["replay", s(&out), "--headless", "--output", s(&again)]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn the_profile_copy_is_the_profile_file_as_read() {
    let dir = TempDir::new("int-copy");
    let profile = dir.path().join("bench.toml");
    let text = include_str!("../../profiles/single-3.toml").replace("single-3", "bench-a");
    assert!(text.contains("5.743e-14  # I_xx"));
    std::fs::write(&profile, &text).unwrap();
    let logs = dir.path().join("logs");
    let log = demo_log(&logs, s(&profile), 3);
    let copy = cablescope::session::profile_beside(&log);
    assert_eq!(std::fs::read_to_string(copy).unwrap(), text);
}

#[test]
fn a_file_without_its_robot_is_refused_naming_the_profile_to_add() {
    let dir = TempDir::new("int-robot");
    let log = demo_log(dir.path(), "two-6", 5);
    std::fs::remove_file(cablescope::session::profile_beside(&log)).unwrap();
    let out = dir.path().join("re.csv");
    let (code, _, err) = run_cli(&["replay", s(&log), "--headless", "--output", s(&out)]);
    assert_eq!(code, 2, "{err}");
    let line = one_line(&err);
    assert!(line.contains("--profile two-6"), "{line}");
    assert!(!out.exists());
    let (code, _, err) = run_cli(&["estimate", "--input", s(&log), "--output", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("--profile two-6"), "{err}");
    assert!(!out.exists());

    // The wrong robot: both counts in the message.
    for args in [
        vec![
            "replay",
            s(&log),
            "--headless",
            "--output",
            s(&out),
            "--profile",
            "single-3",
        ],
        vec![
            "estimate",
            "--input",
            s(&log),
            "--output",
            s(&out),
            "--profile",
            "single-3",
        ],
    ] {
        let (code, _, err) = run_cli(&args);
        assert_eq!(code, 2, "{err}");
        let line = one_line(&err);
        assert!(line.contains('6') && line.contains('3'), "{line}");
        assert!(
            line.contains("two-6") && line.contains("single-3"),
            "{line}"
        );
        assert!(!out.exists());
    }
    // The right one, named: it runs.
    let (code, _, err) = run_cli(&[
        "replay",
        s(&log),
        "--headless",
        "--output",
        s(&out),
        "--profile",
        "two-6",
    ]);
    assert_eq!(code, 0, "{err}");

    // A plain file with no profile column and none beside it.
    let plain = dir.path().join("plain.csv");
    std::fs::write(&plain, "d1,d2,d3\n9.17,-4.48,-4.34\n").unwrap();
    let out2 = dir.path().join("o2.csv");
    let (code, _, err) = run_cli(&["estimate", "--input", s(&plain), "--output", s(&out2)]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("--profile"), "{err}");
}

#[test]
fn fake_device_link_never_replaces_another_file() {
    let dir = TempDir::new("int-link");
    let x = dir.path().join("x.csv");
    std::fs::write(&x, "precious\n").unwrap();
    let tmp = dir.path().join("x.cablescope-tmp");
    std::fs::write(&tmp, "also precious\n").unwrap();
    let (code, _, err) = run_cli(&[
        "fake-device",
        "--link",
        s(&x),
        "--lines",
        "3",
        "--rate",
        "100",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(one_line(&err).contains("x.csv"), "{err}");
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "precious\n");
    assert_eq!(std::fs::read_to_string(&tmp).unwrap(), "also precious\n");

    // A link to something that is not a pseudo-terminal is not ours either.
    let other = dir.path().join("other-link");
    std::os::unix::fs::symlink(&x, &other).unwrap();
    let (code, _, err) = run_cli(&["fake-device", "--link", s(&other), "--lines", "1"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(std::fs::read_link(&other).unwrap(), x);

    // Its own earlier link (left by a killed run, pointing at a pty that is gone) is
    // replaced, and removed at the end.
    let dev = dir.path().join("dev");
    std::os::unix::fs::symlink("/dev/pts/987654", &dev).unwrap();
    let (code, out, err) = run_cli(&[
        "fake-device",
        "--link",
        s(&dev),
        "--lines",
        "2",
        "--rate",
        "100",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("/dev/pts/"), "{out}");
    assert!(std::fs::symlink_metadata(&dev).is_err(), "removed at exit");
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "precious\n");
}

#[test]
fn a_vanished_log_folder_stops_the_stream_with_an_error() {
    let dir = TempDir::new("int-vanish");
    let logs = dir.path().join("logs");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_cablescope"))
        .args([
            "stream",
            "--demo",
            "--rate",
            "500",
            "--duration",
            "20",
            "--log-dir",
            s(&logs),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(10);
    while !logs.is_dir() || std::fs::read_dir(&logs).unwrap().count() == 0 {
        assert!(Instant::now() < until, "no log folder");
        std::thread::sleep(Duration::from_millis(20));
    }
    // The stream is logging when its folder vanishes.
    let logging = support::wait_until(Duration::from_secs(30), Duration::from_millis(20), || {
        logs_in(&logs)
            .first()
            .is_some_and(|csv| support::csv_rows(csv) >= 10)
    });
    assert!(logging, "no rows logged");
    std::fs::remove_dir_all(&logs).unwrap();
    let status = wait_child(
        &mut child,
        Duration::from_secs(10),
        Duration::from_millis(20),
    )
    .expect("still running after 10 s");
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(2), "{err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("cablescope: ") && last.contains("logs"),
        "{err}"
    );
    assert!(
        last.contains("gone") || last.contains("removed"),
        "says what happened: {last}"
    );
}

#[test]
fn an_existing_errors_log_does_not_abort_the_session() {
    let dir = TempDir::new("int-errlog");
    // The errors logs of the next few seconds' sessions exist already.
    let now = time::OffsetDateTime::now_utc();
    for k in 0..6 {
        let stem = cablescope::session::session_stem(now + time::Duration::seconds(k));
        std::fs::write(dir.path().join(format!("{stem}.errors.log")), "old\n").unwrap();
    }
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        "200",
        "--samples",
        "5",
        "--log-dir",
        s(dir.path()),
    ]);
    assert_eq!(code, 0, "{err}");
    let all = file_names(dir.path());
    let csv: Vec<&String> = all.iter().filter(|n| n.ends_with(".csv")).collect();
    let copies = all.iter().filter(|n| n.ends_with(".profile.toml")).count();
    assert_eq!((csv.len(), copies), (1, 1), "no orphan: {all:?}");
    let stem = csv[0].trim_end_matches(".csv");
    assert!(
        !std::fs::read_to_string(dir.path().join(format!("{stem}.errors.log")))
            .is_ok_and(|t| t == "old\n"),
        "the session's own errors log name was free: {all:?}"
    );
    for name in all.iter().filter(|n| n.ends_with(".errors.log")) {
        if !name.starts_with(stem) {
            assert_eq!(
                std::fs::read_to_string(dir.path().join(name)).unwrap(),
                "old\n"
            );
        }
    }
}
