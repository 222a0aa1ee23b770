//! Issue 22, the second hostile-input sweep: one test per numbered item (item 2 is the
//! estimator's), each reproducing what the issue reports. Every child runs with a bounded
//! address space (2 GiB) and a generous deadline, so a regression fails the test instead of
//! taking the machine's memory or hanging CI.

use crate::support;
use crate::support::{TempDir, s};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use std::io::{Read, Write};
use std::os::unix::process::{CommandExt, ExitStatusExt};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_cablescope");
/// Long enough for any of these runs on a loaded machine; a hang runs into it.
const DEADLINE: Duration = Duration::from_secs(60);

const SINGLE3: &str = include_str!("../../profiles/single-3.toml");
const TWO6: &str = include_str!("../../profiles/two-6.toml");

/// How a child ended.
#[derive(Debug)]
struct Run {
    /// The exit status, None when killed by a signal.
    code: Option<i32>,
    signal: Option<i32>,
    out: String,
    err: String,
    /// Peak resident memory [kB] as last seen in `/proc` (`VmHWM`) before it ended.
    max_rss_kb: i64,
}

impl Run {
    /// Exit 2 with one `cablescope:` line on stderr (returned).
    fn refused(&self) -> &str {
        assert_eq!(self.code, Some(2), "{self:?}");
        let lines: Vec<&str> = self.err.lines().collect();
        assert_eq!(lines.len(), 1, "one line: {self:?}");
        assert!(lines[0].starts_with("cablescope: "), "{self:?}");
        assert!(!self.err.contains("panicked"), "{self:?}");
        lines[0]
    }
}

/// A command of the binary in `dir` (stdin closed unless set), its address space bounded.
fn cmd(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        c.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 2 << 30,
                rlim_max: 2 << 30,
            };
            libc::setrlimit(libc::RLIMIT_AS, &limit);
            Ok(())
        });
    }
    c
}

