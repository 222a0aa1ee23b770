//! Issue 24, item 3: the app with a profile of more sensors than sensing cables
//! (profiles/single-3-sensors.toml: encoders on every cable, a load cell on cable 1, a tip
//! tracker): the other sensors' table beside the sensing cables (measured, model, diff), the
//! tracker's point in the side and top views, the fit test over every channel; snapshots at
//! several sizes (text and colours), a walk over every width, typed readings, and the real
//! binary in tmux.

mod common;

use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::protocol::Sample;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, AppOptions, Event, LiveSpec, ProfileSource, SteppingClock};
use common::tmux::Tmux;
use common::{TempDir, fill, logs_in, press, read_csv, screen};
use crossterm::event::KeyCode;
use std::path::PathBuf;
use std::time::Duration;
use time::OffsetDateTime;

fn profile_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("profiles/single-3-sensors.toml")
}

fn profile() -> Profile {
    let text = std::fs::read_to_string(profile_path()).unwrap();
    Profile::from_toml_str(&text, "single-3-sensors.toml").unwrap()
}

fn sensors_app(dir: &TempDir) -> App {
    let options = AppOptions {
        log_dir: dir.path().to_path_buf(),
        profiles_dir: dir.path().join("no-profiles-here"),
        ..AppOptions::default()
    };
    let clock = SteppingClock::new(
        OffsetDateTime::from_unix_timestamp(common::START_UNIX_S).unwrap(),
        Duration::from_micros(1500),
    );
    App::new(
        profile(),
        ProfileSource::File(profile_path()),
        options,
        Box::new(clock),
    )
    .unwrap()
}

/// The sensors' demo streamed into the app: `samples` of it 2.5 s apart.
fn streamed(dir: &TempDir, samples: u64) -> App {
    let mut app = sensors_app(dir);
    assert!(
        app.start_source(LiveSpec::Demo { rate_hz: 50.0 })
            .source()
            .is_some()
    );
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile()), 3);
    for k in 0..samples {
        let r = demo.reading(2.5 * k as f64);
        let received = OffsetDateTime::from_unix_timestamp(common::START_UNIX_S).unwrap()
            + time::Duration::milliseconds(2500 * k as i64);
        app.handle(Event::Source(SourceEvent::Sample {
            received,
            line_no: k + 1,
            sample: Sample {
                device_time: None,
                values: r.measured_mm.clone(),
            },
            applied_n: Some(r.tensions_n.clone()),
        }));
    }
    app.process_source(None);
    app
}

/// A screen without its two header lines.
fn body(screen: &str) -> String {
    screen.lines().skip(2).collect::<Vec<_>>().join("\n")
}

/// The colours of a screen, one letter a cell (`.` the terminal's own, upper case bold).
fn colours(app: &App, w: u16, h: u16) -> String {
    use ratatui::style::{Color, Modifier};
    let mut t = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    t.draw(|f| cablescope::tui::draw(f, app)).unwrap();
    let buf = t.backend().buffer().clone();
    let mut out = String::new();
    for y in 0..h {
        for x in 0..w {
            let cell = &buf[(x, y)];
            let c = match cell.fg {
                Color::Reset => '.',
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

#[test]
fn the_other_sensors_table_and_the_tracked_tip_at_several_sizes() {
    let dir = TempDir::new("sensors-snap");
    let app = streamed(&dir, 6);
    for (w, h) in [(80u16, 30u16), (120, 40), (160, 48)] {
        let text = screen(&app, w, h);
        assert!(text.contains("┌ Other sensors"), "{w}x{h}\n{text}");
        for label in ["a1 mm", "a2 mm", "a3 mm", "f1 N", "px mm", "py mm", "pz mm"] {
            assert!(text.contains(label), "{label} at {w}x{h}\n{text}");
        }
        // The fit test counts every channel: 10 readings less the free tensions.
        let e = &app.last().unwrap().estimate;
        let free = e.tensions_sd_n.iter().filter(|s| s.is_some()).count();
        assert_eq!(e.dof, 10 - free);
        assert!(
            text.contains(&format!("/ {} dof", e.dof)),
            "{w}x{h}\n{text}"
        );
        assert!(text.contains("× tracked"), "{w}x{h}\n{text}");
        // The header's second line shows the measured solve time of the last streamed
        // estimate, which no snapshot can hold; the body below it is the pane under test.
        insta::assert_snapshot!(format!("sensors_{w}x{h}"), body(&text));
        insta::assert_snapshot!(
            format!("sensors_{w}x{h}_colour"),
            body(&colours(&app, w, h))
        );
    }
    // Too short for the tables: the app asks for a larger window rather than cut them.
    let short = screen(&app, 80, 24);
    assert!(!short.contains("Other sensors"), "{short}");
    assert!(short.contains("80x27"), "{short}");
}

#[test]
fn every_width_shows_every_reading_of_the_other_sensors_whole() {
    let dir = TempDir::new("sensors-walk");
    let app = streamed(&dir, 3);
    let shown = app.last().unwrap().estimate.measured_mm.clone();
    for w in 80..=240u16 {
        let text = screen(&app, w, 40);
        for (label, value) in ["a1 mm", "f1 N", "pz mm"].iter().zip([3, 6, 9]) {
            let line = text
                .lines()
                .find(|l| l.contains(label))
                .unwrap_or_else(|| panic!("{label} at width {w}\n{text}"));
            let want = format!("{:.3}", shown[value]);
            assert!(line.contains(&want), "{label} {want} at width {w}: {line}");
        }
    }
}

#[test]
fn typed_readings_of_every_sensor_are_estimated_and_logged() {
    let dir = TempDir::new("sensors-typed");
    let mut app = sensors_app(&dir);
    let p = profile();
    let robot = Robot::from_profile(&p);
    let eq = cablescope::model::solve_equilibrium(
        &robot,
        &[2.0, 0.0, 0.5],
        None,
        &cablescope::model::SolverOptions::default(),
    )
    .unwrap();
    let values: Vec<String> = eq.eval.readings.iter().map(|v| format!("{v:.4}")).collect();
    let texts: Vec<&str> = values.iter().map(String::as_str).collect();
    press(&mut app, KeyCode::Char('i'));
    fill(&mut app, &texts);
    press(&mut app, KeyCode::Enter);
    let shown = app.last().expect("estimated");
    assert_eq!(shown.estimate.dof, 8, "{:?}", app.message());
    assert!((shown.estimate.tensions_n[0] - 2.0).abs() < 0.01);
    assert!((shown.estimate.tensions_n[2] - 0.5).abs() < 0.01);
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 1);
    assert_eq!(
        rows[0]["f1"],
        format!("{:.6}", texts[6].parse::<f64>().unwrap())
    );
    assert_eq!(
        rows[0]["tracker_z_mm"],
        format!("{:.6}", texts[9].parse::<f64>().unwrap())
    );
}

#[test]
fn the_real_app_streams_the_sensors_demo_in_tmux() {
    let dir = TempDir::new("tmux-sensors");
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --demo --rate 50 --profile '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        profile_path().display(),
        logs.display()
    );
    let tmux = Tmux::start("sensors", dir.path(), 120, 40, &command);
    let screen = tmux.wait_for("converged", Duration::from_secs(30));
    for text in ["┌ Other sensors", "f1 N", "px mm", "× tracked"] {
        assert!(screen.contains(text), "{text}\n{screen}");
    }
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert!(!rows.is_empty());
    assert!(
        rows.iter()
            .all(|r| !r["a1"].is_empty() && !r["tracker_x_mm"].is_empty())
    );
}
