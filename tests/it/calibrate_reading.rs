//! The reading model of a calibrated profile (docs/model.md, "Calibration"): `gain` and `offset_mm`
//! in `[[sensing]]`, checked on load, and applied as `(m - o) / a` on every path a reading
//! takes (command line, batch, stream pipeline, replay, the app's manual entry), while the
//! session log keeps the readings as received.

use crate::support;
use crate::support::{TempDir, floats, run_cli};
use cablescope::model::{Profile, ProfileError, Robot, SolverOptions, solve_equilibrium};
use cablescope::session::{Pipeline, Sample, TareKind, Units};
use time::OffsetDateTime;

const SINGLE_3: &str = include_str!("../../profiles/single-3.toml");
const SENSING_2: &str = "radius_mm = 8.5\nangle_deg = 120.0\nend_disk = 8";

/// single-3 with `extra` added to the second `[[sensing]]` table.
fn with_sensing_2(extra: &str) -> String {
    assert_eq!(SINGLE_3.matches(SENSING_2).count(), 1);
    SINGLE_3.replacen(SENSING_2, &format!("{SENSING_2}\n{extra}"), 1)
}

fn invalid_key(text: &str) -> (Option<String>, String) {
    match Profile::from_toml_str(text, "lab/robot.toml") {
        Ok(_) => panic!("accepted: {text}"),
        Err(e @ ProfileError::Invalid { .. }) => (e.key().map(String::from), e.to_string()),
        Err(e) => panic!("expected a check failure, got {e:?}"),
    }
}

#[test]
fn gain_must_be_positive_and_finite_and_offset_finite() {
    for bad in ["0.0", "-1.03", "nan", "inf"] {
        let (key, msg) = invalid_key(&with_sensing_2(&format!("gain = {bad}")));
        assert_eq!(key.as_deref(), Some("sensing[2].gain"), "{msg}");
        assert!(
            msg.starts_with("lab/robot.toml: sensing[2].gain: "),
            "{msg}"
        );
    }
    for bad in ["nan", "-inf"] {
        let (key, msg) = invalid_key(&with_sensing_2(&format!("offset_mm = {bad}")));
        assert_eq!(key.as_deref(), Some("sensing[2].offset_mm"), "{msg}");
        assert!(msg.contains("finite"), "{msg}");
    }
    let (key, _) = invalid_key(&SINGLE_3.replacen(
        "end_disk = 8",
        "end_disk = 8\nfriction_coefficient = -0.2",
        1,
    ));
    assert_eq!(key.as_deref(), Some("actuating[1].friction_coefficient"));
}

#[test]
fn defaults_and_the_profile_copy_records_what_was_used() {
    let plain = Profile::from_toml_str(SINGLE_3, "p").unwrap();
    assert!(
        plain
            .sensing
            .iter()
            .all(|c| c.gain == 1.0 && c.offset_mm == 0.0)
    );
    assert!(!plain.to_toml_string().contains("gain"));
    let p = Profile::from_toml_str(&with_sensing_2("gain = 1.03\noffset_mm = -0.05"), "p").unwrap();
    assert_eq!((p.sensing[1].gain, p.sensing[1].offset_mm), (1.03, -0.05));
    let copy = p.to_toml_string();
    assert!(
        copy.contains("gain = 1.03") && copy.contains("offset_mm = -0.05"),
        "{copy}"
    );
    assert_eq!(Profile::from_toml_str(&copy, "copy").unwrap(), p);
}

/// The model displacements of single-3 at `t` [mm].
fn model_mm(t: &[f64]) -> Vec<f64> {
    let robot = Robot::from_profile(&Profile::default_builtin());
    solve_equilibrium(&robot, t, None, &SolverOptions::default())
        .unwrap()
        .eval
        .sensing_mm()
}

/// single-3 whose sensing readings have gains (1.03, 1, 0.97) and offsets (0.1, -0.05, 0.2).
fn miscalibrated() -> Profile {
    let mut p = Profile::default_builtin();
    for (c, (a, o)) in p
        .sensing
        .iter_mut()
        .zip([(1.03, 0.1), (1.0, -0.05), (0.97, 0.2)])
    {
        c.gain = a;
        c.offset_mm = o;
    }
    p
}

