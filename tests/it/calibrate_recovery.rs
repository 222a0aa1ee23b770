//! `cablescope calibrate` recovers the parameters a robot really has from synthetic runs with
//! known tensions (0.02 mm noise), and the calibrated profile makes the estimator's tensions
//! as good as the true profile's on rows it was not fitted on (issue 11, acceptance).

use crate::support;
use crate::support::{TempDir, calibrate_cli, run_cli};
use crate::support::{changed, rows, write_csv};
use cablescope::estimate::calibrate::{RunRow, TensionErrors, validate::estimate_tensions};
use cablescope::estimate::{Estimator, EstimatorOptions};
use cablescope::model::{Profile, Robot};
use serde_json::Value;

/// Runs `calibrate --json` on `rows` (written as CSV) and returns the report and the profile.
fn calibrated(dir: &TempDir, profile: &str, fit: &str, rows: &[RunRow]) -> (Value, Profile) {
    let input = dir.path().join("runs.csv");
    write_csv(&input, rows);
    let output = dir.path().join("calibrated.toml");
    let (code, out, err) = calibrate_cli(profile, &input, &output, &["--fit", fit, "--json"]);
    assert_eq!(code, 0, "calibrate failed: {err}");
    let report: Value = serde_json::from_str(&out).expect("one JSON object");
    let text = std::fs::read_to_string(&output).unwrap();
    assert!(
        text.starts_with("# Calibrated by cablescope calibrate on "),
        "{text}"
    );
    assert!(text.contains("runs.csv") && text.contains(&format!("({} rows", rows.len())));
    assert!(text.contains("# RMS per channel (mm): before "), "{text}");
    (
        report,
        Profile::from_file(&output).expect("the output loads"),
    )
}

