//! Speed of the estimator. Issue 13's targets (criterion medians, machine load stated): single-3
//! tracking <= 25 us, single-3 cold automatic slack <= 250 us, two-6 cold automatic slack
//! <= 1.0 ms, a 10 000-row batch >= 30 000 rows/s; also a two-6 tracking step and the cost of
//! one estimate's uncertainty; and issue 24's: tracking with a motor encoder on every
//! actuating cable at most 1.3 times tracking without.

use crate::common::{estimator, estimator_with_encoders, readings, sensing_mm};
use cablescope::estimate::uncertainty::{Analysis, p_value};
use cablescope::estimate::{Estimator, SlackChoice, Tracker};
use cablescope::session::{Units, run_batch};
use criterion::{Criterion, Throughput, criterion_group};
use std::hint::black_box;
use std::time::{Duration, Instant};

fn estimate(c: &mut Criterion) {
    let single = estimator("single-3");
    let d = sensing_mm(&single, &[5.0, 0.0, 0.0]);
    c.bench_function("estimate single-3 auto slack, cold", |b| {
        b.iter(|| {
            single
                .estimate(black_box(&d), &SlackChoice::Auto, None)
                .unwrap()
        })
    });
    let prev = single
        .estimate(
            &sensing_mm(&single, &[4.0, 1.0, 0.0]),
            &SlackChoice::Auto,
            None,
        )
        .unwrap();
    let next = sensing_mm(&single, &[4.05, 1.0, 0.0]);
    assert!(
        !single
            .estimate(&next, &SlackChoice::Auto, Some(&prev))
            .unwrap()
            .searched,
        "the single-3 tracking step must keep the slack choice"
    );
    // A stream's step as the session runs it: one long-lived tracker, the readings of `prev`
    // and `next` in turn (every step a 0.05 N change), the joint fit from the previous
    // estimate and its factorization, the estimate updated in place.
    c.bench_function("estimate single-3 tracking (+0.05 N)", |b| {
        b.iter_custom(|iters| tracked_steps(&single, &prev.measured_mm, &next, iters))
    });
    // What the uncertainty and the tracking test add to an estimate: the linearization (one LU
    // of the equilibrium Jacobian, the SVD of W^(1/2) S), the tip and bend sd, the p-value.
    let eq = prev.equilibrium.clone().unwrap();
    let free: Vec<usize> = (0..3)
        .filter(|&j| prev.tensions_sd_n[j].is_some())
        .collect();
    c.bench_function("single-3 uncertainty of one estimate", |b| {
        b.iter(|| {
            let mut a =
                Analysis::new(black_box(&eq), &free, single.readings(&prev.measured_mm)).unwrap();
            (
                a.tensions_sd(3),
                a.tip_sd_mm(single.robot(), &eq),
                a.bend_sd_deg(single.robot(), &eq),
                p_value(a.chi2(), a.dof()),
                a.max_gain([2]),
            )
        })
    });
    let two = estimator("two-6");
    let d2 = sensing_mm(&two, &[0.0, 2.0, 0.0, 0.0, 0.0, 5.0]);
    c.bench_function("estimate two-6 auto slack (9 choices), cold", |b| {
        b.iter(|| {
            two.estimate(black_box(&d2), &SlackChoice::Auto, None)
                .unwrap()
        })
    });
    // A two-6 stream step: both segments bending, two cables pulling in each; the tracked
    // choice is kept (the projected-gain and fit tests pass) and its uncertainty computed.
    let prev2 = two
        .estimate(
            &sensing_mm(&two, &[2.0, 1.0, 0.0, 0.0, 1.0, 3.0]),
            &SlackChoice::Auto,
            None,
        )
        .unwrap();
    let next2 = sensing_mm(&two, &[2.05, 1.0, 0.0, 0.0, 1.0, 3.05]);
    assert!(
        !two.estimate(&next2, &SlackChoice::Auto, Some(&prev2))
            .unwrap()
            .searched,
        "the two-6 tracking step must keep the slack choice"
    );
    c.bench_function("estimate two-6 tracking (+0.05 N)", |b| {
        b.iter_custom(|iters| tracked_steps(&two, &prev2.measured_mm, &next2, iters))
    });
    // The same tracking steps with a motor encoder on every actuating cable in the fit.
    for (name, before, after) in [
        ("single-3", vec![4.0, 1.0, 0.0], vec![4.05, 1.0, 0.0]),
        (
            "two-6",
            vec![2.0, 1.0, 0.0, 0.0, 1.0, 3.0],
            vec![2.05, 1.0, 0.0, 0.0, 1.0, 3.05],
        ),
    ] {
        let est = estimator_with_encoders(name);
        let (a, b) = (readings(&est, &before), readings(&est, &after));
        c.bench_function(
            &format!("estimate {name} + encoders tracking (+0.05 N)"),
            |bench| bench.iter_custom(|iters| tracked_steps(&est, &a, &b, iters)),
        );
    }
}

/// The time of `iters` tracked samples alternating between readings `a` and `b`, after one
/// warm-up round (the cold first estimate and the tracker's storage are not timed).
fn tracked_steps(est: &Estimator, a: &[f64], b: &[f64], iters: u64) -> Duration {
    let mut tracker = Tracker::new();
    for d in [a, b, a] {
        tracker.estimate(est, d, &SlackChoice::Auto).unwrap();
    }
    let started = Instant::now();
    for i in 0..iters {
        let d = if i.is_multiple_of(2) { b } else { a };
        let e = tracker
            .estimate(est, black_box(d), &SlackChoice::Auto)
            .unwrap();
        assert!(!e.searched, "the tracking step must keep the slack choice");
        black_box(e.tensions_n[0]);
    }
    started.elapsed()
}

/// A single-3 trajectory: the bending direction sweeps all sectors at 3 N.
fn trajectory_csv(est: &Estimator, rows: usize) -> String {
    let mut s = String::from("t,d1,d2,d3\n");
    for i in 0..rows {
        let phi = std::f64::consts::TAU * i as f64 / rows as f64;
        // Tensions of a moment in direction phi, split onto the two cables of its sector.
        let t: Vec<f64> = (0..3)
            .map(|j| {
                let kappa = std::f64::consts::TAU * j as f64 / 3.0;
                (3.0 * (phi - kappa).cos()).max(0.0)
            })
            .collect();
        let d = sensing_mm(est, &t);
        s.push_str(&format!("{},{:.5},{:.5},{:.5}\n", i, d[0], d[1], d[2]));
    }
    s
}

fn batch(c: &mut Criterion) {
    let single = estimator("single-3");
    let rows = 10_000;
    let input = trajectory_csv(&single, rows);
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    group.throughput(Throughput::Elements(rows as u64));
    group.bench_function("single-3 10000-row trajectory", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(input.len() * 4);
            run_batch(
                &single,
                &Units::mm(3),
                &SlackChoice::Auto,
                Default::default(),
                std::io::Cursor::new(input.as_bytes()),
                &mut out,
                |_, _| {},
            )
            .unwrap()
        })
    });
    group.finish();
}

// No HTML plots: criterion 0.8's PDF plot of the two-6 tracking samples fails to lay out its
// axes (a plotters drawing error) and would stop the run before the later benchmarks.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = estimate, batch
}