#[test]
fn stream_pipeline_corrects_before_the_tare_and_logs_the_reading_as_received() {
    let profile = miscalibrated();
    let units = Units::for_profile(&profile);
    let truth = model_mm(&[4.0, 1.0, 0.0]);
    let reading = units.uncorrect(&truth);
    let now = OffsetDateTime::UNIX_EPOCH;
    let mut pipeline = Pipeline::new(&profile, "test", now).unwrap();
    let sample = Sample {
        device_time: None,
        values: reading.clone(),
        received_each: Vec::new(),
    };
    let row = pipeline.row(now, &sample, None, None);
    assert_eq!(row.meta.measured_mm, reading, "the log keeps the reading");
    let t = row.values.expect("estimated").tensions_n;
    for (got, want) in t.iter().zip([4.0, 1.0, 0.0]) {
        assert!((got - want).abs() < 1e-3, "{t:?}");
    }
    let e = pipeline.estimate_of_last_row().unwrap();
    for (got, want) in e.measured_mm.iter().zip(&truth) {
        assert!(
            (got - want).abs() < 1e-9,
            "estimator input {:?}",
            e.measured_mm
        );
    }

    // Tare straight on the corrected reading: the offset is replaced, the gain stays.
    let rest = model_mm(&[0.0, 0.0, 0.0]);
    let zero = units.uncorrect(&rest);
    pipeline.request_tare(TareKind::Unloaded);
    let tared = pipeline.row(
        now,
        &Sample {
            device_time: None,
            values: zero,
            received_each: Vec::new(),
        },
        None,
        None,
    );
    assert!(tared.meta.note.contains("tare unloaded"));
    let again = pipeline.row(now, &sample, None, None);
    let t = again.values.expect("estimated").tensions_n;
    assert!(
        (t[0] - 4.0).abs() < 1e-3 && (t[1] - 1.0).abs() < 1e-3,
        "{t:?}"
    );
    // The logged reading corrects and tares back to what the estimator saw.
    for (got, want) in again.meta.measured_mm.iter().zip(&reading) {
        assert!((got - want).abs() < 1e-9, "{:?}", again.meta.measured_mm);
    }
}

#[test]
fn replayed_readings_in_mm_are_still_corrected() {
    let mut profile = miscalibrated();
    profile.sensing[0].counts_per_mm = Some(400.0);
    let truth = model_mm(&[3.0, 0.0, 2.0]);
    let reading_mm = Units::for_profile(&profile).uncorrect(&truth);
    let now = OffsetDateTime::UNIX_EPOCH;
    let mut pipeline = Pipeline::new(&profile, "replay", now).unwrap();
    pipeline.readings_in_mm();
    let row = pipeline.row(
        now,
        &Sample {
            device_time: None,
            values: reading_mm,
            received_each: Vec::new(),
        },
        None,
        None,
    );
    let t = row.values.expect("estimated").tensions_n;
    for (got, want) in t.iter().zip([3.0, 0.0, 2.0]) {
        assert!((got - want).abs() < 1e-3, "{t:?}");
    }
}

#[test]
fn command_line_and_batch_correct_the_readings() {
    let dir = TempDir::new("calib-reading");
    let profile_path = dir.path().join("bench.toml");
    std::fs::write(&profile_path, miscalibrated().to_toml_string()).unwrap();
    let profile = profile_path.to_str().unwrap();
    let reading = Units::for_profile(&miscalibrated()).uncorrect(&model_mm(&[5.0, 0.0, 0.0]));
    let list: Vec<String> = reading.iter().map(|d| format!("{d:.9}")).collect();
    let (code, out, err) = run_cli(&[
        "estimate",
        "--profile",
        profile,
        "--displacements",
        &list.join(","),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t = floats(&json["tensions_n"]);
    assert!((t[0] - 5.0).abs() < 1e-3 && t[1].abs() < 1e-3, "{t:?}");

    let input = dir.path().join("runs.csv");
    std::fs::write(&input, format!("d1,d2,d3\n{}\n", list.join(","))).unwrap();
    let output = dir.path().join("out.csv");
    let (code, _, err) = run_cli(&[
        "estimate",
        "--profile",
        profile,
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = support::read_csv(&output);
    let t1: f64 = rows[0]["T1"].parse().unwrap();
    assert!((t1 - 5.0).abs() < 1e-3, "T1 = {t1}");
    assert_eq!(
        rows[0]["d1"], list[0],
        "the batch copies the reading as read"
    );
}

#[test]
fn the_apps_manual_entry_is_corrected_and_logged_as_typed() {
    use cablescope::tui::{App, AppOptions, ProfileSource, SteppingClock};
    let dir = TempDir::new("calib-app");
    let reading = Units::for_profile(&miscalibrated()).uncorrect(&model_mm(&[2.0, 0.0, 3.0]));
    let options = AppOptions {
        log_dir: dir.path().to_path_buf(),
        profiles_dir: dir.path().join("none"),
        ..AppOptions::default()
    };
    let clock = SteppingClock::new(
        OffsetDateTime::UNIX_EPOCH,
        std::time::Duration::from_millis(1),
    );
    let mut app = App::new(
        miscalibrated(),
        ProfileSource::File(dir.path().join("bench.toml")),
        options,
        Box::new(clock),
    )
    .unwrap();
    let typed: Vec<String> = reading.iter().map(|d| format!("{d:.6}")).collect();
    let refs: Vec<&str> = typed.iter().map(String::as_str).collect();
    support::fill(&mut app, &refs);
    app.on_key(support::key(crossterm::event::KeyCode::Enter));
    let row = app.rows().last().expect("a row").clone();
    let t = row.values.expect("estimated").tensions_n;
    assert!(
        (t[0] - 2.0).abs() < 0.01 && (t[2] - 3.0).abs() < 0.01,
        "{t:?}"
    );
    let logged: Vec<String> = row
        .meta
        .measured_mm
        .iter()
        .map(|d| format!("{d:.6}"))
        .collect();
    assert_eq!(logged, typed);
    assert!(!app.inputs_changed());
}