/// Waits for `child` (killed at the deadline: the test fails), reading its output.
fn finish(mut child: Child) -> Run {
    let mut out_pipe = child.stdout.take();
    let mut err_pipe = child.stderr.take();
    let out_thread = std::thread::spawn(move || {
        let mut s = Vec::new();
        if let Some(p) = out_pipe.as_mut() {
            let _ = p.read_to_end(&mut s);
        }
        s
    });
    let err_thread = std::thread::spawn(move || {
        let mut s = Vec::new();
        if let Some(p) = err_pipe.as_mut() {
            let _ = p.read_to_end(&mut s);
        }
        s
    });
    let pid = child.id() as libc::pid_t;
    let until = Instant::now() + DEADLINE;
    // The high-water mark of the child's own memory (a fork's `ru_maxrss` would count the
    // test process it was forked from).
    let mut hwm_kb = 0;
    let status = loop {
        if let Ok(text) = std::fs::read_to_string(format!("/proc/{pid}/status"))
            && let Some(kb) = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<i64>().ok())
        {
            hwm_kb = hwm_kb.max(kb);
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > until {
            let _ = child.kill();
            let _ = child.wait();
            panic!("still running after {DEADLINE:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Run {
        code: status.code(),
        signal: status.signal(),
        out: String::from_utf8_lossy(&out_thread.join().unwrap()).into_owned(),
        err: String::from_utf8_lossy(&err_thread.join().unwrap()).into_owned(),
        max_rss_kb: hwm_kb,
    }
}

fn run(dir: &Path, args: &[&str]) -> Run {
    finish(cmd(dir, args).spawn().unwrap())
}

/// `count` readings of the model itself with their applied tensions, as a calibration run.
fn runs_csv(profile: &str, count: usize) -> String {
    let robot = Robot::from_profile(&Profile::builtin(profile).unwrap());
    let (m, r) = (robot.sensing.len(), robot.actuating.len());
    let mut text: Vec<String> = (1..=m).map(|j| format!("d{j}")).collect();
    text.extend((1..=r).map(|j| format!("applied_T{j}")));
    let mut csv = text.join(",") + "\n";
    for k in 0..count {
        let mut t = vec![0.0; r];
        t[k % r] = 1.0 + k as f64 * 0.5;
        t[(k + 1) % r] = 0.5 * (k % 3) as f64;
        t[(k + 2) % r] = 0.0;
        let eq = solve_equilibrium(&robot, &t, None, &SolverOptions::default()).unwrap();
        let mut cells: Vec<String> = eq
            .eval
            .sensing_mm()
            .iter()
            .map(|d| format!("{d:.6}"))
            .collect();
        cells.extend(t.iter().map(|x| format!("{x}")));
        csv += &(cells.join(",") + "\n");
    }
    csv
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

/// A session log of `rows` rows written by `stream --demo` in `dir/logs`.
fn demo_log(dir: &Path, rows: usize) -> PathBuf {
    let logs = dir.join("logs");
    let r = run(
        dir,
        &[
            "stream",
            "--demo",
            "--rate",
            "10000",
            "--samples",
            &rows.to_string(),
            "--log-dir",
            s(&logs),
        ],
    );
    assert_eq!(r.code, Some(0), "{r:?}");
    support::logs_in(&logs).pop().expect("a log")
}

// ---- 1: a tiny noise ----

#[test]
fn item_1_a_tiny_noise_is_refused_by_calibrate_and_the_app() {
    let dir = TempDir::new("h1");
    std::fs::write(dir.path().join("runs.csv"), runs_csv("single-3", 8)).unwrap();
    for noise in ["1e-320", "1e-310", "1e-200", "0", "nan", "11"] {
        for args in [
            vec![
                "calibrate",
                "--profile",
                "single-3",
                "--input",
                "runs.csv",
                "--output",
                "cal.toml",
                "--noise-mm",
                noise,
            ],
            vec![
                "estimate",
                "--displacements",
                "9.17,-4.48,-4.34",
                "--noise-mm",
                noise,
            ],
            vec![
                "stream",
                "--demo",
                "--samples",
                "3",
                "--log-dir",
                "logs",
                "--noise-mm",
                noise,
            ],
            vec![
                "replay",
                "runs.csv",
                "--profile",
                "single-3",
                "--headless",
                "--output",
                "r.csv",
                "--noise-mm",
                noise,
            ],
        ] {
            let r = run(dir.path(), &args);
            let line = r.refused();
            assert!(line.contains("--noise-mm"), "{args:?}: {line}");
            assert!(line.len() < 200, "a short number: {line}");
        }
    }
    assert!(!dir.path().join("cal.toml").exists());
    assert!(!dir.path().join("r.csv").exists() && !dir.path().join("logs").exists());

    // The app: the prompt refuses it and says the range; the next estimate works.
    let mut app = support::app("single-3", dir.path());
    for bad in ["1e-320", "1e-310", "1e-200", "1e-5", "20"] {
        if app.focus().is_some() {
            support::press(&mut app, crossterm::event::KeyCode::Esc);
        }
        support::press(&mut app, crossterm::event::KeyCode::Char('n'));
        support::type_text(&mut app, bad);
        support::press(&mut app, crossterm::event::KeyCode::Enter);
        let cablescope::tui::mode::Mode::Noise(prompt) = app.mode() else {
            panic!(
                "{bad}: the prompt stays open with the reason, got {:?}",
                app.mode()
            );
        };
        let why = prompt.error.clone().expect("a reason");
        assert!(why.contains("0.0001") && why.contains("10"), "{bad}: {why}");
        support::press(&mut app, crossterm::event::KeyCode::Esc);
        assert_eq!(app.noise_mm(), None, "{bad}");
    }
    support::press(&mut app, crossterm::event::KeyCode::Tab);
    support::fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    support::press(&mut app, crossterm::event::KeyCode::Esc);
    support::press(&mut app, crossterm::event::KeyCode::Enter);
    assert_eq!(app.log_rows(), 1, "the estimate after the refusals works");
}

// ---- 3: extra readings ----

#[test]
fn item_3_extra_readings_are_refused_not_dropped() {
    let dir = TempDir::new("h3");
    for (profile, d) in [
        ("single-3", "9.17,-4.48,-4.34,77,nan"),
        ("single-3", "9.17,-4.48,-4.34,77"),
        ("single-3", "-3.23,5.62,-1.96,1.81,3.56,-5.21"),
        ("two-6", "-3.23,5.62,-1.96,1.81,3.56,-5.21,1"),
    ] {
        let r = run(
            dir.path(),
            &["estimate", "--profile", profile, "--displacements", d],
        );
        let line = r.refused();
        assert!(line.contains("expected"), "{profile} {d}: {line}");
        assert_eq!(r.out, "", "nothing estimated: {d}");
    }
    // The library's correction keeps every value it is given.
    let units = cablescope::session::Units::for_profile(&Profile::default_builtin());
    assert_eq!(units.correct(&[1.0, 2.0, 3.0, 4.0]).len(), 4);
    assert_eq!(units.displacements(&[1.0, 2.0, 3.0, 4.0, 5.0]).len(), 5);
}

// ---- 4: profile size ----

/// A profile of `disks` disks with segments of the given cable counts and `sensing` cables.
fn sized(disks: usize, segments: &[usize], sensing: usize, radius: f64) -> String {
    let mut t = SINGLE3
        .split("[[actuating]]")
        .next()
        .unwrap()
        .replace("count = 8", &format!("count = {disks}"));
    if disks > 24 {
        t = t.replace("spacing_mm = 30.0", "spacing_mm = 5.0");
    }
    let total: usize = segments.iter().sum();
    let mut k = 0;
    for (g, &count) in segments.iter().enumerate() {
        let end = disks * (g + 1) / segments.len();
        for _ in 0..count {
            let angle = 360.0 * k as f64 / total as f64;
            t += &format!(
                "[[actuating]]\nradius_mm = {radius}\nangle_deg = {angle}\nend_disk = {end}\n"
            );
            k += 1;
        }
    }
    for c in 0..sensing {
        let angle = 360.0 * c as f64 / sensing as f64;
        t += &format!(
            "[[sensing]]\nradius_mm = {}\nangle_deg = {angle}\nend_disk = {disks}\n",
            radius * 0.6
        );
    }
    t
}

#[test]
fn item_4_profiles_too_large_to_estimate_are_refused_at_load() {
    let dir = TempDir::new("h4");
    for (what, text, key) in [
        (
            "64 cables in one segment",
            sized(8, &[64], 3, 200.0),
            "actuating",
        ),
        (
            "eight segments of two",
            sized(8, &[2; 8], 3, 12.5),
            "actuating",
        ),
        (
            "1000 cables at 200 mm",
            sized(8, &[500, 500], 3, 200.0),
            "actuating",
        ),
        (
            "1000 sensing cables",
            sized(8, &[3], 1000, 300.0),
            "sensing",
        ),
        (
            "two segments of five",
            sized(8, &[5, 5], 3, 12.5),
            "actuating",
        ),
        (
            "segments of four and two",
            sized(16, &[4, 2], 3, 12.5),
            "actuating",
        ),
        (
            "segments of two and four",
            sized(16, &[2, 4], 3, 12.5),
            "actuating",
        ),
        (
            "three segments of three at 13 disks",
            sized(13, &[3, 3, 3], 9, 12.5),
            "disks.count",
        ),
        (
            "four segments of two",
            sized(8, &[2; 4], 3, 12.5),
            "actuating",
        ),
    ] {
        let err = Profile::from_toml_str(&text, "big.toml").expect_err(what);
        assert!(err.to_string().contains(key), "{what}: {err}");
        let path = dir.path().join("big.toml");
        std::fs::write(&path, &text).unwrap();
        let r = run(
            dir.path(),
            &["simulate", "--profile", s(&path), "--tensions", "1,0,0"],
        );
        assert!(r.refused().contains(key), "{what}: {r:?}");
    }
    for (what, text) in [
        ("two-6's cables at 64 disks", sized(64, &[3, 3], 6, 12.5)),
        ("single-4's cables at 24 disks", sized(24, &[4], 4, 12.5)),
        (
            "three segments of two at 32 disks",
            sized(32, &[2, 2, 2], 6, 12.5),
        ),
    ] {
        let err = Profile::from_toml_str(&text, "big.toml").expect_err(what);
        assert_eq!(err.key(), Some("disks.count"), "{what}: {err}");
    }
    // The largest profiles that load estimate the model's own displacements.
    for (disks, segments, sensing) in [
        (16, &[4][..], 12),
        (64, &[3][..], 12),
        (21, &[3, 3][..], 12),
        (24, &[2, 2, 2][..], 12),
        (32, &[3, 2][..], 12),
        (48, &[2, 2][..], 12),
    ] {
        let text = sized(disks, segments, sensing, 12.5);
        let p = Profile::from_toml_str(&text, "largest").unwrap();
        let robot = Robot::from_profile(&p);
        let mut t = vec![0.0; robot.actuating.len()];
        for seg in &robot.segments {
            t[seg[0]] = 1.0;
        }
        let eq = solve_equilibrium(&robot, &t, None, &SolverOptions::default()).unwrap();
        let est = cablescope::estimate::Estimator::new(robot, Default::default()).unwrap();
        let e = est
            .estimate(
                &eq.eval.sensing_mm(),
                &cablescope::estimate::SlackChoice::Auto,
                None,
            )
            .unwrap();
        assert!(e.converged(), "{disks} {segments:?}: {:?}", e.quality);
    }
}

// ---- 5: plot ranges ----

#[test]
fn item_5_plot_ranges_must_be_finite_numbers() {
    let dir = TempDir::new("h5");
    let log = demo_log(dir.path(), 20);
    for (flag, value) in [
        ("--from", "nan"),
        ("--to", "nan"),
        ("--from", "inf"),
        ("--from", "1e309"),
        ("--to", "-inf"),
        ("--to", "1e300"),
        ("--from", "-1e300"),
    ] {
        let out = dir.path().join("figs");
        let r = run(
            dir.path(),
            &["plot", s(&log), "--output", s(&out), flag, value],
        );
        let line = r.refused();
        assert!(line.contains(flag), "{flag} {value}: {line}");
    }
}

// ---- 6: output that cannot be written ----

/// Runs `args` with stdout (or stderr) to `/dev/full`.
fn to_full(dir: &Path, args: &[&str], stderr: bool) -> Run {
    let mut c = cmd(dir, args);
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    if stderr {
        c.stderr(full);
    } else {
        c.stdout(full);
    }
    finish(c.spawn().unwrap())
}

/// Runs `args` with stdout a pipe whose reader is gone (what `| head -c 100` leaves).
fn to_closed_pipe(dir: &Path, args: &[&str]) -> Run {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut c = cmd(dir, args);
    c.stdout(writer);
    finish(c.spawn().unwrap())
}

#[test]
fn item_6_output_that_cannot_be_written_is_one_line_or_a_quiet_end() {
    let dir = TempDir::new("h6");
    let log = demo_log(dir.path(), 5);
    std::fs::write(dir.path().join("runs.csv"), runs_csv("single-3", 8)).unwrap();
    std::fs::write(dir.path().join("in.csv"), "d1,d2,d3\n9.17,-4.48,-4.34\n").unwrap();
    let commands: Vec<Vec<&str>> = vec![
        vec!["simulate", "--tensions", "5,0,0"],
        vec!["simulate", "--tensions", "5,0,0", "--json"],
        vec!["estimate", "--displacements", "9.17,-4.48,-4.34", "--json"],
        vec!["estimate", "--displacements", "9.17,-4.48,-4.34"],
        vec![
            "estimate",
            "--profile",
            "single-3",
            "--input",
            "in.csv",
            "--output",
            "o1.csv",
            "--force",
        ],
        vec![
            "replay",
            s(&log),
            "--headless",
            "--output",
            "o2.csv",
            "--force",
        ],
        vec![
            "calibrate",
            "--profile",
            "single-3",
            "--input",
            "runs.csv",
            "--output",
            "c.toml",
            "--force",
        ],
        vec!["plot", s(&log), "--output", "figs", "--force"],
        vec!["fake-device", "--lines", "1"],
    ];
    for args in &commands {
        let r = to_full(dir.path(), args, false);
        let line = r.refused();
        assert!(
            line.contains("stdout") || line.contains("output"),
            "{args:?}: {line}"
        );
        let r = to_closed_pipe(dir.path(), args);
        assert_eq!(
            r.code,
            Some(0),
            "a closed pipe ends quietly: {args:?}: {r:?}"
        );
        assert_eq!(r.err, "", "{args:?}");
    }
    // stderr full: the refusal cannot be said, the status still says it.
    let r = to_full(dir.path(), &["simulate", "--tensions", "-1,0,0"], true);
    assert_eq!((r.code, r.signal), (Some(2), None), "{r:?}");
    let r = to_full(dir.path(), &["estimate", "--bogus"], true);
    assert_eq!((r.code, r.signal), (Some(2), None), "{r:?}");
    // A JSON estimate cut off by a reader that stops (`| head -c 100`).
    let mut child = cmd(
        dir.path(),
        &["estimate", "--displacements", "9.17,-4.48,-4.34", "--json"],
    )
    .spawn()
    .unwrap();
    let mut first = [0u8; 100];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let r = finish(child);
    assert_eq!(r.code, Some(0), "{r:?}");
    assert!(!r.err.contains("panicked"), "{r:?}");
}

// ---- 7: lines without an end ----

#[test]
fn item_7_a_line_without_a_newline_is_never_held_whole() {
    let dir = TempDir::new("h7");
    let log = demo_log(dir.path(), 20);
    // A crash tail: 64 MB of NULs and no line end.
    let mut f = std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let zeros = vec![0u8; 1 << 20];
    for _ in 0..64 {
        f.write_all(&zeros).unwrap();
    }
    drop(f);
    for args in [
        vec!["estimate", "--input", s(&log), "--output", "b.csv"],
        vec!["replay", s(&log), "--headless", "--output", "r.csv"],
        vec!["plot", s(&log), "--output", "figs"],
    ] {
        let r = run(dir.path(), &args);
        assert!(r.code == Some(0) || r.code == Some(2), "{args:?}: {r:?}");
        assert!(!r.err.contains("panicked"), "{args:?}: {r:?}");
        assert!(
            r.max_rss_kb < 48 * 1024,
            "{args:?}: {} kB for a 64 MB line",
            r.max_rss_kb
        );
    }
    // The batch kept the 20 rows and reported the tail as one bad line.
    let rows = support::read_csv(&dir.path().join("b.csv"));
    assert_eq!(rows.len(), 21, "20 rows and the tail");
    assert_eq!(rows.iter().filter(|r| r["status"] == "refused").count(), 1);
    for special in ["/dev/zero", "/dev/full", "/dev/urandom"] {
        for args in [
            vec![
                "estimate",
                "--profile",
                "single-3",
                "--input",
                special,
                "--output",
                "x.csv",
            ],
            vec![
                "replay",
                special,
                "--profile",
                "single-3",
                "--headless",
                "--output",
                "y.csv",
            ],
            vec![
                "plot",
                special,
                "--profile",
                "single-3",
                "--output",
                "figs2",
            ],
            vec![
                "calibrate",
                "--profile",
                "single-3",
                "--input",
                special,
                "--output",
                "c.toml",
            ],
        ] {
            let r = run(dir.path(), &args);
            let line = r.refused();
            assert!(line.contains(special), "{args:?}: {line}");
        }
    }
}

// ---- 8: signals ----

#[test]
fn item_8_a_signal_removes_the_temporary_file_and_keeps_the_earlier_output() {
    let dir = TempDir::new("h8");
    let mut input = String::from("d1,d2,d3\n");
    for k in 0..100_000 {
        input += if k % 2 == 0 {
            "9.17,-4.48,-4.34\n"
        } else {
            "4.32,6.94,-9.29\n"
        };
    }
    std::fs::write(dir.path().join("in.csv"), &input).unwrap();
    for (k, sig) in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP]
        .into_iter()
        .enumerate()
    {
        for replay in [false, true] {
            let out = dir.path().join(format!("out{k}{replay}.csv"));
            std::fs::write(&out, "earlier output\n").unwrap();
            let args: Vec<&str> = if replay {
                vec![
                    "replay",
                    "in.csv",
                    "--profile",
                    "single-3",
                    "--headless",
                    "--output",
                    s(&out),
                    "--force",
                ]
            } else {
                vec![
                    "estimate",
                    "--profile",
                    "single-3",
                    "--input",
                    "in.csv",
                    "--output",
                    s(&out),
                    "--force",
                ]
            };
            let child = cmd(dir.path(), &args).spawn().unwrap();
            let temp = dir.path().join(format!(
                ".{}.{}.cablescope-tmp",
                out.file_name().unwrap().to_str().unwrap(),
                child.id()
            ));
            let until = Instant::now() + DEADLINE;
            while std::fs::metadata(&temp).map_or(true, |m| m.len() == 0) {
                assert!(Instant::now() < until, "no temporary file {temp:?}");
                std::thread::sleep(Duration::from_millis(2));
            }
            // SAFETY: signals our own child.
            unsafe { libc::kill(child.id() as i32, sig) };
            let r = finish(child);
            assert!(r.code != Some(0), "stopped by the signal: {r:?}");
            assert!(!temp.exists(), "signal {sig}: the temporary file is left");
            assert_eq!(std::fs::read_to_string(&out).unwrap(), "earlier output\n");
        }
    }
    let leftovers: Vec<String> = dir
        .files()
        .into_iter()
        .filter(|f| f.ends_with(".cablescope-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // A stream's log is closed whole on SIGHUP: exit 0 and the final line.
    let logs = dir.path().join("logs");
    let child = cmd(dir.path(), &["stream", "--demo", "--log-dir", s(&logs)])
        .spawn()
        .unwrap();
    let until = Instant::now() + DEADLINE;
    while support::logs_in(&logs)
        .first()
        .is_none_or(|l| std::fs::read_to_string(l).unwrap().lines().count() < 3)
    {
        assert!(Instant::now() < until, "no rows logged");
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: signals our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGHUP) };
    let r = finish(child);
    assert_eq!(r.code, Some(0), "{r:?}");
    assert!(r.err.contains(" rows ("), "{r:?}");
}

// ---- 9: an invalid --slack ----

#[test]
fn item_9_an_invalid_slack_is_refused_before_any_row_and_keeps_the_output() {
    let dir = TempDir::new("h9");
    let mut input = String::from("d1,d2,d3\n");
    for _ in 0..200 {
        input += "9.17,-4.48,-4.34\n";
    }
    std::fs::write(dir.path().join("in.csv"), &input).unwrap();
    std::fs::write(dir.path().join("out.csv"), "earlier\n").unwrap();
    for slack in ["9", "1,2", "0"] {
        let r = run(
            dir.path(),
            &[
                "estimate",
                "--profile",
                "single-3",
                "--input",
                "in.csv",
                "--output",
                "out.csv",
                "--slack",
                slack,
                "--force",
            ],
        );
        assert!(r.refused().contains("slack"), "{slack}: {r:?}");
        assert_eq!(
            std::fs::read_to_string(dir.path().join("out.csv")).unwrap(),
            "earlier\n"
        );
        let r = run(
            dir.path(),
            &[
                "estimate",
                "--displacements",
                "9.17,-4.48,-4.34",
                "--slack",
                slack,
            ],
        );
        assert!(r.refused().contains("slack"), "{slack}: {r:?}");
    }
    assert!(
        dir.files().iter().all(|f| !f.ends_with(".cablescope-tmp")),
        "{:?}",
        dir.files()
    );
}

// ---- 10: line breaks and escapes in names ----

#[test]
fn item_10_names_with_line_breaks_or_escapes_never_break_a_log_or_a_terminal() {
    let dir = TempDir::new("h10");
    for name in [
        "two\nlines",
        "esc\u{1b}[2J",
        "bell\u{7}",
        "c1\u{9b}31m",
        "tab\there",
    ] {
        let toml_text = SINGLE3.replacen(
            "name = \"single-3\"",
            &format!("name = \"{}\"", toml_escape(name)),
            1,
        );
        let err = Profile::from_toml_str(&toml_text, "p.toml").expect_err(name);
        assert_eq!(err.key(), Some("name"), "{name:?}: {err}");
        let path = dir.path().join("p.toml");
        std::fs::write(&path, &toml_text).unwrap();
        let r = run(
            dir.path(),
            &["simulate", "--profile", s(&path), "--tensions", "1,0,0"],
        );
        let line = r.refused();
        assert!(!line.chars().any(|c| c.is_control()), "{line:?}");
    }
    // A path with an escape sequence in an error message is shown escaped.
    let r = run(
        dir.path(),
        &[
            "simulate",
            "--profile",
            "/tmp/\u{1b}[2Jx.toml",
            "--tensions",
            "1,0,0",
        ],
    );
    let line = r.refused();
    assert!(!line.chars().any(|c| c.is_control()), "{line:?}");
    assert!(line.contains("\\x1b[2J"), "{line:?}");

    // A port path with a line break and an escape in a log: written on one line, read back
    // row for row.
    let profile = Profile::default_builtin();
    let columns = cablescope::session::Columns::for_profile(&profile);
    let t0 = time::OffsetDateTime::from_unix_timestamp(support::START_UNIX_S).unwrap();
    let mut log = cablescope::session::SessionLog::create(dir.path(), t0, &profile).unwrap();
    let rows: Vec<cablescope::session::LogRow> = (0..3)
        .map(|k| {
            cablescope::session::LogRow::not_estimated(
                cablescope::session::RowMeta {
                    timestamp: t0,
                    elapsed_s: k as f64,
                    device_t_s: None,
                    slack_mode: Default::default(),
                    source: "/dev/serial/by-id/usb\nport\r\u{1b}[2J".into(),
                    profile: profile.name.clone(),
                    note: format!("note\u{1b}]0;title\u{7} {k}"),
                    measured_mm: vec![9.17, -4.48, -4.34],
                    applied_n: vec![None; columns.actuating],
                    model_error_mm: vec![],
                },
                "test",
            )
        })
        .collect();
    log.append_all(&rows).unwrap();
    let bytes = std::fs::read(log.path()).unwrap();
    assert_eq!(
        bytes.iter().filter(|&&b| b == b'\n').count(),
        4,
        "header and 3 rows"
    );
    assert!(
        !bytes.iter().any(|&b| b == 0x1b || b == b'\r' || b == 7),
        "no control bytes"
    );
    let out = dir.path().join("again.csv");
    let r = run(
        dir.path(),
        &["replay", s(log.path()), "--headless", "--output", s(&out)],
    );
    assert_eq!(r.code, Some(0), "{r:?}");
    let again = support::read_csv(&out);
    assert_eq!(again.len(), 3, "row for row");
    assert!(again.iter().all(|r| r["status"] != "refused"), "{again:?}");
    assert!(
        again[0]["source"].contains("\\x0a"),
        "{:?}",
        again[0]["source"]
    );
}

fn toml_escape(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                format!("\\u{:04X}", c as u32)
            } else {
                c.to_string()
            }
        })
        .collect()
}

