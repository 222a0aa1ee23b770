//! The estimator of a built-in profile, and the bending sweep of issue 10 for the estimator's
//! statistical tests.

use super::Rng;
use cablescope::estimate::{Estimator, EstimatorOptions};
use cablescope::model::{Equilibrium, Profile, Robot, SolverOptions, solve_equilibrium};

/// The estimator of built-in profile `name` with `options`.
pub fn estimator(name: &str, options: EstimatorOptions) -> Estimator {
    Estimator::new(
        Robot::from_profile(&Profile::builtin(name).unwrap()),
        options,
    )
    .unwrap()
}

/// The estimator of built-in profile `name` weighing the readings by their noise alone: every
/// channel's noise `noise_mm` (None: the profile's) and no model error.
pub fn noise_only(name: &str, noise_mm: Option<f64>) -> Estimator {
    estimator(name, EstimatorOptions::with_readings(noise_mm, Some(0.0)))
}

/// The value at fraction `p` of sorted `values` (nearest rank).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The sweep's tensions at bending direction `phi`: cable `i` of the proximal segment pulls
/// `a max(0, cos(phi - kappa_i))`, a cable of the distal segment two thirds of that.
pub fn sweep_tensions(robot: &Robot, a: f64, phi: f64) -> Vec<f64> {
    robot
        .actuating
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let kappa = c.h[1].atan2(c.h[0]);
            let segment = robot.segments.iter().position(|s| s.contains(&j)).unwrap();
            let scale = if segment == 0 { 1.0 } else { 2.0 / 3.0 };
            scale * a * (phi - kappa).cos().max(0.0)
        })
        .collect()
}

/// The model's sensing displacements [mm] at tensions `t`, warm-started from `warm`.
pub fn forward(est: &Estimator, t: &[f64], warm: Option<&Equilibrium>) -> Equilibrium {
    solve_equilibrium(
        est.robot(),
        t,
        Some(warm.unwrap_or(est.rest())),
        &SolverOptions::default(),
    )
    .unwrap()
}

/// The model's sensing displacements [mm] at tensions `t`, each with Gaussian noise of
/// `noise_mm` drawn from `rng`; the solution is warm-started from `warm` and left there for
/// the next reading.
pub fn noisy_sensing(
    est: &Estimator,
    t: &[f64],
    warm: &mut Option<Equilibrium>,
    noise_mm: f64,
    rng: &mut Rng,
) -> Vec<f64> {
    let eq = forward(est, t, warm.as_ref());
    let d = eq
        .eval
        .sensing_mm()
        .iter()
        .map(|d| d + noise_mm * rng.normal())
        .collect();
    *warm = Some(eq);
    d
}

/// `rows` readings of one turn of the bending direction at amplitude `a`, with Gaussian noise
/// of `noise_mm`: (true tensions, readings [mm]).
pub fn sweep(
    est: &Estimator,
    a: f64,
    rows: usize,
    noise_mm: f64,
    rng: &mut Rng,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut warm: Option<Equilibrium> = None;
    (0..rows)
        .map(|i| {
            let phi = std::f64::consts::TAU * i as f64 / rows as f64;
            let t = sweep_tensions(est.robot(), a, phi);
            let d = noisy_sensing(est, &t, &mut warm, noise_mm, rng);
            (t, d)
        })
        .collect()
}
