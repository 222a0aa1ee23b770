//! Issue 9: after `kill -9` or a full disk a reader sees only whole rows: batches and 1 kHz
//! headless streams killed 20 times each (at points spread over the run: the kill waits for
//! the output or the log to reach a size, never for a time), and a full disk under the
//! headless stream and the app's session log (a small tmpfs: root only; without root the
//! tests say so, and fail under CI, which runs as root).

use crate::support::{self, BIN, TempDir, fill, logs_in, press, s, wait_child, wait_until};
use crossterm::event::KeyCode;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Far longer than any of these runs takes on a loaded machine: only a hang meets it.
const DEADLINE: Duration = Duration::from_secs(60);

/// Every line of `path` is a whole row: it ends with a newline and parses with the header's
/// column count. Returns the rows (the header not counted).
fn whole_rows(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    if bytes.is_empty() {
        return 0;
    }
    assert_eq!(
        bytes.last(),
        Some(&b'\n'),
        "{}: a torn last row",
        path.display()
    );
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(&bytes[..]);
    let columns = reader.headers().unwrap().len();
    let mut rows = 0;
    for (k, r) in reader.records().enumerate() {
        let r = r.unwrap_or_else(|e| panic!("{}: row {k}: {e}", path.display()));
        assert_eq!(r.len(), columns, "{}: row {k}: {r:?}", path.display());
        rows += 1;
    }
    rows
}

fn kill9(child: &mut Child) {
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGKILL);
    }
    let _ = child.wait();
}

/// Starts the binary with `args`, its output thrown away.
fn start<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Child {
    support::spawn(
        Command::new(BIN)
            .args(args)
            .stderr(Stdio::null())
            .stdout(Stdio::null()),
    )
}

/// Runs the binary with `args` to its end (bounded), its output thrown away.
fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> std::process::ExitStatus {
    wait_child(&mut start(args), DEADLINE, Duration::from_millis(5)).expect("a hang")
}

#[test]
fn a_batch_killed_20_times_never_leaves_a_torn_or_destroyed_output() {
    let dir = TempDir::new("int-kill-batch");
    let input = dir.path().join("in.csv");
    let mut text = String::from("profile,d1,d2,d3\n");
    for k in 0..300 {
        let x = k as f64 / 300.0;
        text.push_str(&format!(
            "single-3,{:.4},{:.4},{:.4}\n",
            9.17 * x,
            -4.48 * x,
            -4.34 * x
        ));
    }
    std::fs::write(&input, &text).unwrap();
    let out = dir.path().join("out.csv");
    let args = |force: bool| {
        let mut a = vec![
            "estimate".to_string(),
            "--profile".into(),
            "single-3".into(),
            "--input".into(),
            s(&input).into(),
            "--output".into(),
            s(&out).into(),
        ];
        if force {
            a.push("--force".into());
        }
        a
    };
    let status = run(&args(false));
    assert!(status.success());
    assert_eq!(whole_rows(&out), 300);
    let complete = std::fs::read(&out).unwrap();
    for k in 0..20u64 {
        // Even runs write a new output, odd ones replace the complete one (--force).
        let force = k % 2 == 1;
        if force {
            std::fs::write(&out, &complete).unwrap();
        } else {
            let _ = std::fs::remove_file(&out);
        }
        let mut child = start(&args(force));
        // Killed once its temporary output holds k twentieths of the complete one's bytes
        // (run 0 as soon as it started), or once it ended.
        let temp = dir
            .path()
            .join(format!(".out.csv.{}.cablescope-tmp", child.id()));
        let bytes = complete.len() as u64 * k / 20;
        let reached = wait_until(DEADLINE, Duration::from_micros(200), || {
            k == 0
                || std::fs::metadata(&temp).is_ok_and(|m| m.len() >= bytes)
                || child.try_wait().unwrap().is_some()
        });
        assert!(reached, "kill {k}: the batch hung");
        kill9(&mut child);
        if out.exists() {
            // Whole, or not there: never a torn, short or empty file.
            assert_eq!(whole_rows(&out), 300, "kill {k}");
        } else {
            assert!(
                !force,
                "kill {k}: a killed --force run destroyed the earlier output"
            );
        }
        for extra in logs_in(dir.path()) {
            assert!(extra == input || extra == out, "{}", extra.display());
        }
    }
    // The next whole run clears the temporary files the killed runs left.
    let status = run(&args(true));
    assert!(status.success());
    assert_eq!(whole_rows(&out), 300);
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".cablescope-tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_1khz_stream_killed_20_times_leaves_only_whole_rows() {
    let dir = TempDir::new("int-kill-stream");
    let mut total = 0;
    for k in 0..20u64 {
        let logs = dir.path().join(format!("logs{k}"));
        let mut child = start(&["stream", "--demo", "--rate", "1000", "--log-dir", s(&logs)]);
        // Killed once its log holds 5 k rows (run 0 as soon as the log exists).
        let rows = 5 * k as usize;
        let reached = wait_until(DEADLINE, Duration::from_millis(1), || {
            logs_in(&logs)
                .first()
                .is_some_and(|csv| support::csv_rows(csv) >= rows)
        });
        assert!(reached, "kill {k}: no {rows} rows logged");
        kill9(&mut child);
        for csv in logs_in(&logs) {
            total += whole_rows(&csv);
        }
    }
    assert!(total > 20, "the streams logged rows: {total}");
}