// ---- 11: the errors log ----

#[test]
fn item_11_the_errors_log_escapes_the_message_too() {
    let dir = TempDir::new("h11");
    let csv = dir.path().join("session-x.csv");
    let mut log = cablescope::session::ErrorsLog::create(&csv).unwrap();
    let line = b"9.17,-4.48,-4.34\x1b[2J";
    let error = cablescope::stream::protocol::parse_line(line, 3).unwrap_err();
    log.write(
        time::OffsetDateTime::UNIX_EPOCH,
        3,
        &error.to_string(),
        line,
    )
    .unwrap();
    let written = std::fs::read(log.path()).unwrap();
    assert!(
        !written.contains(&0x1b),
        "{:?}",
        String::from_utf8_lossy(&written)
    );
    let text = String::from_utf8(written).unwrap();
    assert!(text.contains("field 3: '-4.34\\x1b[2J'"), "{text}");
    assert!(text.ends_with("\"9.17,-4.48,-4.34\\x1b[2J\"\n"), "{text}");
}

// ---- 12: nonsense accepted ----

#[test]
fn item_12_nonsense_numbers_are_refused_with_their_key() {
    let dir = TempDir::new("h12");
    // plot: NaN and inf cells, like `abc`.
    let log = demo_log(dir.path(), 10);
    let text = std::fs::read_to_string(&log).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let t1 = header.iter().position(|h| *h == "T1").unwrap();
    for bad in ["NaN", "inf", "-inf", "1e999"] {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
        cells[t1] = bad.to_string();
        lines[3] = cells.join(",");
        let bad_log = dir.path().join("logs").join("bad.csv");
        std::fs::write(&bad_log, lines.join("\n") + "\n").unwrap();
        std::fs::copy(
            cablescope::session::profile_beside(&log),
            cablescope::session::profile_beside(&bad_log),
        )
        .unwrap();
        let r = run(
            dir.path(),
            &["plot", s(&bad_log), "--output", "figs", "--force"],
        );
        let line = r.refused();
        assert!(
            line.contains("line 4") && line.contains("T1"),
            "{bad}: {line}"
        );
    }
    // calibrate: rows with 1e6 N applied (a load in another unit) are refused, naming the
    // row, not calibrated into a profile pulled to its bounds.
    let runs = runs_csv("single-3", 6).replacen(",1.5,", ",1000000,", 1);
    assert!(runs.contains("1000000"), "{runs}");
    let input = dir.path().join("huge.csv");
    std::fs::write(&input, runs).unwrap();
    let r = run(
        dir.path(),
        &[
            "calibrate",
            "--profile",
            "single-3",
            "--input",
            s(&input),
            "--output",
            "huge.toml",
        ],
    );
    let line = r.refused();
    assert!(
        line.contains("row") && line.contains("1000000 N is beyond 10 times"),
        "{line}"
    );
    assert!(!dir.path().join("huge.toml").exists());
    // Profiles: gravity of four components, gains and offsets far out.
    let four = SINGLE3.replace(
        "gravity_mps2 = [-9.81, 0.0, 0.0]",
        "gravity_mps2 = [-9.81, 0.0, 0.0, 5.0]",
    );
    assert!(four.contains("5.0]"));
    let err = Profile::from_toml_str(&four, "p.toml").unwrap_err();
    assert!(err.to_string().contains("gravity_mps2"), "{err}");
    let two = SINGLE3.replace(
        "gravity_mps2 = [-9.81, 0.0, 0.0]",
        "gravity_mps2 = [-9.81, 0.0]",
    );
    let err = Profile::from_toml_str(&two, "p.toml").unwrap_err();
    assert!(err.to_string().contains("gravity_mps2"), "{err}");
    for (key, value) in [
        ("gain", "1e300"),
        ("gain", "-1e300"),
        ("gain", "1e-300"),
        ("offset_mm", "1e300"),
        ("offset_mm", "-1e300"),
        ("offset_mm", "1e-300"),
    ] {
        let text = SINGLE3.replacen("[[sensing]]", &format!("[[sensing]]\n{key} = {value}"), 1);
        let loaded = Profile::from_toml_str(&text, "p.toml");
        if key == "offset_mm" && value == "1e-300" {
            // A tiny offset is harmless.
            assert!(loaded.is_ok(), "{key} {value}: {loaded:?}");
            continue;
        }
        let err = loaded.expect_err(value);
        assert!(err.to_string().contains(key), "{key} {value}: {err}");
        assert!(err.to_string().len() < 200, "a short number: {err}");
    }
    // A device time far out is a bad line, not a 301-digit cell.
    let err = cablescope::stream::protocol::parse_line(b"t=1e300 d1=1 d2=2 d3=3", 3).unwrap_err();
    assert!(err.to_string().contains('t'), "{err}");
    assert!(cablescope::stream::protocol::parse_line(b"t=12.5 d1=1 d2=2 d3=3", 3).is_ok());
    let err = cablescope::stream::protocol::parse_line(b"1e300,2,3", 3).unwrap_err();
    assert!(err.to_string().len() < 200, "{err}");
    let _ = TWO6;
}

