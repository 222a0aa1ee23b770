//! Timed calibration runs (issue 11, "Speed"): a 60-row single-3 calibration with 5 folds
//! (target under 5 s) and 200 rows of two-6 (target under 60 s), each run 3 times; prints the
//! wall times. `cargo bench --bench calibrate`. Synthetic rows as the tests make them.

#[path = "../tests/support/rng.rs"]
mod rng;

#[path = "../tests/support/calibrate.rs"]
mod calibrate_support;

use cablescope::estimate::calibrate::{CalibrateOptions, FitItem, calibrate};
use cablescope::model::Profile;
use calibrate_support::{changed, rows};
use std::time::Instant;

fn time(
    label: &str,
    target_s: f64,
    profile: &str,
    truth: &Profile,
    count: usize,
    fit: Vec<FitItem>,
) {
    let rows = rows(truth, count, 1, 8.0, 0.02);
    let base = Profile::builtin(profile).unwrap();
    let options = CalibrateOptions {
        fit,
        folds: Some(5),
        ..CalibrateOptions::default()
    };
    let mut times = Vec::new();
    for _ in 0..3 {
        let t0 = Instant::now();
        let c = calibrate(&base, &rows, &options, &mut |_, _| {}).expect("calibrates");
        times.push(t0.elapsed().as_secs_f64());
        assert_eq!(c.cross_validation.map(|cv| cv.folds), Some(5));
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{label}: median {:.2} s (min {:.2} s, max {:.2} s; target {target_s} s)",
        times[1], times[0], times[2]
    );
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    time(
        "calibrate single-3, 60 rows, mu,stiffness,offsets, 5 folds",
        5.0,
        "single-3",
        &changed("single-3", &[0.22], 0.85, &[0.10, -0.05, 0.0]),
        60,
        vec![FitItem::Mu, FitItem::Stiffness, FitItem::Offsets],
    );
    time(
        "calibrate two-6, 200 rows, mu-per-segment,stiffness,offsets, 5 folds",
        60.0,
        "two-6",
        &changed(
            "two-6",
            &[0.22, 0.22],
            0.85,
            &[0.10, -0.05, 0.0, 0.05, -0.10, 0.02],
        ),
        200,
        vec![FitItem::MuPerSegment, FitItem::Stiffness, FitItem::Offsets],
    );
}