fn parameter(report: &Value, key: &str) -> (f64, f64) {
    let p = report["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == key)
        .unwrap_or_else(|| panic!("no parameter {key} in {report}"));
    assert_eq!(p["determined"], true, "{p}");
    eprintln!("{key} = {} +- {}", p["after"], p["sd"]);
    (p["after"].as_f64().unwrap(), p["sd"].as_f64().unwrap())
}

/// The 95th percentile of the estimator's tension errors on `rows` with `profile`.
fn p95(profile: &Profile, rows: &[RunRow]) -> f64 {
    let estimator =
        Estimator::new(Robot::from_profile(profile), EstimatorOptions::default()).unwrap();
    let estimates: Vec<Option<Vec<f64>>> = rows
        .iter()
        .map(|r| estimate_tensions(&estimator, profile, &r.readings_mm))
        .collect();
    let applied: Vec<Vec<f64>> = rows.iter().map(|r| r.applied_n.clone()).collect();
    let e = TensionErrors::new(&applied, &estimates);
    assert_eq!(e.failed, 0);
    e.p95_n
}

/// The acceptance on 40 other rows: calibrated within 1.2x of the truth, and at least 3 times
/// better than uncalibrated.
fn judge(name: &str, truth: &Profile, calibrated: &Profile, seed: u64) -> (f64, f64, f64) {
    let test = rows(truth, 40, seed, 8.0, 0.02);
    let (cal, tru, unc) = (
        p95(calibrated, &test),
        p95(truth, &test),
        p95(&Profile::builtin(name).unwrap(), &test),
    );
    assert!(
        cal <= 1.2 * tru,
        "calibrated p95 {cal} N, true profile {tru} N"
    );
    assert!(
        3.0 * cal <= unc,
        "calibrated p95 {cal} N, uncalibrated {unc} N"
    );
    (cal, tru, unc)
}

fn cross_validation(report: &Value, folds: u64) -> (f64, f64) {
    let cv = &report["cross_validation"];
    assert_eq!(cv["folds"], folds);
    assert_eq!(cv["failed_folds"], 0);
    assert_eq!(cv["rows"].as_array().unwrap().len(), 60);
    (
        cv["uncalibrated"]["p95_n"].as_f64().unwrap(),
        cv["calibrated"]["p95_n"].as_f64().unwrap(),
    )
}

#[test]
fn single_3_mu_stiffness_offsets() {
    let dir = TempDir::new("calib-single3");
    let truth = changed("single-3", &[0.22], 0.85, &[0.10, -0.05, 0.0]);
    let fitted = rows(&truth, 60, 1, 8.0, 0.02);
    let (report, calibrated) = calibrated(&dir, "single-3", "mu,stiffness,offsets", &fitted);

    let (mu, _) = parameter(&report, "mu");
    let (k, k_sd) = parameter(&report, "stiffness_scale");
    assert!((mu - 0.22).abs() < 0.015, "mu {mu}");
    assert!((k / 0.85 - 1.0).abs() < 0.02, "stiffness scale {k}");
    assert!(k_sd < 0.01, "stiffness sd {k_sd}");
    for (j, want) in [0.10, -0.05, 0.0].iter().enumerate() {
        let (o, _) = parameter(&report, &format!("offset_mm_{}", j + 1));
        assert!((o - want).abs() < 0.01, "offset {} = {o}", j + 1);
        assert!((calibrated.sensing[j].offset_mm - o).abs() < 1e-6);
    }
    assert!((calibrated.environment.friction_coefficient - mu).abs() < 1e-6);
    // The fit explains the rows down to the noise: chi2/dof near 1, RMS near 0.02 mm.
    let after = report["after"]["chi2_per_dof"].as_f64().unwrap();
    let before = report["before"]["chi2_per_dof"].as_f64().unwrap();
    assert!((0.6..1.5).contains(&after), "chi2/dof after {after}");
    // Before, weighed as the estimator weighs them with the built-in profile (its 0.564 mm
    // model error almost hides the parameters' error: chi2/dof 1.8).
    assert!(before > 1.5, "chi2/dof before {before}");
    // The noise alone explains what the calibrated model leaves: no model error.
    assert_eq!(report["model_error"]["model_error_mm"], 0.0, "{report}");
    assert_eq!(calibrated.measurement.model_error_mm, 0.0);
    for rms in support::floats(&report["after"]["rms_mm"]) {
        assert!(rms < 0.03, "RMS after {rms}");
    }
    let (unc, cal) = cross_validation(&report, 5);
    assert!(
        3.0 * cal < unc,
        "5-fold p95: uncalibrated {unc}, calibrated {cal}"
    );

    let (cal, tru, unc) = judge("single-3", &truth, &calibrated, 2);
    eprintln!(
        "single-3 p95 on 40 new rows: calibrated {cal:.4} N, true {tru:.4} N, uncalibrated {unc:.4} N"
    );

    // The written profile works with --profile.
    let (code, _, err) = run_cli(&[
        "estimate",
        "--profile",
        dir.path().join("calibrated.toml").to_str().unwrap(),
        "--displacements",
        "9.2,-4.3,-4.4",
    ]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn two_6_mu_per_segment_stiffness_offsets() {
    let dir = TempDir::new("calib-two6");
    let offsets = [0.10, -0.05, 0.0, 0.05, -0.10, 0.02];
    let truth = changed("two-6", &[0.22, 0.22], 0.85, &offsets);
    let fitted = rows(&truth, 60, 3, 8.0, 0.02);
    let (report, calibrated) =
        calibrated(&dir, "two-6", "mu-per-segment,stiffness,offsets", &fitted);
    for s in 1..=2 {
        let (mu, _) = parameter(&report, &format!("mu_segment_{s}"));
        assert!((mu - 0.22).abs() < 0.015, "mu of segment {s}: {mu}");
        // Written as each cable's own friction coefficient (cables 1-3 and 4-6).
        for c in &calibrated.actuating[3 * (s - 1)..3 * s] {
            assert!((c.friction_coefficient.unwrap() - mu).abs() < 1e-6, "{c:?}");
        }
    }
    let (k, _) = parameter(&report, "stiffness_scale");
    assert!((k / 0.85 - 1.0).abs() < 0.02, "stiffness scale {k}");
    for (j, want) in offsets.iter().enumerate() {
        let (o, _) = parameter(&report, &format!("offset_mm_{}", j + 1));
        assert!((o - want).abs() < 0.01, "offset {} = {o}", j + 1);
    }
    let (unc, cal) = cross_validation(&report, 5);
    assert!(
        3.0 * cal < unc,
        "5-fold p95: uncalibrated {unc}, calibrated {cal}"
    );
    let (cal, tru, unc) = judge("two-6", &truth, &calibrated, 4);
    eprintln!(
        "two-6 p95 on 40 new rows: calibrated {cal:.4} N, true {tru:.4} N, uncalibrated {unc:.4} N"
    );
}

#[test]
fn a_gain_on_cable_1_is_recovered() {
    let dir = TempDir::new("calib-gain");
    let mut truth = Profile::builtin("single-3").unwrap();
    truth.sensing[0].gain = 1.03;
    truth.sensing[1].offset_mm = 0.04;
    let fitted = rows(&truth, 60, 5, 8.0, 0.02);
    let (report, calibrated) = calibrated(&dir, "single-3", "gains,offsets", &fitted);
    let (a1, _) = parameter(&report, "gain_1");
    assert!((a1 - 1.03).abs() < 0.005, "gain 1 = {a1}");
    for j in [2, 3] {
        let (a, _) = parameter(&report, &format!("gain_{j}"));
        assert!((a - 1.0).abs() < 0.005, "gain {j} = {a}");
    }
    let (o2, _) = parameter(&report, "offset_mm_2");
    assert!((o2 - 0.04).abs() < 0.01, "offset 2 = {o2}");
    assert!((calibrated.sensing[0].gain - a1).abs() < 1e-6);
    // Gains alone (stiffness not fitted) are absolute: no note about a geometric mean.
    assert!(report["notes"].as_array().unwrap().is_empty());
}