// ---- 13: FIFOs ----

#[test]
fn item_13_fifos_are_refused_as_inputs_and_outputs() {
    let dir = TempDir::new("h13");
    let log = demo_log(dir.path(), 5);
    std::fs::write(dir.path().join("runs.csv"), runs_csv("single-3", 8)).unwrap();
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    let fifo_svg = dir.path().join("fifo.svg");
    mkfifo(&fifo_svg);
    let f = s(&fifo);
    for args in [
        vec![
            "estimate",
            "--profile",
            "single-3",
            "--input",
            f,
            "--output",
            "o.csv",
        ],
        vec!["estimate", "--input", s(&log), "--output", f, "--force"],
        vec![
            "replay",
            f,
            "--profile",
            "single-3",
            "--headless",
            "--output",
            "o.csv",
        ],
        vec!["replay", s(&log), "--headless", "--output", f, "--force"],
        vec![
            "calibrate",
            "--profile",
            "single-3",
            "--input",
            f,
            "--output",
            "c.toml",
        ],
        vec![
            "calibrate",
            "--profile",
            "single-3",
            "--input",
            "runs.csv",
            "--output",
            f,
            "--force",
        ],
        vec!["plot", f, "--profile", "single-3", "--output", "figs"],
        vec!["plot", s(&log), "--output", s(&fifo_svg), "--force"],
    ] {
        let r = run(dir.path(), &args);
        let line = r.refused();
        assert!(line.contains("fifo"), "{args:?}: {line}");
    }
}

