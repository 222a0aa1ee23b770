//! The tracker's joint Gauss-Newton against the nested fit (issue 13): on trajectories through
//! every bending sector, tracking every row with [`Tracker`] gives the tensions of
//! [`Estimator::estimate`] warm-started from its own previous estimate within 1e-6 N, the same
//! slack choices, and the tracking rule searches again on exactly the same rows.

use crate::support::noise_only;
use cablescope::estimate::{Estimate, Estimator, EstimatorOptions, SlackChoice, Tracker};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use std::f64::consts::TAU;

/// Tensions of strength `strength` bending towards `phi`, split over the two cables (at angles
/// `offset + 120 j`) of its sector.
fn sector_tensions(phi: f64, offset_deg: f64, strength: f64) -> [f64; 3] {
    std::array::from_fn(|j| {
        let kappa = (offset_deg + 120.0 * j as f64).to_radians();
        (strength * (phi - kappa).cos()).max(0.0)
    })
}

/// Deterministic noise of about `amp` mm (a linear congruential sequence).
fn noise(state: &mut u64, amp: f64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * amp
}

fn readings(est: &Estimator, tensions: &[Vec<f64>], amp: f64) -> Vec<Vec<f64>> {
    let mut state = 7;
    tensions
        .iter()
        .map(|t| {
            let eq = solve_equilibrium(est.robot(), t, Some(est.rest()), &SolverOptions::default())
                .unwrap();
            eq.eval
                .sensing_mm()
                .iter()
                .map(|d| d + noise(&mut state, amp))
                .collect()
        })
        .collect()
}

/// Runs `rows` both ways and checks they agree; returns the tracker's statistics.
fn compare(est: &Estimator, rows: &[Vec<f64>]) -> cablescope::estimate::tracker::TrackerStats {
    let mut nested: Option<Estimate> = None;
    let mut tracker = Tracker::new();
    let tol = est.options().solver.residual_tol;
    for (i, d) in rows.iter().enumerate() {
        let a = est
            .estimate(d, &SlackChoice::Auto, nested.as_ref())
            .unwrap();
        let b = tracker.estimate(est, d, &SlackChoice::Auto).unwrap();
        assert!(a.converged() && b.converged(), "row {i}");
        assert_eq!(
            a.searched, b.searched,
            "row {i}: searched again on one side only"
        );
        // The cables held at zero: which of two zero cables of a segment is called slack and
        // which pinned may differ between the two fits (the same state).
        let zero = |e: &Estimate| {
            let mut z: Vec<usize> = e.slack.iter().chain(&e.pinned).copied().collect();
            z.sort_unstable();
            z
        };
        assert_eq!(zero(&a), zero(b), "row {i}: cables at zero");
        for (j, (x, y)) in a.tensions_n.iter().zip(&b.tensions_n).enumerate() {
            assert!(
                (x - y).abs() < 1e-6,
                "row {i}, T{}: nested {x} N, tracked {y} N",
                j + 1
            );
        }
        assert_eq!(a.dof, b.dof, "row {i}");
        assert!(
            (a.chi2 - b.chi2).abs() < 1e-6 * (1.0 + a.chi2),
            "row {i}: chi2"
        );
        // The logged shape is an equilibrium.
        let eq = b.equilibrium.as_ref().unwrap();
        assert!(eq.residual <= tol, "row {i}: residual {}", eq.residual);
        for (x, y) in a.tip_mm.iter().zip(&b.tip_mm) {
            assert!((x - y).abs() < 1e-6, "row {i}: tip {x} vs {y} mm");
        }
        nested = Some(a);
    }
    tracker.stats()
}

