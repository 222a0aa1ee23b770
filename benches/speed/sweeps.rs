//! Issue 27's table, every row measured in one run and also as a ratio to the unit the issue
//! counts in: one textbook LU (partial pivoting) of a 24 x 24 matrix, timed here beside the
//! work.
//!
//! - the single-3 and two-6 bending sweeps (every sector, 20 000 rows, 0.02 mm noise) as an
//!   `estimate --input` batch: `run_batch` over the CSV, per row;
//! - the single-3 sweep whose every reading is a poor fit (zeros off by 0.1-0.3 mm, the caliper's
//!   noise alone declared): per row, and its ratio to the explained sweep;
//! - two-6 and three-9 cold automatic estimates, a three-9 tracked row.
//!
//! `CABLESCOPE_BENCH=sweeps cargo bench --bench speed`; the ratios are printed after the
//! medians. The readings and their noise come from this file's own seed, so every checkout
//! measures the same rows.

use crate::common::tracked;
use crate::rng::Rng;
use crate::sweep_model::sweep_tensions;
use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{Equilibrium, Profile, Robot, SolverOptions, solve_equilibrium};
use cablescope::session::{Units, run_batch};
use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use std::time::Instant;

/// Rows of a sweep.
const ROWS: usize = 20_000;

fn profile(name: &str) -> Profile {
    let text = match name {
        "three-9" => include_str!("../../profiles/three-9.toml"),
        _ => return Profile::builtin(name).unwrap(),
    };
    Profile::from_toml_str(text, name).unwrap()
}

/// The estimator of `name` with the profile's own noise and model error.
fn estimator(name: &str) -> Estimator {
    let robot = Robot::from_profile(&profile(name));
    Estimator::new(robot, EstimatorOptions::default()).unwrap()
}

/// The estimator of `name` declaring the caliper's 0.02 mm alone.
fn noise_only(name: &str) -> Estimator {
    let robot = Robot::from_profile(&profile(name));
    Estimator::new(robot, EstimatorOptions::with_readings(None, Some(0.0))).unwrap()
}

/// One turn of the bending direction in `ROWS` readings with 0.02 mm of noise, each channel
/// shifted by `offset_mm`, as the CSV `estimate --input` reads.
fn sweep_csv(est: &Estimator, offset_mm: &[f64], seed: u64) -> String {
    let robot = est.robot();
    let n = robot.sensing.len();
    let mut rng = Rng::raw(seed);
    let mut warm: Option<Equilibrium> = None;
    let mut s = String::from("t");
    for j in 1..=n {
        s.push_str(&format!(",d{j}"));
    }
    s.push('\n');
    for i in 0..ROWS {
        let phi = std::f64::consts::TAU * i as f64 / ROWS as f64;
        let t = sweep_tensions(robot, 3.0, phi);
        let start = warm.as_ref().unwrap_or(est.rest());
        let eq = solve_equilibrium(robot, &t, Some(start), &SolverOptions::default()).unwrap();
        s.push_str(&i.to_string());
        for (j, d) in eq.eval.sensing_mm().iter().enumerate() {
            let o = offset_mm.get(j).copied().unwrap_or(0.0);
            s.push_str(&format!(",{:.5}", d + o + 0.02 * rng.normal()));
        }
        s.push('\n');
        warm = Some(eq);
    }
    s
}

