//! The uncertainty is honest: over 500 random single-3 and two-6 cases with Gaussian noise of
//! the declared 0.02 mm, the true tension lies within 1.96 sd of the estimate for 93-97 % of the
//! free tensions well away from zero (above 3 sd), and the true tip within 1.96 sd on each axis
//! as often. Declaring the noise 3 times too small makes chi2 9 times too large: the fit test
//! then flags the fraction of rows the chi-square distribution predicts.

use crate::support::{Rng, forward};
use crate::support::{noise_only, random_robot_tensions};
use cablescope::estimate::{Estimate, Estimator, SlackChoice};
use statrs::distribution::{ChiSquared, ContinuousCDF};

const NOISE_MM: f64 = 0.02;

/// One random case: a slack cable per segment, the others pulling up to `t_max`; the true
/// tensions and tip, and the noisy readings.
struct Case {
    tensions: Vec<f64>,
    tip_mm: [f64; 3],
    reading_mm: Vec<f64>,
}

fn cases(est: &Estimator, count: usize, t_max: f64, rng: &mut Rng) -> Vec<Case> {
    let robot = est.robot();
    (0..count)
        .map(|_| {
            let t = random_robot_tensions(robot, rng, t_max);
            let eq = forward(est, &t, None);
            let tip = eq.eval.frames.tip() * 1e3;
            let reading_mm = eq
                .eval
                .sensing_mm()
                .iter()
                .map(|d| d + NOISE_MM * rng.normal())
                .collect();
            Case {
                tensions: t,
                tip_mm: [tip[0], tip[1], tip[2]],
                reading_mm,
            }
        })
        .collect()
}

fn check(profile: &str, t_max: f64, seed: u64) {
    let est = noise_only(profile, Some(NOISE_MM));
    let cases = cases(&est, 500, t_max, &mut Rng::raw(seed));
    let estimates: Vec<Estimate> = cases
        .iter()
        .map(|c| {
            est.estimate(&c.reading_mm, &SlackChoice::Auto, None)
                .unwrap()
        })
        .collect();

    let (mut inside, mut counted) = (0usize, 0usize);
    let mut tip_inside = [0usize; 3];
    let mut flagged = 0;
    for (c, e) in cases.iter().zip(&estimates) {
        assert!(e.converged(), "{:?}", e.quality);
        if e.quality.label() == "poor fit" {
            flagged += 1;
        }
        for (j, sd) in e.tensions_sd_n.iter().enumerate() {
            if let Some(sd) = *sd
                && e.tensions_n[j] > 3.0 * sd
            {
                counted += 1;
                if (e.tensions_n[j] - c.tensions[j]).abs() <= 1.96 * sd {
                    inside += 1;
                }
            }
        }
        for (axis, inside) in tip_inside.iter_mut().enumerate() {
            if (e.tip_mm[axis] - c.tip_mm[axis]).abs() <= 1.96 * e.tip_sd_mm[axis] {
                *inside += 1;
            }
        }
    }
    let frac = inside as f64 / counted as f64;
    let tip_frac = tip_inside.map(|k| k as f64 / cases.len() as f64);
    println!(
        "{profile}: {counted} tensions above 3 sd, {:.1} % within 1.96 sd; tip x, y, z within \
         1.96 sd: {:.1} %, {:.1} %, {:.1} %; flagged at the true noise: {flagged}",
        100.0 * frac,
        100.0 * tip_frac[0],
        100.0 * tip_frac[1],
        100.0 * tip_frac[2]
    );
    assert!(counted > 500, "only {counted} well-determined tensions");
    assert!((0.93..=0.97).contains(&frac), "tension coverage {frac}");
    for (axis, f) in tip_frac.iter().enumerate() {
        assert!((0.93..=0.97).contains(f), "tip axis {axis} coverage {f}");
    }
    // Honest noise: 1 row in 1000 flagged.
    assert!(flagged <= 3, "{flagged} rows flagged at the true noise");

    // The same readings with the noise declared 3 times too small.
    let small = noise_only(profile, Some(NOISE_MM / 3.0));
    let mut flagged = 0;
    let mut predicted = 0.0;
    for c in &cases {
        let e = small
            .estimate(&c.reading_mm, &SlackChoice::Auto, None)
            .unwrap();
        if e.quality.label() == "poor fit" {
            flagged += 1;
        }
        // chi2 is 9 times too large: P(9 chi2_dof > q_0.999) = P(chi2_dof > q_0.999 / 9).
        let dist = ChiSquared::new(e.dof as f64).unwrap();
        predicted += dist.sf(dist.inverse_cdf(0.999) / 9.0);
    }
    let flagged = flagged as f64 / cases.len() as f64;
    let predicted = predicted / cases.len() as f64;
    println!(
        "{profile}, noise declared 3x too small: {:.1} % flagged, {:.1} % predicted",
        100.0 * flagged,
        100.0 * predicted
    );
    assert!(
        (flagged - predicted).abs() <= 0.05,
        "flagged {flagged}, predicted {predicted}"
    );
}

#[test]
fn single_3_uncertainty_covers_the_truth() {
    check("single-3", 8.0, 0xC0_5E12_0003);
}

#[test]
fn two_6_uncertainty_covers_the_truth() {
    check("two-6", 4.0, 0xC0_5E12_0006);
}
