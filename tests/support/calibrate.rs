//! Synthetic runs with known tensions for the calibration tests (and `benches/calibrate.rs`,
//! which takes this file and `rng.rs` by path): rows made with a "true" profile from the
//! seeded generator, and CSV files of them.
#![allow(dead_code)]

use super::rng::Rng;
use cablescope::estimate::calibrate::RunRow;
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use std::path::Path;

/// Random tensions: in every segment one cable slack (at 0), the others uniform in [0, max].
pub fn random_tensions(profile: &Profile, rng: &mut Rng, max_n: f64) -> Vec<f64> {
    random_robot_tensions(&Robot::from_profile(profile), rng, max_n)
}

/// [`random_tensions`] of a robot.
pub fn random_robot_tensions(robot: &Robot, rng: &mut Rng, max_n: f64) -> Vec<f64> {
    let mut t = vec![0.0; robot.actuating.len()];
    for cables in &robot.segments {
        let slack = cables[(rng.uniform() * cables.len() as f64) as usize % cables.len()];
        for &c in cables {
            if c != slack {
                t[c] = max_n * rng.uniform();
            }
        }
    }
    t
}

/// The readings `a delta(T) + o + noise` [mm] that `truth` gives at `tensions`.
pub fn readings(truth: &Profile, tensions: &[f64], rng: &mut Rng, noise_mm: f64) -> Vec<f64> {
    let robot = Robot::from_profile(truth);
    let eq = solve_equilibrium(&robot, tensions, None, &SolverOptions::default())
        .expect("the true model solves");
    eq.eval
        .sensing_mm()
        .iter()
        .zip(&truth.sensing)
        .map(|(d, c)| c.gain * d + c.offset_mm + noise_mm * rng.normal())
        .collect()
}

/// `count` rows of random tensions up to `max_n` read through `truth`.
pub fn rows(truth: &Profile, count: usize, seed: u64, max_n: f64, noise_mm: f64) -> Vec<RunRow> {
    rows_read_by(truth, count, seed, max_n, |t, rng| {
        readings(truth, t, rng, noise_mm)
    })
}

/// `count` rows of random tensions up to `max_n` for the robot of `profile` (the generator
/// seeded with `seed`), each read by `read` from its tensions.
pub fn rows_read_by(
    profile: &Profile,
    count: usize,
    seed: u64,
    max_n: f64,
    mut read: impl FnMut(&[f64], &mut Rng) -> Vec<f64>,
) -> Vec<RunRow> {
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|i| {
            let t = random_tensions(profile, &mut rng, max_n);
            RunRow {
                readings_mm: read(&t, &mut rng),
                applied_n: t,
                origin: format!("row {}", i + 1),
            }
        })
        .collect()
}

/// Rows as a CSV with `d1..dN` and `applied_T1..Tr` (and a note column, as a log has).
pub fn write_csv(path: &Path, rows: &[RunRow]) {
    let n = rows[0].readings_mm.len();
    let r = rows[0].applied_n.len();
    let mut text = String::from("note");
    for j in 1..=n {
        text += &format!(",d{j}");
    }
    for j in 1..=r {
        text += &format!(",applied_T{j}");
    }
    text.push('\n');
    for row in rows {
        text += "run";
        for d in &row.readings_mm {
            text += &format!(",{d:.6}");
        }
        for t in &row.applied_n {
            text += &format!(",{t:.6}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

/// single-3 or two-6 changed as a lab's robot might differ from the book: friction, a softer
/// core, zero errors.
pub fn changed(name: &str, mu: &[f64], stiffness: f64, offsets: &[f64]) -> Profile {
    let mut p = Profile::builtin(name).unwrap();
    let robot = Robot::from_profile(&p);
    if mu.len() == 1 {
        p.environment.friction_coefficient = mu[0];
    } else {
        for (s, cables) in robot.segments.iter().enumerate() {
            for &c in cables {
                p.actuating[c].friction_coefficient = Some(mu[s]);
            }
        }
    }
    p.core.youngs_modulus_pa *= stiffness;
    p.core.shear_modulus_pa *= stiffness;
    for (c, o) in p.sensing.iter_mut().zip(offsets) {
        c.offset_mm = *o;
    }
    p
}
