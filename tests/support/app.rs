//! The app driver: the bench app on a test clock logging into a folder, key presses, the
//! screen as text, a demo stream handed over by the test, and recorded logs to replay.

use cablescope::model::{Profile, Robot};
use cablescope::session::{Pipeline, Sample, SessionLog};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, AppOptions, Event, LiveSpec, ProfileSource, SteppingClock};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::{Path, PathBuf};
use std::time::Duration;
use time::OffsetDateTime;

/// 2025-03-01T14:05:09Z.
pub const START_UNIX_S: i64 = 1_740_837_909;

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

/// The single-3 app streaming `spec` (the loop's start request taken, so no thread runs:
/// the test hands the samples over).
pub fn streaming(dir: &Path, spec: LiveSpec) -> App {
    let mut app = app("single-3", dir);
    app.start_source(spec);
    assert!(app.take_source_request().is_some());
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    app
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

/// The app drawn on a `w` x `h` test terminal, one text line per row.
pub fn screen(app: &App, w: u16, h: u16) -> String {
    let mut t = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    t.draw(|f| cablescope::tui::draw(f, app)).unwrap();
    let buf = t.backend().buffer().clone();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect()
}

/// A value as a log cell writes it (6 decimals).
pub fn six(x: f64) -> String {
    format!("{x:.6}")
}

/// One row of a recorded log: its time after the start [s], the demo's time of its reading,
/// the device's time, and its note (empty: none).
pub struct Recorded {
    pub at_s: f64,
    pub demo_t: f64,
    pub device_t: f64,
    pub note: String,
}

/// A single-3 session log from `source` started at `start_unix_s` with the demo readings of
/// `seed` (and their applied tensions) at `rows`; written in `dir` (with its profile copy).
/// Returns its path.
pub fn recorded_log(
    dir: &Path,
    source: &str,
    start_unix_s: i64,
    seed: u64,
    rows: impl IntoIterator<Item = Recorded>,
) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let profile = Profile::builtin("single-3").unwrap();
    let start = OffsetDateTime::from_unix_timestamp(start_unix_s).unwrap();
    let mut pipeline = Pipeline::new(&profile, source, start).unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), seed);
    let mut log = SessionLog::create(dir, start, &profile).unwrap();
    for r in rows {
        let reading = demo.reading(r.demo_t);
        let at = start + time::Duration::seconds_f64(r.at_s);
        let sample = Sample {
            device_time: Some(r.device_t),
            values: reading.measured_mm.clone(),
        };
        let mut row = pipeline.row(at, &sample, Some(&reading.tensions_n), None);
        if !r.note.is_empty() {
            row.meta.note = r.note;
        }
        log.append(&row).unwrap();
    }
    log.path().to_path_buf()
}
