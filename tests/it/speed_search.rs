//! The automatic slack search abandons hopeless choices early (issue 13) and still keeps the
//! fit an exhaustive search keeps: over random single-3, single-4 and two-6 readings (noise of
//! 0.02 and 0.3 mm, cold and from an unrelated previous estimate), the searched estimate has
//! the least score (`chi2 + tau * pulling cables`, docs/model.md "Which cables pull") of all
//! choices fitted one by one from the same start, and its tensions are those of its own
//! choice's fit, bit for bit.

use crate::support::noise_only;
use crate::support::{Rng, forward, sweep};
use cablescope::estimate::slack::all_choices;
use cablescope::estimate::{Estimate, Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{Profile, Robot};

/// Random tensions: per segment one cable slack, each other cable pulling up to `t_max` or,
/// one time in four, also at zero (so several choices explain the reading equally well).
fn random_tensions(robot: &Robot, t_max: f64, rng: &mut Rng) -> Vec<f64> {
    let mut t = vec![0.0; robot.actuating.len()];
    for seg in &robot.segments {
        let slack = seg[(rng.uniform() * seg.len() as f64) as usize % seg.len()];
        for &j in seg {
            if j != slack && rng.uniform() > 0.25 {
                t[j] = t_max * rng.uniform();
            }
        }
    }
    t
}

/// The searched estimate against every choice fitted alone from the same start.
fn check_against_exhaustive(est: &Estimator, reading: &[f64], warm: Option<&Estimate>) -> bool {
    let auto = est.estimate(reading, &SlackChoice::Auto, warm).unwrap();
    if !auto.searched {
        // Tracking kept the previous choice: no search to compare.
        return false;
    }
    assert!(auto.converged(), "{:?}", auto.reason());
    let fixed: Vec<Estimate> = all_choices(est.robot())
        .into_iter()
        .map(|c| est.fit_slack_choice(reading, &c, warm).unwrap())
        .collect();
    let tau = est.pull_threshold_chi2();
    let least = fixed
        .iter()
        .filter(|e| e.converged())
        .map(|e| e.score(tau))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(
        auto.score(tau),
        least,
        "the search kept score {} but a choice fits with score {least} (reading {reading:?})",
        auto.score(tau)
    );
    let own = fixed.iter().find(|e| e.slack == auto.slack).unwrap();
    assert_eq!(auto.tensions_n, own.tensions_n, "reading {reading:?}");
    assert_eq!(auto.rms_mm, own.rms_mm);
    true
}

fn check(profile: &str, noise_mm: f64, t_max: f64, cases: usize, seed: u64) {
    let est = noise_only(profile, Some(noise_mm));
    check_estimator(&est, noise_mm, t_max, (cases, cases), seed);
}

/// The three-segment profile of `profiles/` weighing its readings by `noise_mm` alone.
fn three_9(noise_mm: f64) -> Estimator {
    let profile =
        Profile::from_toml_str(include_str!("../../profiles/three-9.toml"), "three-9").unwrap();
    Estimator::new(
        Robot::from_profile(&profile),
        EstimatorOptions::with_readings(Some(noise_mm), Some(0.0)),
    )
    .unwrap()
}

/// `cases.0` random rows searched cold, the first `cases.1` of them also from the previous
/// row's estimate.
fn check_estimator(
    est: &Estimator,
    noise_mm: f64,
    t_max: f64,
    (cases, warm_cases): (usize, usize),
    seed: u64,
) {
    let mut rng = Rng::raw(seed);
    let mut previous: Option<Estimate> = None;
    let mut warm_searches = 0;
    for row in 0..cases {
        let t = random_tensions(est.robot(), t_max, &mut rng);
        let reading: Vec<f64> = forward(est, &t, None)
            .eval
            .sensing_mm()
            .iter()
            .map(|d| d + noise_mm * rng.normal())
            .collect();
        assert!(check_against_exhaustive(est, &reading, None));
        if row < warm_cases && check_against_exhaustive(est, &reading, previous.as_ref()) {
            warm_searches += 1;
        }
        previous = Some(est.estimate(&reading, &SlackChoice::Auto, None).unwrap());
    }
    // Many unrelated previous estimates make tracking search again (single-3: 14 of 40).
    assert!(
        warm_searches >= warm_cases / 4,
        "{warm_searches} of {warm_cases}"
    );
}

#[test]
fn with_a_large_noise_the_search_keeps_the_best_choice() {
    check("single-3", 0.3, 5.0, 40, 12);
    check("two-6", 0.3, 4.0, 15, 15);
}

// Issue 27: a search screens its remaining choices by the linearization at the best fit so far
// and does not fit those it promises far worse; on 250 random rows of every profile (cold and
// from an unrelated previous estimate) it still keeps the exhaustive search's fit.
#[test]
fn the_screened_search_keeps_the_exhaustive_choice_on_250_rows_of_every_profile() {
    check("single-3", 0.02, 5.0, 250, 0x27_03);
    check("single-4", 0.02, 5.0, 250, 0x27_04);
    check("two-6", 0.02, 4.0, 250, 0x27_06);
}

#[test]
fn the_screened_three_segment_search_keeps_the_exhaustive_choice_on_200_rows() {
    // From a previous estimate on the first 50 (each check fits all 27 choices alone).
    check_estimator(&three_9(0.02), 0.02, 3.0, (200, 50), 0x27_09);
}

#[test]
fn the_screened_search_keeps_the_exhaustive_choice_on_every_row_of_the_sweeps() {
    // Issue 10's sweep (the bending direction once around, 0.02 mm noise), every row searched
    // cold; three-9 at a sixth of the rows (each check fits its 27 choices alone).
    for (est, rows) in [
        (noise_only("single-3", None), 720),
        (noise_only("single-4", None), 720),
        (noise_only("two-6", None), 720),
        (three_9(0.02), 120),
    ] {
        let readings = sweep(&est, 3.0, rows, 0.02, &mut Rng::raw(0x27_5EED));
        for (_, d) in &readings {
            assert!(check_against_exhaustive(&est, d, None));
        }
    }
}
