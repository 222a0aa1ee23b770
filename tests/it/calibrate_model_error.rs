//! Issue 21: a calibration counts readings, finds the model error its best parameters leave
//! (docs/model.md, "The model error"), reports the coverage of the estimator's 95 % intervals on
//! rows it did not fit, and `--plan` predicts the sd a calibration will report.

use crate::support::{Rng, readings, rows, write_csv};
use crate::support::{TempDir, calibrate_cli, run_cli};
use cablescope::estimate::calibrate::{CalibrateOptions, FitItem, RunRow, calibrate, plan::plan};
use cablescope::model::{Profile, SolverOptions};

/// The total sigma of rows whose model error `model_error_mm` is drawn anew per reading, with
/// 0.02 mm of instrument noise: statistically one Gaussian of both.
fn total(model_error_mm: f64) -> f64 {
    0.02f64.hypot(model_error_mm)
}

fn options(fit: &[FitItem]) -> CalibrateOptions {
    CalibrateOptions {
        fit: fit.to_vec(),
        ..CalibrateOptions::default()
    }
}

#[test]
fn calibrate_recovers_a_known_model_error_and_reports_none_where_there_is_none() {
    let truth = Profile::builtin("single-3").unwrap();
    let fit = [FitItem::Mu, FitItem::Stiffness, FitItem::Offsets];
    for (model_error, seed) in [(0.1, 21), (0.3, 22)] {
        let runs = rows(&truth, 60, seed, 6.0, total(model_error));
        let c = calibrate(&truth, &runs, &options(&fit), &mut |_, _| {}).unwrap();
        let m = c.model_error;
        println!("model error {model_error}: found {m:?}");
        assert!(
            (m.model_error_mm / model_error - 1.0).abs() < 0.2,
            "{model_error}: found {}",
            m.model_error_mm
        );
        assert!(m.low_mm < m.model_error_mm && m.model_error_mm < m.high_mm);
        assert_eq!(m.dof, 180 - 5);
        // Written to the profile, three digits.
        let written = c.profile.measurement.model_error_mm;
        assert!((written - m.model_error_mm).abs() < 0.001 * m.model_error_mm.max(1.0));
        // The held-out rows are estimated with it: their 95 % intervals hold the applied
        // tensions about as often as they should.
        let cv = c.cross_validation.as_ref().unwrap();
        println!(
            "coverage: uncalibrated {:.1} %, calibrated {:.1} %",
            cv.uncalibrated.coverage_pct, cv.calibrated.coverage_pct
        );
        assert!(cv.calibrated.driven > 50);
        assert!(
            (85.0..=100.0).contains(&cv.calibrated.coverage_pct),
            "{}",
            cv.calibrated.coverage_pct
        );
    }
    let clean = rows(&truth, 60, 23, 6.0, 0.02);
    let c = calibrate(&truth, &clean, &options(&fit), &mut |_, _| {}).unwrap();
    assert_eq!(c.model_error.model_error_mm, 0.0, "{:?}", c.model_error);
    assert_eq!(c.profile.measurement.model_error_mm, 0.0);
    assert!(c.model_error.high_mm > 0.0 && c.model_error.high_mm < 0.02);
}

#[test]
fn short_tables_count_their_readings() {
    // The paper's two-6 table: 3 rows of 6 readings, 18 numbers, buy mu and the six offsets
    // (7 parameters) where counting rows could not buy even one.
    let truth = Profile::builtin("two-6").unwrap();
    let runs = rows(&truth, 3, 31, 5.0, 0.02);
    let c = calibrate(
        &truth,
        &runs,
        &options(&[FitItem::Mu, FitItem::Offsets]),
        &mut |_, _| {},
    )
    .unwrap();
    assert_eq!(c.readings, 18);
    assert_eq!(c.model_error.dof, 18 - 7);
    // The model error alone from the same rows: 18 readings, 18 dof.
    let c = calibrate(&truth, &runs, &options(&[]), &mut |_, _| {}).unwrap();
    assert_eq!(c.model_error.dof, 18);
    assert!(c.parameters.is_empty());
}

/// Rows at the plan's loads, each as many times as it says, read through `truth` with
/// `noise_mm` of Gaussian noise.
fn planned_rows(
    truth: &Profile,
    p: &cablescope::estimate::calibrate::plan::Plan,
    noise_mm: f64,
    seed: u64,
) -> Vec<RunRow> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    for load in &p.loads {
        for _ in 0..load.rows {
            out.push(RunRow {
                readings_mm: readings(truth, &load.tensions_n, &mut rng, noise_mm),
                applied_n: load.tensions_n.clone(),
                origin: load.label.clone(),
            });
        }
    }
    out
}

