//! A calibration holds a bounded number of rows whatever the input's length (issue 22, item 2:
//! 5 000 rows took 830 MB and a million-row log was killed at 24 GB): the rows are read a line
//! at a time into an even sample of at most `MAX_FIT_ROWS`, and each row keeps its shape and
//! displacements only, not the model's evaluation. The peak heap of the test thread while 20 000
//! rows are read and calibrated (the tracking global allocator of this test binary) is about
//! that of 2 000.

use crate::support::alloc::peak_of;
use cablescope::cli::calibrate::{RunsRead, read_runs};
use cablescope::estimate::calibrate::{
    CalibrateOptions, FitItem, MAX_FIT_ROWS, RowSample, calibrate,
};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};

/// A CSV of `rows` runs with known tensions: 40 single-3 loads in turn, each reading a little
/// off the model (the same rows again and again: only their count matters here).
fn runs_csv(rows: usize) -> Vec<u8> {
    let profile = Profile::builtin("single-3").unwrap();
    let robot = Robot::from_profile(&profile);
    let loads: Vec<(Vec<f64>, Vec<f64>)> = (0..40)
        .map(|k| {
            let a = k as f64 * 0.157;
            let t = vec![
                3.0 * a.cos().max(0.0) + 0.5,
                3.0 * (a - 2.1).cos().max(0.0),
                0.0,
            ];
            let eq = solve_equilibrium(&robot, &t, None, &SolverOptions::default()).unwrap();
            (eq.eval.sensing_mm(), t)
        })
        .collect();
    let mut text = String::from("d1,d2,d3,applied_T1,applied_T2,applied_T3\n");
    for i in 0..rows {
        let (d, t) = &loads[i % loads.len()];
        let wobble = 0.02 * ((i as f64) * 0.7).sin();
        text += &format!(
            "{:.5},{:.5},{:.5},{},{},{}\n",
            d[0] + wobble,
            d[1] - wobble,
            d[2],
            t[0],
            t[1],
            t[2]
        );
    }
    text.into_bytes()
}

/// Reads `csv` and calibrates mu and the stiffness from it; the rows fitted and the peak heap.
fn calibrated_peak(csv: &[u8]) -> (usize, usize, i64) {
    let profile = Profile::builtin("single-3").unwrap();
    let options = CalibrateOptions {
        fit: vec![FitItem::Mu, FitItem::Stiffness],
        folds: Some(2),
        ..CalibrateOptions::default()
    };
    let ((fitted, seen), peak) = peak_of(|| {
        let mut read = RunsRead::default();
        let mut sample = RowSample::new(MAX_FIT_ROWS);
        read_runs("runs.csv", csv, &profile, None, &mut read, &mut sample).unwrap();
        let seen = sample.seen();
        let rows = sample.into_rows();
        let c = calibrate(&profile, &rows, &options, &mut |_, _| {}).unwrap();
        (c.rows, seen)
    });
    (fitted, seen, peak)
}

#[test]
fn twenty_thousand_rows_calibrate_in_the_memory_of_two_thousand() {
    let small = runs_csv(2_000);
    let large = runs_csv(20_000);
    let (fitted_small, seen_small, peak_small) = calibrated_peak(&small);
    let (fitted_large, seen_large, peak_large) = calibrated_peak(&large);
    println!(
        "2 000 rows: {fitted_small} fitted, peak {} kB; 20 000 rows: {fitted_large} fitted, \
         peak {} kB",
        peak_small / 1024,
        peak_large / 1024
    );
    assert_eq!((seen_small, seen_large), (2_000, 20_000));
    assert!(fitted_small <= MAX_FIT_ROWS && fitted_large <= MAX_FIT_ROWS);
    assert!(fitted_large >= MAX_FIT_ROWS / 2);
    // Not the 10 times the rows (each row of before kept about 200 kB of model evaluation).
    assert!(
        peak_large < peak_small + peak_small / 4,
        "{peak_small} -> {peak_large} bytes"
    );
    assert!(peak_large < 64 << 20, "{peak_large} bytes");
}

/// `src/estimate/calibrate/mod.rs`, unit by unit.
mod calibrate {
    use cablescope::estimate::calibrate::lm::RunRow;
    use cablescope::estimate::calibrate::*;

    fn row(i: usize) -> RunRow {
        RunRow {
            readings_mm: vec![i as f64],
            applied_n: vec![0.0],
            origin: format!("row {i}"),
        }
    }

    #[test]
    fn a_sample_keeps_every_row_up_to_its_bound_then_an_even_spread() {
        let mut s = RowSample::new(10);
        for i in 0..10 {
            s.push(row(i));
        }
        assert_eq!((s.seen(), s.stride()), (10, 1));
        for i in 10..100_000 {
            s.push(row(i));
        }
        let stride = s.stride();
        let rows = s.into_rows();
        assert!((5..=10).contains(&rows.len()), "{}", rows.len());
        // Every stride-th row from the first on.
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r.readings_mm[0], (k * stride) as f64);
        }
        assert!(rows.len() * stride >= 100_000 / 2);
    }
}
