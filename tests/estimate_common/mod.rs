//! Shared by the estimator's statistical tests: a seeded generator and the bending sweep of
//! issue 10.
#![allow(dead_code)]

use cablescope::estimate::Estimator;
use cablescope::model::{Equilibrium, Robot, SolverOptions, solve_equilibrium};

/// Deterministic generator (xorshift64*) with Box-Muller normals, so failures reproduce.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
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
            let eq = forward(est, &t, warm.as_ref());
            let d: Vec<f64> = eq
                .eval
                .sensing_mm()
                .iter()
                .map(|d| d + noise_mm * rng.normal())
                .collect();
            warm = Some(eq);
            (t, d)
        })
        .collect()
}
