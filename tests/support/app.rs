//! The app driver: the bench app on a test clock logging into a folder, key presses, the
//! screen as text, a demo stream handed over by the test, and recorded logs to replay.

use cablescope::model::{Profile, Robot};
use cablescope::session::{Pipeline, Sample, SessionLog};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, AppOptions, Event, LiveSpec, ProfileSource, SteppingClock};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};
use std::path::{Path, PathBuf};
use std::time::Duration;
use time::OffsetDateTime;

/// 2025-03-01T14:05:09Z.
pub const START_UNIX_S: i64 = 1_740_837_909;

/// The app on a built-in profile with a clock that starts at [`START_UNIX_S`] and advances
/// 1.5 ms per reading, logging into `log_dir`.
pub fn app(profile: &str, log_dir: &Path) -> App {
    app_with(profile, options_in(log_dir))
}

/// The app on `profile` (from `source`) with the test clock, logging into `log_dir`.
pub fn app_of(profile: Profile, source: ProfileSource, log_dir: &Path) -> App {
    App::new(profile, source, options_in(log_dir), test_clock()).unwrap()
}

/// The app on a built-in profile with the test clock and `options`.
pub fn app_with(profile: &str, options: AppOptions) -> App {
    App::new(
        Profile::builtin(profile).unwrap(),
        ProfileSource::BuiltIn(profile.to_string()),
        options,
        test_clock(),
    )
    .unwrap()
}

/// The app on the profile file at `path` with the test clock, logging into `log_dir`.
pub fn app_from_file(path: &Path, log_dir: &Path) -> App {
    let name = path.file_name().unwrap().to_str().unwrap();
    let profile = Profile::from_toml_str(&std::fs::read_to_string(path).unwrap(), name).unwrap();
    app_of(profile, ProfileSource::File(path.to_path_buf()), log_dir)
}

/// The single-3 app logging into `log_dir` that remembers its ports in (and offers them
/// from) the settings file `settings`.
pub fn app_remembering(log_dir: &Path, settings: &Path) -> App {
    app_with(
        "single-3",
        AppOptions {
            settings: Some(settings.to_path_buf()),
            ..options_in(log_dir)
        },
    )
}

/// Logging into `log_dir`, and no profiles folder to pick from.
fn options_in(log_dir: &Path) -> AppOptions {
    AppOptions {
        log_dir: log_dir.to_path_buf(),
        profiles_dir: log_dir.join("no-profiles-here"),
        ..AppOptions::default()
    }
}

/// A clock that starts at [`START_UNIX_S`] and advances 1.5 ms per reading.
fn test_clock() -> Box<SteppingClock> {
    Box::new(SteppingClock::new(
        OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap(),
        Duration::from_micros(1500),
    ))
}

/// The single-3 app streaming `spec` (the loop's start request taken, so no thread runs:
/// the test hands the samples over).
pub fn streaming(dir: &Path, spec: LiveSpec) -> App {
    let mut app = app("single-3", dir);
    start_streaming(&mut app, spec);
    app
}

/// A port sending the line protocol (CSV) at `baud`, 8N1: the app's live source in the tests.
pub fn csv_port(path: &str, baud: u32) -> LiveSpec {
    LiveSpec::Serial {
        path: path.into(),
        baud,
        format: cablescope::stream::formats::DeviceFormat::Csv,
        framing: cablescope::stream::serial::Framing::EIGHT_N_ONE,
    }
}

/// `app` streaming `spec`, connected (the loop's start request taken: no thread runs).
pub fn start_streaming(app: &mut App, spec: LiveSpec) {
    assert!(app.start_source(spec).source().is_some());
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
}

/// `app` streaming the demo of `profile` (seed 3): `samples` of it 2.5 s apart, with the
/// tensions the demo applied, estimated.
pub fn demo_streamed(mut app: App, profile: &Profile, samples: u64) -> App {
    start_streaming(&mut app, LiveSpec::Demo { rate_hz: 50.0 });
    let mut demo = DemoGenerator::new(Robot::from_profile(profile), 3);
    for k in 0..samples {
        let r = demo.reading(2.5 * k as f64);
        stream_sample(&mut app, k, &r.measured_mm, Some(&r.tensions_n));
    }
    app.process_source(None);
    app
}

/// Sample `k` of a stream (received 2.5 s after the one before), handled by the app.
pub fn stream_sample(app: &mut App, k: u64, values: &[f64], applied: Option<&[f64]>) {
    let received = OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap()
        + time::Duration::milliseconds(2500 * k as i64);
    app.handle(Event::Source(SourceEvent::Sample {
        received,
        line_no: k + 1,
        sample: Sample {
            device_time: None,
            values: values.to_vec(),
            received_each: Vec::new(),
        },
        applied_n: applied.map(<[f64]>::to_vec),
    }));
}

pub fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

pub fn press(app: &mut App, code: KeyCode) {
    app.on_key(key(code));
}

/// `z` or `Z` (`key`) on a robot that may be loaded: the tare is taken, the question a tare
/// far from rest asks answered with `y` (whether it asks is `tui_screen`'s to test).
pub fn tare_anyway(app: &mut App, key: char) {
    press(app, KeyCode::Char(key));
    if matches!(app.mode(), cablescope::tui::mode::Mode::ConfirmTare(..)) {
        press(app, KeyCode::Char('y'));
    }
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

/// The app drawn on a `w` x `h` test terminal: the frame's buffer as the app left it (what
/// `Terminal::draw` would send to the terminal, without the diff against the previous frame
/// and its copy into the test backend, which were most of the time of a test that draws
/// thousands of sizes).
pub fn render(app: &App, w: u16, h: u16) -> Buffer {
    let mut t = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    cablescope::tui::draw(&mut t.get_frame(), app);
    std::mem::take(t.current_buffer_mut())
}

/// The app drawn on a `w` x `h` test terminal, one text line per row.
pub fn screen(app: &App, w: u16, h: u16) -> String {
    let buf = render(app, w, h);
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect()
}

/// The colours of a screen, one letter a cell (`.` the terminal's own, upper case bold): what
/// a snapshot of the text alone cannot show. Black is `black` (the sensors' snapshots were
/// taken with black unnamed, `?`; the views' with `k`).
pub fn colours(buf: &Buffer, black: char) -> String {
    let a = buf.area;
    let mut out = String::new();
    for y in 0..a.height {
        for x in 0..a.width {
            let cell = &buf[(x, y)];
            let c = match cell.fg {
                Color::Reset => '.',
                Color::Black => black,
                Color::Red | Color::LightRed => 'r',
                Color::Green | Color::LightGreen => 'g',
                Color::Yellow | Color::LightYellow => 'y',
                Color::Blue | Color::LightBlue => 'b',
                Color::Magenta | Color::LightMagenta => 'm',
                Color::Cyan | Color::LightCyan => 'c',
                Color::Gray => 'a',
                Color::DarkGray => 'd',
                Color::White => 'w',
                _ => '?',
            };
            let bold = cell.modifier.contains(Modifier::BOLD);
            out.push(if bold { c.to_ascii_uppercase() } else { c });
        }
        out.push('\n');
    }
    out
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
            received_each: Vec::new(),
        };
        let mut row = pipeline.row(at, &sample, Some(&reading.tensions_n), None);
        if !r.note.is_empty() {
            row.meta.note = r.note;
        }
        log.append(&row).unwrap();
    }
    log.path().to_path_buf()
}
