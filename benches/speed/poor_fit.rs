//! Issue 21's tracking target: a stream the model cannot explain (every reading a poor fit)
//! costs at most 1.5 times a stream it explains. Both are single-3 streams tracked by one
//! long-lived tracker, alternating two readings 0.05 N apart; the poor one has every channel's
//! zero off by 0.1-0.3 mm with no model error declared. Before the tracking rule for such
//! readings every sample was a full search (3.4-4.8 times the explained stream).
//!
//! The profile is single-3 with its model error line dropped (the caliper's 0.02 mm alone), so
//! that this file builds and measures the same on a checkout from before the model error.

use crate::common::tracked;
use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{BUILTIN_PROFILES, Profile, Robot, SolverOptions, solve_equilibrium};
use criterion::{Criterion, criterion_group};

fn noise_only_single_3() -> Estimator {
    let text: String = BUILTIN_PROFILES[0]
        .1
        .lines()
        .filter(|l| !l.starts_with("model_error_mm"))
        .map(|l| format!("{l}\n"))
        .collect();
    let profile = Profile::from_toml_str(&text, "bench single-3").unwrap();
    Estimator::new(Robot::from_profile(&profile), EstimatorOptions::default()).unwrap()
}

fn reading(est: &Estimator, t: &[f64], offset_mm: &[f64]) -> Vec<f64> {
    let eq =
        solve_equilibrium(est.robot(), t, Some(est.rest()), &SolverOptions::default()).unwrap();
    eq.eval
        .sensing_mm()
        .iter()
        .zip(offset_mm)
        .map(|(d, o)| d + o)
        .collect()
}

fn poor_fit(c: &mut Criterion) {
    let est = noise_only_single_3();
    let (ta, tb) = ([4.0, 1.0, 0.0], [4.05, 1.0, 0.0]);
    let clean = [0.0; 3];
    let off = [0.3, -0.2, 0.1];
    let (a, b) = (reading(&est, &ta, &clean), reading(&est, &tb, &clean));
    let (pa, pb) = (reading(&est, &ta, &off), reading(&est, &tb, &off));
    let poor = est.estimate(&pa, &SlackChoice::Auto, None).unwrap();
    assert_eq!(poor.quality.label(), "poor fit");
    c.bench_function("single-3 tracking, readings the model explains", |bench| {
        bench.iter_custom(|iters| tracked(&est, &a, &b, iters))
    });
    c.bench_function("single-3 tracking, every reading a poor fit", |bench| {
        bench.iter_custom(|iters| tracked(&est, &pa, &pb, iters))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = poor_fit
}