// ---- 14: CR-only line ends ----

#[test]
fn item_14_cr_only_line_ends_end_lines() {
    let mut framer = cablescope::stream::protocol::LineFramer::new();
    let mut lines = Vec::new();
    let stream: Vec<u8> = (0..1000)
        .flat_map(|k| format!("t={k} d1=9.17 d2=-4.48 d3=-4.34\r").into_bytes())
        .collect();
    framer.feed(&stream, |f| lines.push(f));
    assert_eq!(lines.len(), 1000, "one line per CR");
    for f in &lines {
        let cablescope::stream::protocol::Frame::Line(l) = f else {
            panic!("{f:?}");
        };
        assert!(cablescope::stream::protocol::parse_line(l, 3).is_ok());
    }
    // CR LF is one end of line, also split between two reads.
    let mut lines = Vec::new();
    framer.feed(b"1,2,3\r", |f| lines.push(f));
    framer.feed(b"\n4,5,6\r\n", |f| lines.push(f));
    assert_eq!(lines.len(), 2, "{lines:?}");

    // A batch input with CR-only line ends is read row for row.
    let dir = TempDir::new("h14");
    let mut input = String::from("d1,d2,d3\r");
    for _ in 0..1000 {
        input += "9.17,-4.48,-4.34\r";
    }
    std::fs::write(dir.path().join("in.csv"), &input).unwrap();
    let r = run(
        dir.path(),
        &[
            "estimate",
            "--profile",
            "single-3",
            "--input",
            "in.csv",
            "--output",
            "o.csv",
        ],
    );
    assert_eq!(r.code, Some(0), "{r:?}");
    let rows = support::read_csv(&dir.path().join("o.csv"));
    assert_eq!(rows.len(), 1000);
    assert!(rows.iter().all(|r| r["status"] != "refused"));
}
