//! Estimation under measurement noise: Gaussian noise of 0.05 mm on every displacement (and
//! declared as such with the estimator's noise option), over a few hundred random single-3
//! cases with one slack cable. The README states the measured distribution; the bounds below
//! are those measurements with margin.

use crate::support::{Rng, percentile};
use cablescope::estimate::{Estimator, EstimatorOptions, Quality, SlackChoice};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};

#[test]
fn tension_errors_under_0_05_mm_noise() {
    let robot = Robot::from_profile(&Profile::builtin("single-3").unwrap());
    let est = Estimator::new(
        robot.clone(),
        EstimatorOptions::with_readings(Some(0.05), Some(0.0)),
    )
    .unwrap();
    let mut rng = Rng::raw(0xC0FF_EE12_3456_789A);
    let cases = 300;
    let mut errors = Vec::with_capacity(cases * 3);
    let mut wrong_slack = 0;
    let mut poor = 0;
    for _ in 0..cases {
        // Two driven cables with tensions up to 8 N, the third slack.
        let slack = (rng.uniform() * 3.0) as usize % 3;
        let t: Vec<f64> = (0..3)
            .map(|j| if j == slack { 0.0 } else { 8.0 * rng.uniform() })
            .collect();
        let eq =
            solve_equilibrium(&robot, &t, Some(est.rest()), &SolverOptions::default()).unwrap();
        let measured: Vec<f64> = eq
            .eval
            .sensing
            .iter()
            .map(|d| d * 1e3 + 0.05 * rng.normal())
            .collect();
        let e = est.estimate(&measured, &SlackChoice::Auto, None).unwrap();
        assert!(e.converged());
        if e.quality != Quality::Good {
            poor += 1;
        }
        // A slack pick is wrong only if it drops a cable that carries real load.
        if t[e.slack[0]] > 0.5 {
            wrong_slack += 1;
        }
        errors.extend(e.tensions_n.iter().zip(&t).map(|(a, b)| (a - b).abs()));
    }
    errors.sort_by(f64::total_cmp);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let (p50, p95, max) = (
        percentile(&errors, 0.5),
        percentile(&errors, 0.95),
        errors[errors.len() - 1],
    );
    println!(
        "{cases} cases: |T error| mean {mean:.4} N, rms {rms:.4} N, median {p50:.4} N, 95th {p95:.4} N, max {max:.4} N; \
         wrong slack (cable > 0.5 N dropped) {wrong_slack}, poor fits {poor}"
    );
    // The fit test flags 1 in 1000 rows of honest noise: 0.3 expected here.
    assert!(poor <= 2, "{poor} poor fits under the declared noise");
    assert!(p50 < 0.02, "median {p50}");
    assert!(p95 < 0.1, "95th percentile {p95}");
    assert!(max < 0.25, "max {max}");
    assert!(wrong_slack <= cases / 50, "{wrong_slack} wrong slack picks");
}