/// The time of one batch over `csv` \[s\].
fn batch(est: &Estimator, csv: &str) {
    let mut out = Vec::with_capacity(csv.len() * 6);
    let summary = run_batch(
        est,
        &Units::mm(est.robot().sensing.len()),
        &SlackChoice::Auto,
        Default::default(),
        std::io::Cursor::new(csv.as_bytes()),
        &mut out,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(summary.rows, ROWS);
    black_box(out.len());
}

/// A 24 x 24 matrix, diagonally dominant, from the seed.
fn matrix24(seed: u64) -> [[f64; 24]; 24] {
    let mut rng = Rng::raw(seed);
    let mut a = [[0.0; 24]; 24];
    for (i, row) in a.iter_mut().enumerate() {
        for x in row.iter_mut() {
            *x = rng.uniform() - 0.5;
        }
        row[i] += 12.0;
    }
    a
}

/// The textbook LU with partial pivoting, in place; returns the pivots' product.
fn lu24(a: &mut [[f64; 24]; 24]) -> f64 {
    let mut det = 1.0;
    for k in 0..24 {
        let p = (k..24)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        a.swap(k, p);
        let pivot = a[k][k];
        det *= pivot;
        let (top, below) = a.split_at_mut(k + 1);
        let row_k = &top[k];
        for row in below.iter_mut() {
            let l = row[k] / pivot;
            row[k] = l;
            for (x, y) in row[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
                *x -= l * y;
            }
        }
    }
    det
}

fn sensing(est: &Estimator, t: &[f64]) -> Vec<f64> {
    let eq =
        solve_equilibrium(est.robot(), t, Some(est.rest()), &SolverOptions::default()).unwrap();
    eq.eval.sensing_mm()
}

/// The median of `samples` timed runs of `f` \[s\].
fn median_s(samples: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..samples)
        .map(|_| {
            let started = Instant::now();
            f();
            started.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[samples / 2]
}

fn sweeps(c: &mut Criterion) {
    let single = estimator("single-3");
    let two = estimator("two-6");
    let three = estimator("three-9");
    let single_csv = sweep_csv(&single, &[], 27);
    let two_csv = sweep_csv(&two, &[], 28);
    let poor = noise_only("single-3");
    let poor_csv = sweep_csv(&poor, &[0.3, -0.2, 0.1], 29);
    let explained_csv = sweep_csv(&poor, &[], 29);

    c.bench_function("one textbook LU, 24 x 24, partial pivoting", |b| {
        let a = matrix24(5);
        b.iter(|| {
            let mut m = black_box(a);
            lu24(&mut m)
        })
    });
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    for (name, est, csv) in [
        ("single-3", &single, &single_csv),
        ("two-6", &two, &two_csv),
        (
            "single-3 caliper noise alone, explained",
            &poor,
            &explained_csv,
        ),
        ("single-3 every reading a poor fit", &poor, &poor_csv),
    ] {
        group.bench_function(format!("{name}, 20 000 rows"), |b| {
            b.iter(|| batch(est, csv))
        });
    }
    group.finish();

    let two_d = sensing(&two, &[0.0, 5.0, 0.0, 0.0, 0.0, 5.0]);
    c.bench_function("two-6 cold automatic estimate", |b| {
        b.iter(|| {
            two.estimate(black_box(&two_d), &SlackChoice::Auto, None)
                .unwrap()
        })
    });
    let t9a = [2.0, 1.0, 0.0, 0.0, 1.5, 0.0, 1.0, 0.0, 0.5];
    let t9b = [2.05, 1.0, 0.0, 0.0, 1.5, 0.0, 1.0, 0.0, 0.5];
    let three_a = sensing(&three, &t9a);
    let three_b = sensing(&three, &t9b);
    c.bench_function("three-9 cold automatic estimate", |b| {
        b.iter(|| {
            three
                .estimate(black_box(&three_a), &SlackChoice::Auto, None)
                .unwrap()
        })
    });
    c.bench_function("three-9 tracked row (+0.05 N)", |b| {
        b.iter_custom(|iters| tracked(&three, &three_a, &three_b, iters))
    });

    // The same rows once more by hand, as ratios to the LU timed between them.
    let lu = median_s(2001, || {
        let mut m = black_box(matrix24(5));
        black_box(lu24(&mut m));
    });
    let per_row = |est: &Estimator, csv: &str| median_s(5, || batch(est, csv)) / ROWS as f64;
    let s3 = per_row(&single, &single_csv);
    let t6 = per_row(&two, &two_csv);
    let explained = per_row(&poor, &explained_csv);
    let poor_row = per_row(&poor, &poor_csv);
    let cold6 = median_s(51, || {
        black_box(two.estimate(&two_d, &SlackChoice::Auto, None).unwrap());
    });
    let cold9 = median_s(21, || {
        black_box(three.estimate(&three_a, &SlackChoice::Auto, None).unwrap());
    });
    println!("one LU {:.2} us", lu * 1e6);
    for (what, s) in [
        ("single-3 sweep row", s3),
        ("two-6 sweep row", t6),
        ("single-3 poor-fit sweep row", poor_row),
        ("two-6 cold", cold6),
        ("three-9 cold", cold9),
    ] {
        println!("{what}: {:.1} us = {:.1} LUs", s * 1e6, s / lu);
    }
    println!(
        "poor-fit sweep / explained sweep (same noise declared): {:.2} x",
        poor_row / explained
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = sweeps
}
