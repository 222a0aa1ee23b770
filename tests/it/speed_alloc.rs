//! Zero heap allocations per tracking estimate after warm-up (issue 13): the tracking global
//! allocator of this test binary counts what the test thread allocates while a
//! [`Tracker`] follows a stream whose slack choice does not change.

use crate::support::alloc::tracked;
use crate::support::noise_only;
use cablescope::estimate::{SlackChoice, Tracker};
use cablescope::model::{SolverOptions, solve_equilibrium};

/// Allocations of the test thread while `f` runs.
fn allocations_of(f: impl FnOnce()) -> usize {
    tracked(f).1
}

/// Tracks readings of the tension ramp `tensions(i)`, `warm_up` rows first, and returns the
/// allocations of the next `counted` rows.
fn allocations_per_tracked_row(
    profile: &str,
    tensions: impl Fn(usize) -> Vec<f64>,
    warm_up: usize,
    counted: usize,
) -> usize {
    let est = noise_only(profile, None);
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
            .sensing_mm()
        })
        .collect();
    let mut tracker = Tracker::new();
    for d in &readings[..warm_up] {
        tracker.estimate(&est, d, &SlackChoice::Auto).unwrap();
    }
    let before = tracker.stats();
    let mut tip_x = Vec::with_capacity(counted);
    let allocations = allocations_of(|| {
        for d in &readings[warm_up..] {
            let e = tracker.estimate(&est, d, &SlackChoice::Auto).unwrap();
            assert!(e.converged && !e.searched);
            tip_x.push(e.tip_mm[0]);
        }
    });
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
    let single =
        allocations_per_tracked_row("single-3", |i| vec![4.0 + 0.05 * i as f64, 1.0, 0.0], 5, 30);
    assert_eq!(
        single, 0,
        "single-3: {single} allocations in 30 tracked rows"
    );
    let two = allocations_per_tracked_row(
        "two-6",
        |i| {
            let s = 0.05 * i as f64;
            vec![2.0 + s, 1.0, 0.0, 0.0, 1.0, 3.0 + s]
        },
        5,
        30,
    );
    assert_eq!(two, 0, "two-6: {two} allocations in 30 tracked rows");
}
