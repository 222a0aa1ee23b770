//! What the rows cannot determine: gains relative to the stiffness, a channel that a run never
//! moves, and too few rows for the parameters (issue 11, acceptance).

use crate::support;
use crate::support::{Rng, readings, rows, write_csv};
use crate::support::{TempDir, calibrate_cli};
use cablescope::estimate::calibrate::{
    CalibrateError, CalibrateOptions, FitItem, RunRow, calibrate,
};
use cablescope::model::Profile;

#[test]
fn stiffness_and_gains_hold_the_geometric_mean_and_say_why() {
    let mut truth = support::changed("single-3", &[0.15], 0.9, &[0.0; 3]);
    truth.sensing[0].gain = 1.03;
    truth.sensing[2].gain = 0.98;
    let fitted = rows(&truth, 40, 11, 8.0, 0.02);
    let dir = TempDir::new("calib-relative");
    let input = dir.path().join("runs.csv");
    write_csv(&input, &fitted);
    let output = dir.path().join("out.toml");
    let (code, out, err) = calibrate_cli(
        "single-3",
        &input,
        &output,
        &["--fit", "stiffness,gains", "--json"],
    );
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let notes = report["notes"].as_array().unwrap();
    assert_eq!(notes.len(), 1, "{report}");
    let note = notes[0].as_str().unwrap();
    assert!(note.contains("geometric mean is held at 1"), "{note}");
    assert!(note.contains("stiffness"), "the note says why: {note}");
    let p = Profile::from_file(&output).unwrap();
    let product: f64 = p.sensing.iter().map(|c| c.gain).product();
    assert!((product - 1.0).abs() < 1e-5, "gains {:?}", p.sensing);
    // The relative gains are the true ones over their geometric mean.
    let mean = (1.03f64 * 0.98).powf(1.0 / 3.0);
    for (c, a) in p.sensing.iter().zip([1.03, 1.0, 0.98]) {
        assert!(
            (c.gain - a / mean).abs() < 0.005,
            "gain {} vs {}",
            c.gain,
            a / mean
        );
    }
}

/// `count` rows of single-4 with only cable 1 pulling, `lo..=hi` N.
fn cable_1_alone(truth: &Profile, count: usize, lo: f64, hi: f64) -> Vec<RunRow> {
    let mut rng = Rng::new(21);
    (0..count)
        .map(|i| {
            let mut t = vec![0.0; truth.actuating.len()];
            t[0] = lo + (hi - lo) * i as f64 / (count - 1) as f64;
            RunRow {
                readings_mm: readings(truth, &t, &mut rng, 0.02),
                applied_n: t,
                origin: format!("row {}", i + 1),
            }
        })
        .collect()
}

#[test]
fn a_run_pulling_only_cable_1_cannot_tell_the_gain_of_cable_2() {
    // single-4: sensing cable 2 sits at 90 degrees, on the neutral axis of the bend that
    // cable 1 (at 0 degrees) makes, so its reading hardly changes in such a run.
    let profile = Profile::builtin("single-4").unwrap();
    let fitted = cable_1_alone(&profile, 10, 2.0, 5.0);
    let options = CalibrateOptions {
        fit: vec![FitItem::Gains, FitItem::Offsets],
        folds: Some(2),
        ..CalibrateOptions::default()
    };
    let c = calibrate(&profile, &fitted, &options, &mut |_, _| {}).unwrap();
    let gain_2 = c.parameters.iter().find(|p| p.key == "gain_2").unwrap();
    assert!(!gain_2.determined && gain_2.sd > 0.1, "{gain_2:?}");
    let gain_1 = c.parameters.iter().find(|p| p.key == "gain_1").unwrap();
    assert!(gain_1.determined && gain_1.sd < 0.01, "{gain_1:?}");
    let w = c
        .warnings
        .iter()
        .find(|w| w.parameters == ["gain_2"])
        .unwrap_or_else(|| panic!("no warning for gain 2: {:?}", c.warnings));
    assert!(
        w.message
            .starts_with("the gain of sensing cable 2 is not determined"),
        "{}",
        w.message
    );
    // The run named moves cable 2's channel: one that pulls cable 2 (at 120 degrees).
    assert!(
        w.message.contains("add a run pulling cable"),
        "{}",
        w.message
    );
    assert!(
        w.message.contains("pulling cable 2 alone") || w.message.contains("cables 1 and 2"),
        "{}",
        w.message
    );
    // Cable 1's own channel is determined: no warning names its gain.
    assert!(!c.warnings.iter().any(|w| w.parameters == ["gain_1"]));
}

#[test]
fn two_rows_cannot_fit_eight_parameters() {
    // mu, stiffness, roll, 3 offsets and 3 gains held to a geometric mean of 1: 8 parameters,
    // and 2 rows of 3 readings are 6 numbers (docs/model.md: parameters are counted in readings).
    let profile = Profile::builtin("single-3").unwrap();
    let fitted = rows(&profile, 2, 31, 6.0, 0.02);
    let dir = TempDir::new("calib-few");
    let input = dir.path().join("runs.csv");
    write_csv(&input, &fitted);
    let output = dir.path().join("out.toml");
    let (code, out, err) = calibrate_cli(
        "single-3",
        &input,
        &output,
        &["--fit", "mu,stiffness,gravity-roll,offsets,gains"],
    );
    assert_eq!(code, 2, "{out}{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(
            "cablescope: 6 readings (2 rows with known tensions) cannot determine 8 parameters"
        ),
        "{err}"
    );
    assert!(out.is_empty(), "{out}");
    assert!(!output.exists(), "nothing is written");
    // The library says the same.
    let options = CalibrateOptions {
        fit: vec![
            FitItem::Mu,
            FitItem::Stiffness,
            FitItem::GravityRoll,
            FitItem::Offsets,
            FitItem::Gains,
        ],
        ..CalibrateOptions::default()
    };
    assert_eq!(
        calibrate(&profile, &fitted, &options, &mut |_, _| {}).unwrap_err(),
        CalibrateError::TooFewReadings {
            readings: 6,
            rows: 2,
            params: 8
        }
    );
    // Three rows are 9 readings: enough to try 8 parameters, which the warnings then judge.
    let three = rows(&profile, 3, 31, 6.0, 0.02);
    let c = calibrate(&profile, &three, &options, &mut |_, _| {}).unwrap();
    assert_eq!(c.readings, 9);
    assert!(
        c.parameters.iter().any(|p| !p.determined),
        "{:?}",
        c.parameters
    );
}
