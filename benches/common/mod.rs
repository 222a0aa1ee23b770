//! Setup shared by the estimator benchmarks: a built-in profile's estimator and the model's
//! sensing displacements at given tensions, and the time of a tracked stream.
#![allow(dead_code)]

use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice, Tracker};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The estimator of built-in profile `name` with default options.
pub fn estimator(name: &str) -> Estimator {
    Estimator::new(
        Robot::from_profile(&Profile::builtin(name).unwrap()),
        EstimatorOptions::with_readings(None, Some(0.0)),
    )
    .unwrap()
}

/// The model's sensing displacements [mm] at actuating tensions `t` [N].
pub fn sensing_mm(est: &Estimator, t: &[f64]) -> Vec<f64> {
    let eq =
        solve_equilibrium(est.robot(), t, Some(est.rest()), &SolverOptions::default()).unwrap();
    eq.eval.sensing_mm()
}

/// The estimator of built-in profile `name` with a motor encoder on every actuating cable
/// (0.02 mm, the sensing cables' noise).
pub fn estimator_with_encoders(name: &str) -> Estimator {
    let mut profile = Profile::builtin(name).unwrap();
    for cable in &mut profile.actuating {
        cable.encoder_noise_mm = Some(0.02);
    }
    Estimator::new(
        Robot::from_profile(&profile),
        EstimatorOptions::with_readings(None, Some(0.0)),
    )
    .unwrap()
}

/// The model's readings of every channel at actuating tensions `t` [N].
pub fn readings(est: &Estimator, t: &[f64]) -> Vec<f64> {
    let eq =
        solve_equilibrium(est.robot(), t, Some(est.rest()), &SolverOptions::default()).unwrap();
    eq.eval.readings.as_slice().to_vec()
}

/// `iters` tracked samples alternating between `a` and `b`, after a warm-up round.
pub fn tracked(est: &Estimator, a: &[f64], b: &[f64], iters: u64) -> Duration {
    let mut tracker = Tracker::new();
    for d in [a, b, a] {
        tracker.estimate(est, d, &SlackChoice::Auto).unwrap();
    }
    let started = Instant::now();
    for i in 0..iters {
        let d = if i % 2 == 0 { b } else { a };
        let e = tracker
            .estimate(est, black_box(d), &SlackChoice::Auto)
            .unwrap();
        black_box(e.tensions_n[0]);
    }
    started.elapsed()
}