/// A tmpfs of `kib` KiB mounted at a fresh folder, unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    /// None when not running as root or when mounting fails: the test cannot run here (it
    /// says so; under CI it fails).
    fn mount(dir: &Path, kib: u32) -> Option<SmallDisk> {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            support::cannot_run_here("the disk-full test needs root to mount a small tmpfs");
            return None;
        }
        let at = dir.join("small");
        std::fs::create_dir_all(&at).unwrap();
        let ok = Command::new("mount")
            .args([
                "-t",
                "tmpfs",
                "-o",
                &format!("size={kib}k"),
                "tmpfs",
                s(&at),
            ])
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            support::cannot_run_here(&format!("cannot mount a tmpfs at {}", at.display()));
            return None;
        }
        Some(SmallDisk(at))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_stops_the_headless_stream_with_whole_rows_and_a_message() {
    let dir = TempDir::new("int-full-stream");
    let Some(disk) = SmallDisk::mount(dir.path(), 64) else {
        return;
    };
    let mut child = support::spawn(
        Command::new(BIN)
            .args([
                "stream",
                "--demo",
                "--rate",
                "1000",
                "--duration",
                "60",
                "--log-dir",
                s(&disk.0),
            ])
            .stderr(Stdio::piped())
            .stdout(Stdio::null()),
    );
    let status = wait_child(
        &mut child,
        Duration::from_secs(30),
        Duration::from_millis(20),
    )
    .expect("the stream went on with a full disk");
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(2), "{err}");
    let last = err.lines().last().unwrap();
    assert!(
        last.starts_with("cablescope: ") && last.contains(".csv"),
        "{err}"
    );
    assert!(last.contains("No space left"), "{err}");
    let logs = logs_in(&disk.0);
    assert_eq!(logs.len(), 1);
    assert!(whole_rows(&logs[0]) > 10);
}

#[test]
fn a_full_disk_under_the_app_log_gives_no_torn_or_doubled_row_and_tells_the_user() {
    let dir = TempDir::new("int-full-app");
    let Some(disk) = SmallDisk::mount(dir.path(), 32) else {
        return;
    };
    // Room kept back, given back once the disk is full.
    let filler = disk.0.join("filler");
    std::fs::write(&filler, vec![b'x'; 12 * 1024]).unwrap();
    let mut app = support::app("single-3", &disk.0);
    let mut logged = 0;
    let mut refused = 0;
    for _ in 0..2000 {
        fill(&mut app, &["9.17", "-4.48", "-4.34"]);
        press(&mut app, KeyCode::Enter);
        match app.log_error() {
            None => logged += 1,
            Some(e) => {
                assert!(e.contains("No space left"), "{e}");
                refused += 1;
                if refused == 3 {
                    break;
                }
            }
        }
    }
    assert_eq!(refused, 3, "the disk filled");
    let message = app.message().map(|m| m.text.clone()).unwrap_or_default();
    assert!(message.contains("NOT"), "the user is told: {message}");
    std::fs::remove_file(&filler).unwrap();
    for _ in 0..3 {
        fill(&mut app, &["9.17", "-4.48", "-4.34"]);
        press(&mut app, KeyCode::Enter);
        assert_eq!(app.log_error(), None, "space again: the log goes on");
        logged += 1;
    }
    let log = app.log_path().unwrap().to_path_buf();
    assert_eq!(
        whole_rows(&log),
        logged,
        "every logged row once, no failed row"
    );
    let rows = support::read_csv(&log);
    let mut stamps: Vec<&String> = rows.iter().map(|r| &r["timestamp"]).collect();
    stamps.dedup();
    assert_eq!(stamps.len(), logged, "no doubled row");
}
