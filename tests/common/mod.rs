//! Shared helpers of the bench-app tests: an app on a test clock logging into a temp dir,
//! and key presses.
#![allow(dead_code)]

pub mod tmux;

use cablescope::model::Profile;
use cablescope::tui::{App, AppOptions, ProfileSource, SteppingClock};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use time::OffsetDateTime;

/// 2025-03-01T14:05:09Z.
pub const START_UNIX_S: i64 = 1_740_837_909;

/// A fresh directory under the system temp dir, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("cablescope-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    /// The names of the files in the directory, sorted.
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The app on a built-in profile with a clock that starts at [`START_UNIX_S`] and advances
/// 1.5 ms per reading, logging into `log_dir`.
pub fn app(profile: &str, log_dir: &Path) -> App {
    let options = AppOptions {
        log_dir: log_dir.to_path_buf(),
        profiles_dir: log_dir.join("no-profiles-here"),
        ..AppOptions::default()
    };
    app_with(profile, options)
}

/// The app on a built-in profile with the test clock and `options`.
pub fn app_with(profile: &str, options: AppOptions) -> App {
    let clock = SteppingClock::new(
        OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap(),
        Duration::from_micros(1500),
    );
    App::new(
        Profile::builtin(profile).unwrap(),
        ProfileSource::BuiltIn(profile.to_string()),
        options,
        Box::new(clock),
    )
    .unwrap()
}

pub fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

pub fn press(app: &mut App, code: KeyCode) {
    app.on_key(key(code));
}

pub fn type_text(app: &mut App, text: &str) {
    for c in text.chars() {
        press(app, KeyCode::Char(c));
    }
}

/// Types each value into the next field, Down between them: a plain move to the next field,
/// whatever Enter and Tab do on a reading.
pub fn fill(app: &mut App, values: &[&str]) {
    for v in values {
        type_text(app, v);
        press(app, KeyCode::Down);
    }
}

/// The session log files in `dir`.
pub fn logs_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|x| x == "csv"));
    v.sort();
    v
}

/// The rows of a CSV file as maps from column name to cell.
pub fn read_csv(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// Runs the real `cablescope` binary: (exit status, stdout, stderr).
pub fn run_cli(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cablescope"))
        .args(args)
        .output()
        .expect("the cablescope binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A JSON array of numbers.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The app drawn on a `w` x `h` test terminal, one text line per row.
pub fn screen(app: &App, w: u16, h: u16) -> String {
    let mut t = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    t.draw(|f| cablescope::tui::draw(f, app)).unwrap();
    let buf = t.backend().buffer().clone();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect()
}
