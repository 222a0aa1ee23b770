//! The demo stream: its noise is standard normal and its sweep visits every sector with one cable
//! slack.

use cablescope::model::Robot;
use cablescope::stream::demo::*;

#[test]
fn noise_is_standard_normal() {
    let mut n = Noise::new(7);
    let xs: Vec<f64> = (0..20000).map(|_| n.gaussian()).collect();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
    assert!(mean.abs() < 0.03, "mean {mean}");
    assert!((var - 1.0).abs() < 0.05, "variance {var}");
}

#[test]
fn sweep_visits_every_sector_with_one_cable_slack() {
    let robot = Robot::from_profile(&cablescope::model::Profile::default_builtin());
    for k in 0..36 {
        let t = SWEEP_PERIOD_S * k as f64 / 36.0;
        let tensions = sweep_tensions(&robot, t);
        assert!(tensions.contains(&0.0), "t {t}: {tensions:?}");
        assert!(tensions.iter().any(|&x| x > 1.5), "t {t}: {tensions:?}");
    }
}
