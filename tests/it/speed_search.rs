//! The automatic slack search abandons hopeless choices early (issue 13) and still keeps the
//! fit an exhaustive search keeps: over random single-3, single-4 and two-6 readings (noise of
//! 0.02 and 0.3 mm, cold and from an unrelated previous estimate), the searched estimate has
//! the least score (`chi2 + tau * pulling cables`, docs/model.md "Which cables pull") of all
//! choices fitted one by one from the same start, and its tensions are those of its own
//! choice's fit, bit for bit.

use crate::support::noise_only;
use crate::support::{Rng, forward};
use cablescope::estimate::slack::all_choices;
use cablescope::estimate::{Estimate, Estimator, SlackChoice};
use cablescope::model::Robot;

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
    let mut rng = Rng::raw(seed);
    let mut previous: Option<Estimate> = None;
    let mut warm_searches = 0;
    for _ in 0..cases {
        let t = random_tensions(est.robot(), t_max, &mut rng);
        let reading: Vec<f64> = forward(&est, &t, None)
            .eval
            .sensing_mm()
            .iter()
            .map(|d| d + noise_mm * rng.normal())
            .collect();
        assert!(check_against_exhaustive(&est, &reading, None));
        if check_against_exhaustive(&est, &reading, previous.as_ref()) {
            warm_searches += 1;
        }
        previous = Some(est.estimate(&reading, &SlackChoice::Auto, None).unwrap());
    }
    // Many unrelated previous estimates make tracking search again (single-3: 14 of 40).
    assert!(warm_searches >= cases / 4, "{warm_searches} of {cases}");
}

#[test]
fn single_3_search_keeps_the_best_choice() {
    check("single-3", 0.02, 5.0, 40, 11);
    check("single-3", 0.3, 5.0, 40, 12);
}

#[test]
fn single_4_search_keeps_the_best_choice() {
    check("single-4", 0.02, 5.0, 25, 13);
}

#[test]
fn two_6_search_keeps_the_best_choice() {
    check("two-6", 0.02, 4.0, 15, 14);
    check("two-6", 0.3, 4.0, 15, 15);
}
