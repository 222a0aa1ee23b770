//! The fit test finds readings the robot cannot produce: a 0.25 mm offset on one channel of
//! two-6 readings (12 times the 0.02 mm noise) is flagged `poor fit` on more than 90 % of the
//! rows of a bending sweep, the same readings without it on fewer than 1 %.

use crate::support::noise_only;
use crate::support::{Rng, sweep};
use cablescope::estimate::{Estimate, Estimator, SlackChoice};

/// Tracked estimates of `readings`, as a stream is estimated.
fn stream(est: &Estimator, readings: &[Vec<f64>]) -> Vec<Estimate> {
    let mut prev: Option<Estimate> = None;
    readings
        .iter()
        .map(|d| {
            let e = est.estimate(d, &SlackChoice::Auto, prev.as_ref()).unwrap();
            assert!(e.converged());
            prev = Some(e.clone());
            e
        })
        .collect()
}

fn flagged(estimates: &[Estimate]) -> usize {
    estimates
        .iter()
        .filter(|e| e.quality.label() == "poor fit")
        .count()
}

#[test]
fn an_offset_channel_is_flagged_and_clean_readings_are_not() {
    let est = noise_only("two-6", None);
    let rows = 360;
    let clean: Vec<Vec<f64>> = sweep(&est, 3.0, rows, 0.02, &mut Rng::raw(0x000F_F5E7_0025))
        .into_iter()
        .map(|(_, d)| d)
        .collect();
    let clean_flagged = flagged(&stream(&est, &clean));

    let offset: Vec<Vec<f64>> = clean
        .iter()
        .map(|d| {
            let mut d = d.clone();
            d[1] += 0.25;
            d
        })
        .collect();
    let estimates = stream(&est, &offset);
    let offset_flagged = flagged(&estimates);
    println!(
        "two-6, {rows} rows: flagged {clean_flagged} clean, {offset_flagged} with a 0.25 mm \
         offset on d2"
    );
    assert!(
        clean_flagged * 100 < rows,
        "{clean_flagged} clean rows flagged"
    );
    assert!(
        offset_flagged * 10 > 9 * rows,
        "only {offset_flagged} of {rows} offset rows flagged"
    );
    // The reason says what the test found and what to check.
    let poor = estimates
        .iter()
        .find(|e| e.quality.label() == "poor fit")
        .unwrap();
    let reason = poor.reason().unwrap();
    // In the operator's terms: the residual against the declared noise and model error, and
    // what to do first.
    assert!(
        reason.starts_with("the readings do not fit: RMS residual "),
        "{reason}"
    );
    assert!(
        reason.contains(" mm against noise 0.02 + model 0 mm (chi2 = "),
        "{reason}"
    );
    assert!(
        reason.ends_with(
            "for 2 degrees of freedom); declare the model error (n in the app, \
             --model-error-mm) or measure it with calibrate, then check the zero and the cable \
             order"
        ),
        "{reason}"
    );
    assert!(poor.p_value.unwrap() < 1e-3);
}
