//! The app's noise (`n`) and the summary figure (`P`): a refused noise changes nothing, a
//! taken one weighs the next manual and streamed estimates, and `P` writes the figure next
//! to the session log.

use crate::support::six;
use crate::support::{
    START_UNIX_S, TempDir, app, fill, key, logs_in, press, read_csv, screen, type_text,
};
use crate::support::{estimator, noise_only};
use cablescope::estimate::{EstimatorOptions, SlackChoice};
use cablescope::model::{Profile, Robot};
use cablescope::session::Sample;
use cablescope::stream::SourceEvent;
use cablescope::stream::demo::DemoGenerator;
use cablescope::tui::live::LiveSpec;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Event};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use time::OffsetDateTime;

const READING: [f64; 3] = [9.17, -4.48, -4.34];

/// Types `rows` demo readings (seed `seed`, `spacing_s` apart on its sweep) with their applied
/// tensions into the single-3 form, each estimated and logged.
fn type_demo_rows(app: &mut App, seed: u64, rows: usize, spacing_s: f64) {
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), seed);
    for k in 0..rows {
        let r = demo.reading(spacing_s * k as f64);
        press(app, KeyCode::Tab);
        let mut values: Vec<String> = r.measured_mm.iter().map(|d| format!("{d:.4}")).collect();
        values.extend(r.tensions_n.iter().map(|t| format!("{t:.4}")));
        let values: Vec<&str> = values.iter().map(String::as_str).collect();
        fill(app, &values);
        press(app, KeyCode::Enter);
        press(app, KeyCode::Esc);
    }
}

/// Opens the readings prompt from the fields, clears the noise and types `text`, Enter.
fn set_noise(app: &mut App, text: &str) {
    set_readings(app, text, None);
}

/// Opens the readings prompt, types the noise and, when given, the model error (each field
/// cleared first), Enter.
fn set_readings(app: &mut App, noise: &str, model_error: Option<&str>) {
    if app.focus().is_some() {
        press(app, KeyCode::Esc);
    }
    press(app, KeyCode::Char('n'));
    assert!(matches!(app.mode(), Mode::Noise(_)), "{:?}", app.mode());
    let clear = KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL);
    app.on_key(clear);
    type_text(app, noise);
    if let Some(m) = model_error {
        press(app, KeyCode::Tab);
        app.on_key(clear);
        type_text(app, m);
    }
    press(app, KeyCode::Enter);
}

#[test]
fn a_refused_noise_is_marked_and_changes_nothing() {
    let dir = TempDir::new("noise-bad");
    let mut app = app("single-3", dir.path());
    for bad in ["abc", "0", "-0.02", "inf", "NaN", "1e-320", "20"] {
        set_noise(&mut app, bad);
        let Mode::Noise(prompt) = app.mode() else {
            panic!("{bad}: the prompt stays open, got {:?}", app.mode());
        };
        assert!(prompt.error.is_some(), "{bad}");
        assert!(
            screen(&app, 80, 24).contains("! "),
            "{bad}: the refusal is on screen"
        );
        press(&mut app, KeyCode::Esc);
        assert_eq!(app.noise_mm(), None, "{bad}");
        assert_eq!(app.estimator().noise_mm(), [0.02; 3], "{bad}");
        assert_eq!(app.estimator().model_error_mm(), [0.564; 3], "{bad}");
    }
    // A refused model error changes nothing either.
    for bad in ["-0.1", "nan", "11", "x"] {
        set_readings(&mut app, "", Some(bad));
        let Mode::Noise(prompt) = app.mode() else {
            panic!("{bad}: the prompt stays open, got {:?}", app.mode());
        };
        assert!(
            prompt.error.as_deref().unwrap().contains("model error"),
            "{bad}"
        );
        press(&mut app, KeyCode::Esc);
        assert_eq!(app.model_error_mm(), None, "{bad}");
        assert_eq!(app.estimator().model_error_mm(), [0.564; 3], "{bad}");
    }
    assert_eq!(app.log_rows(), 0);
    assert!(logs_in(dir.path()).is_empty());
}

