//! Issue 10's sweep: the bending direction turns once around all sectors (720 rows, 0.02 mm
//! noise, a fixed seed), estimated as a stream is (tracked, warm-started) and with a full
//! search on every row. Tracking must never hold a driven cable (> 0.3 N) slack and must be as
//! good as the full search: its tension errors within 1.05x at the 95th percentile and at the
//! largest.
//!
//! (The rule of parsimony holds at zero a cable that saves less than `tau = 6.63` of chi2: on
//! two-6 a proximal cable's column is about 90 % the distal one's at its angle, so at 0.02 mm
//! a proximal cable of 0.21 N may not earn its place, and one full search of the 3 N sweep
//! holds it; issue 10's limit of 0.2 N was set before that rule.)

use crate::support::noise_only;
use crate::support::{Rng, percentile, sweep};
use cablescope::estimate::{Estimate, SlackChoice};

/// A cable pulling more than this is driven [N].
const DRIVEN_N: f64 = 0.3;

/// What one way of estimating the sweep gave.
struct Outcome {
    /// Rows where a cable pulling more than [`DRIVEN_N`] was taken as slack.
    driven_as_slack: usize,
    p95: f64,
    max: f64,
    searches: usize,
}

fn outcome(rows: &[(Vec<f64>, Vec<f64>)], estimates: &[Estimate]) -> Outcome {
    let mut errors = Vec::new();
    let mut driven_as_slack = 0;
    for ((t, _), e) in rows.iter().zip(estimates) {
        assert!(e.converged(), "{:?}", e.quality);
        if e.slack.iter().any(|&s| t[s] > DRIVEN_N) {
            driven_as_slack += 1;
        }
        errors.extend(e.tensions_n.iter().zip(t).map(|(a, b)| (a - b).abs()));
    }
    errors.sort_by(f64::total_cmp);
    Outcome {
        driven_as_slack,
        p95: percentile(&errors, 0.95),
        max: errors[errors.len() - 1],
        searches: estimates.iter().filter(|e| e.searched).count(),
    }
}

fn check_sweep(profile: &str, amplitude_n: f64, seed: u64) {
    let est = noise_only(profile, None);
    let n = 720;
    let rows = sweep(&est, amplitude_n, n, 0.02, &mut Rng::raw(seed));
    let mut prev: Option<Estimate> = None;
    let tracked: Vec<Estimate> = rows
        .iter()
        .map(|(_, d)| {
            let e = est.estimate(d, &SlackChoice::Auto, prev.as_ref()).unwrap();
            prev = Some(e.clone());
            e
        })
        .collect();
    let full: Vec<Estimate> = rows
        .iter()
        .map(|(_, d)| est.estimate(d, &SlackChoice::Auto, None).unwrap())
        .collect();
    let (t, f) = (outcome(&rows, &tracked), outcome(&rows, &full));
    println!(
        "{profile} A = {amplitude_n} N, {n} rows: tracked: {} driven-as-slack rows, p95 {:.4} N, \
         max {:.4} N, {} searches ({:.0} per 1000 samples); full search: {} rows, p95 {:.4} N, \
         max {:.4} N",
        t.driven_as_slack,
        t.p95,
        t.max,
        t.searches,
        1000.0 * t.searches as f64 / n as f64,
        f.driven_as_slack,
        f.p95,
        f.max
    );
    assert_eq!(t.driven_as_slack, 0, "tracking held a driven cable slack");
    assert_eq!(
        f.driven_as_slack, 0,
        "the full search took a driven cable as slack"
    );
    assert!(t.p95 <= 1.05 * f.p95, "p95 {} vs {}", t.p95, f.p95);
    assert!(t.max <= 1.05 * f.max, "max {} vs {}", t.max, f.max);
    // Tracking is what makes a stream cheap: most samples keep the previous choice.
    assert!(t.searches < n / 4, "{} searches", t.searches);
}

#[test]
fn two_6_sweep_at_3_n_tracks_like_a_full_search() {
    check_sweep("two-6", 3.0, 0x5EED_0010_0003);
}

#[test]
fn two_6_sweep_at_1_n_tracks_like_a_full_search() {
    check_sweep("two-6", 1.0, 0x5EED_0010_0001);
}

#[test]
fn single_3_sweeps_track_like_a_full_search() {
    check_sweep("single-3", 3.0, 0x5EED_0003_0003);
    check_sweep("single-3", 1.0, 0x5EED_0003_0001);
}

#[test]
fn single_4_sweeps_track_like_a_full_search() {
    check_sweep("single-4", 3.0, 0x5EED_0004_0003);
    check_sweep("single-4", 1.0, 0x5EED_0004_0001);
}

#[test]
fn a_sweep_no_choice_explains_is_tracked_not_searched_and_gives_the_full_search_tensions() {
    // Every zero off by 0.1-0.3 mm with the caliper's 0.02 mm alone declared: every reading a
    // poor fit. Before the slack cable of a segment whose other cables all pull was skipped by
    // the gain test, 82 % of such a sweep's samples were full searches (the model's core
    // compression leaves 1e-9-1e-8 of that column outside the others' span: a gain of tens).
    let est = noise_only("single-3", None);
    let n = 720;
    let mut rows = sweep(&est, 3.0, n, 0.02, &mut Rng::raw(0x5EED_0027_0001));
    for (_, d) in &mut rows {
        for (x, o) in d.iter_mut().zip([0.3, -0.2, 0.1]) {
            *x += o;
        }
    }
    let mut tracker = cablescope::estimate::Tracker::new();
    let mut differ = 0;
    let mut poor = 0;
    for (_, d) in &rows {
        let tracked = tracker
            .estimate(&est, d, &SlackChoice::Auto)
            .unwrap()
            .clone();
        let full = est.estimate(d, &SlackChoice::Auto, None).unwrap();
        poor += usize::from(tracked.quality.label() == "poor fit");
        // (A slack cable and a pinned one are both at zero: the tensions are the estimate.)
        let same = (0..3).all(|j| (tracked.tensions_n[j] - full.tensions_n[j]).abs() < 1e-3);
        if !same {
            differ += 1;
            println!(
                "tracked {:?} {:.4?} chi2 {:.1}, full {:?} {:.4?} chi2 {:.1}",
                tracked.slack,
                tracked.tensions_n,
                tracked.chi2,
                full.slack,
                full.tensions_n,
                full.chi2
            );
        }
    }
    let stats = tracker.stats();
    println!("{poor} of {n} poor, {differ} differ from the full search, {stats:?}");
    assert!(
        poor > n * 9 / 10,
        "{poor} of {n} rows poor: the case is not tested"
    );
    assert!(stats.searched < n / 10, "{stats:?}");
    assert_eq!(differ, 0);
}