#[test]
fn single_3_sweep_tracks_like_the_nested_fit() {
    let est = noise_only("single-3", None);
    let steps = 240;
    let tensions: Vec<Vec<f64>> = (0..=steps)
        .map(|i| sector_tensions(TAU * i as f64 / steps as f64, 0.0, 3.0).to_vec())
        .collect();
    let stats = compare(&est, &readings(&est, &tensions, 0.01));
    println!("single-3: {stats:?}");
    // The joint fit carries the stream; the sector changes are searched.
    assert!(stats.joint > steps * 3 / 4, "{stats:?}");
    assert!(stats.searched >= 2, "{stats:?}");
    assert_eq!(stats.cold, 1, "{stats:?}");
}

#[test]
fn two_6_trajectory_tracks_like_the_nested_fit() {
    let est = noise_only("two-6", None);
    let steps = 160;
    let tensions: Vec<Vec<f64>> = (0..=steps)
        .map(|i| {
            let phi = TAU * i as f64 / steps as f64;
            let mut t = sector_tensions(phi, 0.0, 2.0).to_vec();
            t.extend(sector_tensions(0.5 - 0.7 * phi, 60.0, 2.5));
            t
        })
        .collect();
    let stats = compare(&est, &readings(&est, &tensions, 0.01));
    println!("two-6: {stats:?}");
    assert!(stats.joint > steps / 2, "{stats:?}");
    assert!(stats.searched >= 3, "{stats:?}");
}

#[test]
fn a_noise_change_between_samples_fits_with_the_new_noise() {
    // The tracker reuses the previous sample's linearization for its first step; the app can
    // change the noise (`n`) between samples, so a sample after the change must be the fit
    // weighed by the new noise: the nested fit with that noise from the same warm estimate.
    let robot = Robot::from_profile(&Profile::builtin("single-3").unwrap());
    let per_channel = |sigma: Vec<f64>| {
        Estimator::new(
            robot.clone(),
            EstimatorOptions {
                noise: cablescope::estimate::Noise::PerChannel(sigma),
                ..EstimatorOptions::with_readings(None, Some(0.0))
            },
        )
        .unwrap()
    };
    let before = per_channel(vec![0.02, 0.02, 0.02]);
    let after = per_channel(vec![0.01, 0.04, 0.02]);
    // Readings a little off the model (one degree of freedom), so that the weights matter. The
    // last reading repeats the one before: weighed by the old noise, the first step from the
    // warm estimate would be zero and the fit would stop there, at the old noise's answer.
    let mut rows = readings(&before, &[vec![3.0, 1.0, 0.0], vec![3.02, 1.0, 0.0]], 0.015);
    rows.push(rows[1].clone());
    let mut tracker = Tracker::new();
    tracker
        .estimate(&before, &rows[0], &SlackChoice::Auto)
        .unwrap();
    tracker
        .estimate(&before, &rows[1], &SlackChoice::Auto)
        .unwrap();
    let warm = tracker.warm().unwrap().clone();
    let tracked = tracker
        .estimate(&after, &rows[2], &SlackChoice::Auto)
        .unwrap()
        .clone();
    let nested = after
        .estimate(&rows[2], &SlackChoice::Auto, Some(&warm))
        .unwrap();
    let same_noise = before
        .estimate(&rows[2], &SlackChoice::Auto, Some(&warm))
        .unwrap();
    assert_eq!(tracked.slack, nested.slack);
    assert_eq!(tracked.sigma_mm, vec![0.01, 0.04, 0.02]);
    assert!(
        !tracked.searched,
        "the sample must be tracked, not searched"
    );
    for j in 0..3 {
        assert!(
            (tracked.tensions_n[j] - nested.tensions_n[j]).abs() < 1e-6,
            "T{}: tracked {} vs nested {}",
            j + 1,
            tracked.tensions_n[j],
            nested.tensions_n[j]
        );
    }
    // And the weights did matter: the old noise gives other tensions.
    let moved = (0..3)
        .map(|j| (same_noise.tensions_n[j] - nested.tensions_n[j]).abs())
        .fold(0.0, f64::max);
    assert!(
        moved > 1e-4,
        "the noise change moved the tensions by only {moved} N"
    );
}
