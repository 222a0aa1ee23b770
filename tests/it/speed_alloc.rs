//! Zero heap allocations per tracking estimate after warm-up (issue 13): the tracking global
//! allocator of this test binary counts what the test thread allocates while a
//! [`Tracker`] follows a stream whose slack choice does not change; also with encoders, a
//! load cell and a tip tracker in the fit and the filter over time on (issue 24).

use crate::support::alloc::tracked;
use crate::support::sensors_profile;
use cablescope::estimate::{
    Estimator, EstimatorOptions, FilterSettings, Filtered, SlackChoice, TensionFilter, Tracker,
};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};

/// Allocations of the test thread while `f` runs.
fn allocations_of(f: impl FnOnce()) -> usize {
    tracked(f).1
}

/// Tracks readings (every channel of `profile`) of the tension ramp `tensions(i)`, `warm_up`
/// rows first, each row filtered over time when `filter`, and returns the allocations of the
/// next `counted` rows.
fn allocations_per_tracked_row(
    profile: &Profile,
    tensions: impl Fn(usize) -> Vec<f64>,
    warm_up: usize,
    counted: usize,
    filter: bool,
) -> usize {
    let est = Estimator::new(
        Robot::from_profile(profile),
        EstimatorOptions::with_readings(None, Some(0.0)),
    )
    .unwrap();
    let settings = FilterSettings {
        accel_n_per_s2: 10.0,
    };
    let mut filter = filter.then(|| TensionFilter::new(profile.actuating.len(), settings));
    let mut filtered = Filtered::default();
    let readings: Vec<Vec<f64>> = (0..warm_up + counted)
        .map(|i| {
            solve_equilibrium(
                est.robot(),
                &tensions(i),
                Some(est.rest()),
                &SolverOptions::default(),
            )
            .unwrap()
            .eval
            .readings
            .as_slice()
            .to_vec()
        })
        .collect();
    let mut tracker = Tracker::new();
    for (i, d) in readings[..warm_up].iter().enumerate() {
        let e = tracker.estimate(&est, d, &SlackChoice::Auto).unwrap();
        if let Some(f) = &mut filter {
            f.update(i as f64 * 1e-3, e, &mut filtered);
        }
    }
    let before = tracker.stats();
    let mut tip_x = Vec::with_capacity(counted);
    let mut restarts = 0;
    let allocations = allocations_of(|| {
        for (i, d) in readings[warm_up..].iter().enumerate() {
            let e = tracker.estimate(&est, d, &SlackChoice::Auto).unwrap();
            assert!(e.converged() && !e.searched);
            tip_x.push(e.tip_mm[0]);
            if let Some(f) = &mut filter {
                f.update((warm_up + i) as f64 * 1e-3, e, &mut filtered);
                restarts += filtered.restarted.len();
            }
        }
    });
    if filter.is_some() {
        // The filter ran on every counted row without starting again.
        assert_eq!(filtered.tensions_n.len(), profile.actuating.len());
        assert_eq!(restarts, 0);
    }
    // Every counted row went through the joint fit, and the estimates moved with the ramp.
    assert_eq!(
        tracker.stats().joint - before.joint,
        counted,
        "{:?}",
        tracker.stats()
    );
    assert!(tip_x.windows(2).all(|w| w[0] != w[1]), "{tip_x:?}");
    let last = tracker.warm().unwrap();
    let expect = tensions(warm_up + counted - 1);
    for (t, e) in last.tensions_n.iter().zip(&expect) {
        assert!((t - e).abs() < 1e-6, "{:?} vs {expect:?}", last.tensions_n);
    }
    allocations
}

#[test]
fn tracking_estimates_allocate_nothing_after_warm_up() {
    let builtin = |name: &str| Profile::builtin(name).unwrap();
    let single = allocations_per_tracked_row(
        &builtin("single-3"),
        |i| vec![4.0 + 0.05 * i as f64, 1.0, 0.0],
        5,
        30,
        false,
    );
    assert_eq!(
        single, 0,
        "single-3: {single} allocations in 30 tracked rows"
    );
    let two = allocations_per_tracked_row(
        &builtin("two-6"),
        |i| {
            let s = 0.05 * i as f64;
            vec![2.0 + s, 1.0, 0.0, 0.0, 1.0, 3.0 + s]
        },
        5,
        30,
        false,
    );
    assert_eq!(two, 0, "two-6: {two} allocations in 30 tracked rows");
}

#[test]
fn tracking_with_encoders_a_load_cell_a_tracker_and_the_filter_allocates_nothing() {
    let text = std::fs::read_to_string(sensors_profile()).unwrap();
    let profile = Profile::from_toml_str(&text, "single-3-sensors.toml").unwrap();
    assert!(profile.channels().len() > profile.sensing.len() + 3);
    // A 1 N/s ramp at 1 kHz: a rate the filter follows without a restart.
    let n = allocations_per_tracked_row(
        &profile,
        |i| vec![4.0 + 0.001 * i as f64, 1.0, 0.0],
        20,
        30,
        true,
    );
    assert_eq!(n, 0, "single-3-sensors: {n} allocations in 30 tracked rows");
}
