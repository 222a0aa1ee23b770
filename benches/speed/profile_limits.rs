//! Issue 22's bound on a profile that loads: it works (the zero-tension solve and one cold
//! estimate of the model's own displacements, as `tests/it/integrity_profiles.rs`'s `works`
//! does) within 2 s. The tests only catch a hang; this measures the largest profiles that
//! load: three-9 (27 slack choices) and single-3 with the most disks (MAX_DISKS, 5 mm apart).
//! `CABLESCOPE_BENCH=profile_limits cargo bench --bench speed`.

use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{MAX_DISKS, Profile, Robot, SolverOptions, solve_equilibrium};
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

/// The test's `works`: one cable of every segment at 1 N, its displacements estimated cold.
fn works(p: &Profile) {
    let robot = Robot::from_profile(p);
    let mut tensions = vec![0.0; robot.actuating.len()];
    for seg in &robot.segments {
        tensions[seg[0]] = 1.0;
    }
    let eq = solve_equilibrium(&robot, &tensions, None, &SolverOptions::default()).unwrap();
    let d = eq.eval.sensing_mm();
    let estimator = Estimator::new(robot, EstimatorOptions::default()).unwrap();
    let e = estimator.estimate(&d, &SlackChoice::Auto, None).unwrap();
    assert!(e.converged(), "{}: {:?}", p.name, e.quality);
}

fn limits(c: &mut Criterion) {
    let three_9 =
        Profile::from_toml_str(include_str!("../../profiles/three-9.toml"), "three-9").unwrap();
    c.bench_function(
        "three-9 (27 slack choices) works: solve and cold estimate (2 s)",
        |b| b.iter(|| works(black_box(&three_9))),
    );
    let many_disks = Profile::from_toml_str(
        &include_str!("../../profiles/single-3.toml")
            .replace("count = 8", &format!("count = {MAX_DISKS}"))
            .replace("spacing_mm = 30.0", "spacing_mm = 5.0")
            .replace("end_disk = 8", &format!("end_disk = {MAX_DISKS}")),
        "limit",
    )
    .unwrap();
    c.bench_function(
        &format!("single-3 with {MAX_DISKS} disks works: solve and cold estimate (2 s)"),
        |b| b.iter(|| works(black_box(&many_disks))),
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = limits
}
