//! Issue 24, item 3: the app with a profile of more sensors than sensing cables
//! (profiles/single-3-sensors.toml: encoders on every cable, a load cell on cable 1, a tip
//! tracker): the other sensors' table beside the sensing cables (measured, model, diff), the
//! tracker's point in the side and top views, the fit test over every channel; snapshots at
//! several sizes (text and colours), a walk over every width, and typed readings. The real
//! binary in tmux is in `tests/e2e/tui_tmux_sensors.rs`.

use crate::support;
use crate::support::{
    TempDir, app_from_file, colours, demo_streamed, fill, logs_in, press, read_csv, render, screen,
    sensors_profile,
};
use cablescope::model::{Profile, Robot};
use cablescope::tui::App;
use crossterm::event::KeyCode;

fn profile() -> Profile {
    let text = std::fs::read_to_string(sensors_profile()).unwrap();
    Profile::from_toml_str(&text, "single-3-sensors.toml").unwrap()
}

fn sensors_app(dir: &TempDir) -> App {
    app_from_file(&sensors_profile(), dir.path())
}

/// The sensors' demo streamed into the app: `samples` of it 2.5 s apart.
fn streamed(dir: &TempDir, samples: u64) -> App {
    demo_streamed(sensors_app(dir), &profile(), samples)
}

/// A screen without its two header lines.
fn body(screen: &str) -> String {
    screen.lines().skip(2).collect::<Vec<_>>().join("\n")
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
        support::snapshots().bind(|| {
            insta::assert_snapshot!(format!("tui_sensors__sensors_{w}x{h}"), body(&text));
            insta::assert_snapshot!(
                format!("tui_sensors__sensors_{w}x{h}_colour"),
                body(&colours(&render(&app, w, h), '?'))
            );
        });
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
