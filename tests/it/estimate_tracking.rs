//! Tracking a stream: warm starts keep the previous slack choice while it fits, and the full
//! search takes over when the bending direction crosses into another sector.

use crate::support::noise_only;
use cablescope::estimate::{Estimate, SlackChoice};
use cablescope::model::{SolverOptions, solve_equilibrium};

/// Tensions that bend towards `phi` with strength 3 N, split over the cables of its sector.
fn sweep_tensions(phi: f64) -> Vec<f64> {
    (0..3)
        .map(|j| {
            let kappa = std::f64::consts::TAU * j as f64 / 3.0;
            (3.0 * (phi - kappa).cos()).max(0.0)
        })
        .collect()
}

#[test]
fn a_sweep_through_every_sector_is_tracked_without_locking_in() {
    let est = noise_only("single-3", None);
    let steps = 360;
    let mut prev: Option<Estimate> = None;
    let mut searches = 0;
    let mut worst: f64 = 0.0;
    for i in 0..=steps {
        let phi = std::f64::consts::TAU * i as f64 / steps as f64;
        let t = sweep_tensions(phi);
        let eq = solve_equilibrium(est.robot(), &t, Some(est.rest()), &SolverOptions::default())
            .unwrap();
        let d = eq.eval.sensing_mm();
        let e = est.estimate(&d, &SlackChoice::Auto, prev.as_ref()).unwrap();
        if e.searched {
            searches += 1;
        }
        for (a, b) in e.tensions_n.iter().zip(&t) {
            worst = worst.max((a - b).abs());
        }
        // Noise-free readings: a zero cable that would pull promises a chi2 gain above 10.83
        // (at 0.02 mm noise) long before its tension reaches 0.1 N.
        assert!(
            t[e.slack[0]] < 0.1,
            "step {i}: loaded cable {} taken as slack (T = {t:?})",
            e.slack[0] + 1
        );
        prev = Some(e);
    }
    println!("{steps} steps: {searches} full searches, worst tension error {worst:.2e} N");
    assert!(worst < 0.1, "worst tension error {worst}");
    // The sector changes at every cable angle and in between; searches stay a small fraction.
    assert!(searches <= steps / 6, "{searches} full searches");
    assert!(searches >= 3, "the sector changes must trigger searches");
}
