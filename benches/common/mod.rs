//! Setup shared by the estimator benchmarks: a built-in profile's estimator and the model's
//! sensing displacements at given tensions.
#![allow(dead_code)]

use cablescope::estimate::{Estimator, EstimatorOptions};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};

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