/// The plan's predicted sd of each parameter against the sd a calibration of rows run at the
/// plan's loads reports.
fn check_plan(name: &str, fit: &[FitItem], model_error_mm: f64, seed: u64) {
    let profile = Profile::builtin(name).unwrap();
    let n = profile.sensing.len();
    let p = plan(
        &profile,
        fit,
        &vec![0.02; n],
        model_error_mm,
        SolverOptions::default(),
    )
    .unwrap();
    assert!(p.determined, "{p:?}");
    let runs = planned_rows(&profile, &p, total(model_error_mm), seed);
    let c = calibrate(&profile, &runs, &options(fit), &mut |_, _| {}).unwrap();
    println!("{name} at {model_error_mm} mm: {} rows", p.rows);
    for want in &p.parameters {
        let got = c.parameters.iter().find(|q| q.key == want.key).unwrap();
        println!(
            "  {}: planned sd {:.5}, calibrated sd {:.5}",
            want.key, want.sd, got.sd
        );
        assert!(
            (got.sd / want.sd - 1.0).abs() <= 0.25,
            "{}: planned {} calibrated {}",
            want.key,
            want.sd,
            got.sd
        );
        assert!(got.determined, "{got:?}");
    }
}

#[test]
fn the_plan_predicts_the_sd_a_calibration_of_its_runs_reports() {
    check_plan("single-3", &[FitItem::Mu, FitItem::Stiffness], 0.0, 41);
    check_plan(
        "two-6",
        &[FitItem::Mu, FitItem::Stiffness, FitItem::Offsets],
        0.0,
        42,
    );
    // With a model error that varies from row to row the plan needs many rows, and the
    // calibration finds that error and the same sd.
    check_plan("single-3", &[FitItem::Mu, FitItem::Stiffness], 0.1, 43);
}

#[test]
fn the_plan_and_the_model_error_on_the_command_line() {
    let plan = |extra: &[&str]| {
        let mut args = vec!["calibrate", "--profile", "single-3", "--plan", "--fit"];
        args.extend(extra);
        run_cli(&args)
    };
    let (code, out, err) = plan(&["mu,stiffness", "--model-error-mm", "0"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("plan for single-3 (fit: mu, stiffness; noise"),
        "{out}"
    );
    assert!(out.contains("sd after"), "{out}");
    let (code, out, err) = plan(&["mu,stiffness", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["model_error_mm"], 0.564);
    assert!(v["rows"].as_u64().unwrap() > 100, "{v}");
    assert!(
        v["notes"][0]
            .as_str()
            .unwrap()
            .contains("does not average out")
    );
    for bad in ["-0.1", "nan", "inf", "11"] {
        let (code, _, err) = plan(&["mu", "--model-error-mm", bad]);
        assert_eq!(code, 2, "{bad}");
        assert!(
            err.starts_with("cablescope: --model-error-mm must be"),
            "{bad}: {err}"
        );
        assert_eq!(err.lines().count(), 1);
    }
    // A calibration writes the model error it finds, with its interval in the comments.
    let dir = TempDir::new("calib-me");
    let input = dir.path().join("runs.csv");
    write_csv(
        &input,
        &rows(
            &Profile::builtin("single-3").unwrap(),
            30,
            51,
            6.0,
            total(0.2),
        ),
    );
    let output = dir.path().join("out.toml");
    let (code, out, err) = calibrate_cli("single-3", &input, &output, &["--fit", "none"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("model error 0."), "{out}");
    assert!(out.contains("95 % coverage (%)"), "{out}");
    let text = std::fs::read_to_string(&output).unwrap();
    assert!(text.contains("# model error 0."), "{text}");
    let written = Profile::from_file(&output)
        .unwrap()
        .measurement
        .model_error_mm;
    assert!((written / 0.2 - 1.0).abs() < 0.25, "{written}");
}

/// `src/estimate/calibrate/model_error.rs`, unit by unit.
mod model_error {
    use cablescope::estimate::calibrate::model_error::*;

    #[test]
    fn the_model_error_makes_chi2_equal_the_degrees_of_freedom() {
        // 0.3 mm residuals on 0.02 mm noise, 8 dof of 10 readings.
        let r = [0.3, -0.3, 0.3, -0.3, 0.3, -0.3, 0.3, -0.3, 0.3, -0.3];
        let e = estimate(&r, &[0.02, 0.02], 8);
        let s2 = 0.02f64.powi(2) + e.model_error_mm.powi(2);
        assert!((10.0 * 0.09 / s2 - 8.0).abs() < 1e-6, "{e:?}");
        assert!(e.low_mm < e.model_error_mm && e.model_error_mm < e.high_mm);
        assert!((e.chi2_noise_only - 10.0 * 0.09 / 0.0004).abs() < 1e-6);
    }

    #[test]
    fn residuals_the_noise_explains_leave_no_model_error() {
        let r = [0.02, -0.01, 0.015, -0.02];
        let e = estimate(&r, &[0.02], 3);
        assert_eq!(e.model_error_mm, 0.0);
        assert_eq!(e.low_mm, 0.0);
        assert!(e.high_mm > 0.0 && e.high_mm.is_finite());
    }

    #[test]
    fn quantiles_are_chi_square() {
        assert!((chi2_quantile(0.999, 1) - 10.828).abs() < 1e-3);
        assert!((chi2_quantile(0.5, 2) - 2.0 * 2f64.ln()).abs() < 1e-9);
    }
}