#[test]
fn the_noise_weighs_the_next_manual_estimate_and_shows_in_the_header() {
    let dir = TempDir::new("noise-manual");
    let mut app = app("single-3", dir.path());
    // The prompt shows both parts of the sigma in use, the profile's until set.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('n'));
    let s = screen(&app, 120, 40);
    assert!(
        s.contains("noise") && s.contains("in use 0.02 mm (profile's)"),
        "{s}"
    );
    assert!(
        s.contains("model error") && s.contains("in use 0.564 mm (profile's)"),
        "{s}"
    );
    press(&mut app, KeyCode::Esc);
    // The caliper's noise alone, three times the profile's.
    set_readings(&mut app, "0.06", Some("0"));
    assert_eq!(app.noise_mm(), Some(0.06));
    assert_eq!(app.model_error_mm(), Some(0.0));
    assert_eq!(app.estimator().sigma_mm(), [0.06; 3]);
    assert!(screen(&app, 120, 40).contains("noise 0.06 + model 0 mm"));

    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    let direct = noise_only("single-3", Some(0.06))
        .estimate(&READING, &SlackChoice::Auto, None)
        .unwrap();
    let e = &app.last().unwrap().estimate;
    // Three times the caliper's noise: T3 (0.046 N, 1.7 sd) no longer earns its place, so cable
    // 1 pulls alone, as the estimator gives it on its own.
    assert_eq!(e.chi2, direct.chi2);
    assert_eq!(e.dof, 2);
    assert_eq!(e.tensions_sd_n, direct.tensions_sd_n);
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["T1_sd"], six(direct.tensions_sd_n[0].unwrap()));
    assert_eq!(rows[0]["chi2"], format!("{:.4}", direct.chi2));
    let s = screen(&app, 120, 40);
    assert!(
        s.contains(&format!("+- {:.3}", direct.tensions_sd_n[0].unwrap())),
        "{s}"
    );
    assert!(
        s.contains(&format!("chi2 {:.1} / 2 dof", direct.chi2)),
        "{s}"
    );

    // Empty: back to the profile's.
    set_readings(&mut app, "", Some(""));
    assert_eq!(app.noise_mm(), None);
    assert_eq!(app.model_error_mm(), None);
    assert_eq!(app.estimator().sigma_mm(), [0.02f64.hypot(0.564); 3]);
}

#[test]
fn the_noise_weighs_streamed_samples_too() {
    let dir = TempDir::new("noise-live");
    let mut app = app("single-3", dir.path());
    set_noise(&mut app, "0.1");
    assert!(
        app.start_source(LiveSpec::Demo { rate_hz: 50.0 })
            .source()
            .is_some()
    );
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 3);
    let reading = demo.reading(1.0);
    let sample = |line_no: u64| {
        Event::Source(SourceEvent::Sample {
            received: OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap(),
            line_no,
            sample: Sample {
                device_time: None,
                values: reading.measured_mm.clone(),
                received_each: Vec::new(),
            },
            applied_n: None,
        })
    };
    app.handle(sample(1));
    app.process_source(None);
    // Set while streaming: the stream's estimator takes it for the next sample.
    set_noise(&mut app, "0.05");
    app.handle(sample(2));
    app.process_source(None);

    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 2);
    for (row, noise) in rows.iter().zip([0.1, 0.05]) {
        let direct = estimator("single-3", EstimatorOptions::with_noise_mm(Some(noise)))
            .estimate(&reading.measured_mm, &SlackChoice::Auto, None)
            .unwrap();
        let sd: f64 = row["T1_sd"].parse().unwrap();
        let want = direct.tensions_sd_n[0].unwrap();
        assert!(
            (sd - want).abs() < 1e-4 * want.max(1e-3),
            "{noise}: {sd} vs {want}"
        );
    }
}

#[test]
fn p_writes_the_summary_figure_next_to_the_log_and_says_where() {
    let dir = TempDir::new("summary");
    let mut app = app("single-3", dir.path());
    // No log yet: nothing is written, and the message says why.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('P'));
    let m = app.message().unwrap();
    assert!(m.text.starts_with("no session log yet"), "{m:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["9.0", "-4.4", "-4.3"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('P'));
    let log = app.log_path().unwrap().to_path_buf();
    let stem = log.file_stem().unwrap().to_string_lossy().to_string();
    let figure = log.with_file_name(format!("{stem}.session.svg"));
    let m = app.message().unwrap().clone();
    assert!(
        m.text == format!("summary written: {}", figure.display()),
        "{m:?}"
    );
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{svg:.80}"
    );
    assert!(svg.contains("</svg>"));
    // Again: the figure of the same session is replaced, not refused.
    press(&mut app, KeyCode::Char('P'));
    assert!(app.message().unwrap().text.starts_with("summary written: "));
}

