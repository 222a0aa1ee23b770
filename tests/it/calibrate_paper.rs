//! The paper's measured tables (tests/fixtures/paper_tables.json), each robot's rows
//! calibrated leave-one-out with `--fit mu,stiffness`: the estimator's tension errors on the
//! row left out, uncalibrated and calibrated, next to the paper's own (README, "Calibrating a
//! robot"). The figures asserted are the measured ones the README reports.

use cablescope::estimate::calibrate::{
    CalibrateOptions, Calibration, FitItem, RunRow, TensionErrors, calibrate,
};
use cablescope::model::Profile;

/// The rows of `profile` in the fixture, with the paper's estimates.
fn table(profile: &str) -> (Vec<RunRow>, Vec<Vec<f64>>) {
    let fixture: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/paper_tables.json")).unwrap();
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let mut rows = Vec::new();
    let mut paper = Vec::new();
    for t in ["table2", "table3"] {
        for (i, case) in fixture[t].as_array().unwrap().iter().enumerate() {
            if case["profile"] != profile {
                continue;
            }
            rows.push(RunRow {
                readings_mm: numbers(&case["measured_mm"]),
                applied_n: numbers(&case["applied_n"]),
                origin: format!("{t} case {}", i + 1),
            });
            paper.push(numbers(&case["paper_estimate_n"]));
        }
    }
    (rows, paper)
}

fn leave_one_out(profile: &str) -> (Calibration, TensionErrors) {
    let (rows, paper) = table(profile);
    assert_eq!(rows.len(), 3);
    let options = CalibrateOptions {
        fit: vec![FitItem::Mu, FitItem::Stiffness],
        ..CalibrateOptions::default()
    };
    let c = calibrate(
        &Profile::builtin(profile).unwrap(),
        &rows,
        &options,
        &mut |_, _| {},
    )
    .unwrap();
    let applied: Vec<Vec<f64>> = rows.iter().map(|r| r.applied_n.clone()).collect();
    // The paper's estimates printed a negative tension now and then: its error all the same.
    let paper_errors =
        TensionErrors::new(&applied, &paper.into_iter().map(Some).collect::<Vec<_>>());
    (c, paper_errors)
}

/// Relative mean and largest error [%] of the paper, uncalibrated and calibrated (the README's
/// table), and the largest error in N of the calibrated estimates.
const MEASURED: [(&str, [f64; 6]); 3] = [
    ("single-3", [3.98, 10.44, 5.05, 11.90, 7.58, 19.67]),
    ("single-4", [2.90, 10.90, 2.79, 10.19, 2.64, 9.48]),
    ("two-6", [3.00, 4.95, 2.08, 4.26, 5.36, 12.33]),
];

#[test]
fn paper_tables_leave_one_out() {
    for (profile, want) in MEASURED {
        let (c, paper) = leave_one_out(profile);
        let cv = c
            .cross_validation
            .as_ref()
            .expect("leave-one-out under 10 rows");
        assert_eq!(cv.folds, 3);
        assert_eq!(
            (
                cv.failed_folds,
                cv.uncalibrated.failed,
                cv.calibrated.failed
            ),
            (0, 0, 0)
        );
        let got = [
            paper.relative_mean_pct,
            paper.relative_max_pct,
            cv.uncalibrated.relative_mean_pct,
            cv.uncalibrated.relative_max_pct,
            cv.calibrated.relative_mean_pct,
            cv.calibrated.relative_max_pct,
        ];
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() < 0.01,
                "{profile}: measured {got:.2?}, README {want:?}"
            );
        }
        // Three rows do not determine mu beside the stiffness, and the report says so.
        let mu = c.parameters.iter().find(|p| p.key == "mu").unwrap();
        assert!(!mu.determined, "{profile}: {mu:?}");
        assert!(
            c.warnings.iter().any(|w| w.parameters == ["mu"]),
            "{profile}: {:?}",
            c.warnings
        );
    }
}
