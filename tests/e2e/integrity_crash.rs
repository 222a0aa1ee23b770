//! Issue 9: after `kill -9` or a full disk a reader sees only whole rows: batches and 1 kHz
//! headless streams killed 20 times each, and a full disk under the headless stream and the
//! app's session log (a small tmpfs, when running as root).

use crate::support;
use crate::support::{TempDir, fill, press};
use crossterm::event::KeyCode;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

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

fn csv_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|x| x == "csv"));
    v
}

fn kill9(child: &mut std::process::Child) {
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGKILL);
    }
    let _ = child.wait();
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
    let status = Command::new(env!("CARGO_BIN_EXE_cablescope"))
        .args(args(false))
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .status()
        .unwrap();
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
        let mut child = support::spawn(
            Command::new(env!("CARGO_BIN_EXE_cablescope"))
                .args(args(force))
                .stderr(Stdio::null())
                .stdout(Stdio::null()),
        );
        std::thread::sleep(Duration::from_millis(20 + 37 * k));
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
        for extra in csv_files(dir.path()) {
            assert!(extra == input || extra == out, "{}", extra.display());
        }
    }
    // The next whole run clears the temporary files the killed runs left.
    let status = Command::new(env!("CARGO_BIN_EXE_cablescope"))
        .args(args(true))
        .stderr(Stdio::null())
        .stdout(Stdio::null())
        .status()
        .unwrap();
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
        let mut child = support::spawn(
            Command::new(env!("CARGO_BIN_EXE_cablescope"))
                .args(["stream", "--demo", "--rate", "1000", "--log-dir", s(&logs)])
                .stderr(Stdio::null())
                .stdout(Stdio::null()),
        );
        std::thread::sleep(Duration::from_millis(300 + 23 * k));
        kill9(&mut child);
        for csv in csv_files(&logs) {
            total += whole_rows(&csv);
        }
    }
    assert!(total > 20, "the streams logged rows: {total}");
}

/// A tmpfs of `kib` KiB mounted at a fresh folder, unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    /// None (with a message) when not running as root or when mounting fails.
    fn mount(dir: &Path, kib: u32) -> Option<SmallDisk> {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            eprintln!("skipped: the disk-full test needs root to mount a small tmpfs");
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
            eprintln!("skipped: cannot mount a tmpfs at {}", at.display());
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
    let _guard = support::spawn_lock();
    let mut child = Command::new(env!("CARGO_BIN_EXE_cablescope"))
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
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    drop(_guard);
    let until = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > until {
            kill9(&mut child);
            panic!("the stream went on with a full disk");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(2), "{err}");
    let last = err.lines().last().unwrap();
    assert!(
        last.starts_with("cablescope: ") && last.contains(".csv"),
        "{err}"
    );
    assert!(last.contains("No space left"), "{err}");
    let logs = csv_files(&disk.0);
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