#[test]
fn k_calibrates_from_the_rows_with_applied_tensions_and_enter_switches_to_the_profile() {
    use cablescope::tui::profiles::ProfileSource;
    let dir = TempDir::new("calibrate");
    let mut app = app("single-3", dir.path());
    // Without applied tensions there is nothing to calibrate from.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('k'));
    assert!(
        app.message()
            .unwrap()
            .text
            .starts_with("no row of this session")
    );
    assert!(app.calibrated().is_none());

    type_demo_rows(&mut app, 7, 8, 3.1);
    assert_eq!(app.log_rows(), 8);
    let log = app.log_path().unwrap().to_path_buf();
    press(&mut app, KeyCode::Char('k'));
    // The operator picks what to fit: mu, stiffness and the offsets are checked; the offsets
    // are unchecked here (space on the fifth line) and the model error comes with any choice.
    let Mode::CalibrateSetup(picker) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    assert_eq!((picker.rows, picker.readings), (8, 24));
    let s = screen(&app, 120, 40);
    assert!(s.contains("Calibrate from 8 rows (24 readings)"), "{s}");
    assert!(
        s.contains("[x] stiffness") && s.contains("[ ] gains"),
        "{s}"
    );
    for _ in 0..4 {
        press(&mut app, KeyCode::Down);
    }
    press(&mut app, KeyCode::Char(' '));
    let mut effects = app.on_key(key(KeyCode::Enter));
    assert!(
        matches!(app.mode(), Mode::Calibration),
        "{:?}",
        app.message()
    );
    // The main loop runs it on a thread; here it runs in place and its reports are handed over.
    let (tx, rx) = std::sync::mpsc::channel();
    effects.take_calibration().unwrap().run(tx);
    for (id, report) in rx.try_iter() {
        app.calibration_report(id, report);
    }
    let c = app.calibrated().unwrap();
    assert_eq!(c.calibration.rows, 8);
    assert_eq!(
        c.calibration.fit,
        [
            cablescope::estimate::calibrate::FitItem::Mu,
            cablescope::estimate::calibrate::FitItem::Stiffness
        ]
    );
    // The demo reads the model with 0.02 mm of noise: the calibrated profile explains the rows
    // at least as well, and finds no model error.
    let sum_sq = |v: &[f64]| v.iter().map(|r| r * r).sum::<f64>();
    let (after, before) = (
        sum_sq(&c.calibration.after.rms_mm),
        sum_sq(&c.calibration.before.rms_mm),
    );
    assert!(after <= before, "RMS^2 after {after}, before {before}");
    assert_eq!(c.calibration.model_error.model_error_mm, 0.0);
    let stem = log.file_stem().unwrap().to_string_lossy().to_string();
    let want = log.with_file_name(format!("{stem}.calibrated.toml"));
    assert_eq!(c.path, want);
    let s = screen(&app, 120, 40);
    assert!(s.contains("Calibration from 8 rows"), "{s}");
    assert!(s.contains("stiffness"), "{s}");
    assert!(
        s.contains("model error 0: the noise explains what is left"),
        "{s}"
    );
    assert!(s.contains("inside the 95 % interval"), "{s}");

    // A parameter the rows do not determine: Enter asks first, and only y writes.
    let undetermined = app.calibrated().unwrap().undetermined().len();
    press(&mut app, KeyCode::Enter);
    if undetermined > 0 {
        assert!(!want.exists());
        assert!(
            app.message()
                .unwrap()
                .text
                .contains("not determined by these rows"),
            "{:?}",
            app.message()
        );
        press(&mut app, KeyCode::Char('y'));
    }
    assert!(want.exists());
    assert_eq!(app.profile_source(), &ProfileSource::File(want.clone()));
    assert!(
        app.message()
            .unwrap()
            .text
            .starts_with("calibrated profile written and in use"),
        "{:?}",
        app.message()
    );
}

#[test]
fn an_undetermined_calibration_asks_before_it_is_used_and_d_sets_the_driven_cables() {
    let dir = TempDir::new("calibrate-ask");
    let mut app = app("single-3", dir.path());
    type_demo_rows(&mut app, 5, 4, 2.0);
    // Four rows fit mu, stiffness, offsets and gains: 12 readings, the gains undetermined.
    press(&mut app, KeyCode::Char('k'));
    for _ in 0..5 {
        press(&mut app, KeyCode::Down);
    }
    press(&mut app, KeyCode::Char(' '));
    let mut effects = app.on_key(key(KeyCode::Enter));
    let (tx, rx) = std::sync::mpsc::channel();
    effects.take_calibration().unwrap().run(tx);
    for (id, report) in rx.try_iter() {
        app.calibration_report(id, report);
    }
    let undetermined = app.calibrated().unwrap().undetermined().join(",");
    assert!(!undetermined.is_empty(), "every parameter determined");
    let path = app.calibrated().unwrap().path.clone();
    press(&mut app, KeyCode::Enter);
    assert!(app.calibrated().unwrap().confirm);
    assert!(screen(&app, 120, 40).contains("y/Enter use it anyway"));
    press(&mut app, KeyCode::Esc);
    assert!(!path.exists(), "nothing written");
    assert_eq!(
        app.profile_source(),
        &cablescope::tui::profiles::ProfileSource::BuiltIn("single-3".into())
    );

    // d: only cable 1 pulls; a segment cannot have every cable driven.
    press(&mut app, KeyCode::Char('d'));
    type_text(&mut app, "1,2,3");
    press(&mut app, KeyCode::Enter);
    let Mode::Driven(prompt) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    assert!(
        prompt
            .error
            .as_deref()
            .unwrap()
            .contains("every cable of segment 1")
    );
    app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    type_text(&mut app, "1");
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.slack(), &SlackChoice::Driven(vec![0]));
    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["9.17", "-4.48", "-4.34", "", "", ""]);
    press(&mut app, KeyCode::Enter);
    let e = &app.last().unwrap().estimate;
    assert_eq!(e.pinned_numbers(), [3]);
    assert_eq!(e.slack_numbers(), [2]);
    let rows = read_csv(app.log_path().unwrap());
    assert_eq!(rows.last().unwrap()["slack_mode"], "driven");
}
