//! Issue 24's filter over time (docs/model.md, "Filtering a stream over time") on tracked single-3
//! streams at 1 kHz, 0.02 mm noise declared, a = 10 N/s^2: on a constant tension the filtered
//! sd is at most 0.3 of the per-sample one; on a 1 N/s ramp the mean filtered error is at most
//! the per-sample sd; after a 1 N step the filtered tension is within 2 per-sample sd of the
//! new value within 10 samples.

use crate::support::noise_only;
use crate::support::{Rng, noisy_sensing};
use cablescope::estimate::filter::{FilterSettings, Filtered, TensionFilter};
use cablescope::estimate::{Estimator, SlackChoice, Tracker};

const DT: f64 = 1e-3;

/// Per sample: the true T1, the sample's own estimate of it, and the filtered one.
fn run(
    est: &Estimator,
    t1: impl Fn(usize) -> f64,
    samples: usize,
    seed: u64,
) -> Vec<(f64, f64, f64)> {
    let mut rng = Rng::raw(seed);
    let mut tracker = Tracker::new();
    let mut filter = TensionFilter::new(
        3,
        FilterSettings {
            accel_n_per_s2: 10.0,
        },
    );
    let mut out = Filtered::default();
    let mut warm = None;
    (0..samples)
        .map(|i| {
            let t = [t1(i), 1.0, 0.0];
            let d = noisy_sensing(est, &t, &mut warm, 0.02, &mut rng);
            let e = tracker.estimate(est, &d, &SlackChoice::Auto).unwrap();
            filter.update(i as f64 * DT, e, &mut out);
            (t[0], e.tensions_n[0], out.tensions_n[0])
        })
        .collect()
}

fn spread(v: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    (v.map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn a_constant_tension_is_filtered_to_under_a_third_of_its_scatter() {
    let est = noise_only("single-3", None);
    let rows = run(&est, |_| 3.0, 3000, 0x24_0001);
    let tail = &rows[1000..];
    let own = spread(tail.iter().map(|r| r.1));
    let filtered = spread(tail.iter().map(|r| r.2));
    println!(
        "sd per sample {own:.5} N, filtered {filtered:.5} N ({:.2})",
        filtered / own
    );
    assert!(filtered <= 0.3 * own, "{filtered} vs {own}");
}

#[test]
fn a_ramp_is_followed_without_lag() {
    let est = noise_only("single-3", None);
    let rows = run(&est, |i| 2.0 + i as f64 * DT, 3000, 0x24_0002);
    let tail = &rows[1000..];
    let own = spread(tail.iter().map(|r| r.1 - r.0));
    let bias = tail.iter().map(|r| r.2 - r.0).sum::<f64>() / tail.len() as f64;
    println!("ramp: per-sample sd {own:.5} N, mean filtered error {bias:.5} N");
    assert!(bias.abs() <= own, "{bias} vs {own}");
}

#[test]
fn a_step_is_taken_within_ten_samples() {
    let est = noise_only("single-3", None);
    let rows = run(&est, |i| if i < 1500 { 2.0 } else { 3.0 }, 1600, 0x24_0003);
    let own = spread(rows[500..1500].iter().map(|r| r.1 - r.0));
    let settled = (1500..1600)
        .find(|&i| (rows[i].2 - 3.0).abs() <= 2.0 * own)
        .unwrap();
    println!(
        "step settled {} samples after it (sd {own:.5} N)",
        settled - 1500
    );
    assert!(settled - 1500 <= 10, "{}", settled - 1500);
    // And it stays settled.
    assert!(rows[1520..].iter().all(|r| (r.2 - 3.0).abs() <= 3.0 * own));
}

/// `src/estimate/filter.rs`, unit by unit.
mod filter {
    use cablescope::estimate::filter::*;

    #[test]
    fn a_constant_reading_settles_and_its_variance_falls() {
        let mut c = CableFilter::default();
        c.start(2.0, 0.01);
        for _ in 0..2000 {
            c.predict(1e-3, 10.0);
            assert!(!c.update(2.0, 0.01));
        }
        assert!((c.x[0] - 2.0).abs() < 1e-9);
        // At 1 kHz, a = 10 N/s^2 and sd 0.1 N the filtered sd is about a fifth.
        let ratio = c.p[0].sqrt() / 0.1;
        assert!(ratio < 0.3, "{ratio}");
        // P stays symmetric and positive.
        assert!((c.p[1] - c.p[2]).abs() < 1e-15 && c.p[0] > 0.0 && c.p[3] > 0.0);
    }

    #[test]
    fn three_outliers_in_a_row_restart_the_cable() {
        let mut c = CableFilter::default();
        c.start(1.0, 1e-4);
        for _ in 0..100 {
            c.predict(1e-3, 10.0);
            c.update(1.0, 1e-4);
        }
        c.predict(1e-3, 10.0);
        assert!(!c.update(2.0, 1e-4));
        c.predict(1e-3, 10.0);
        assert!(!c.update(2.0, 1e-4));
        c.predict(1e-3, 10.0);
        assert!(c.update(2.0, 1e-4));
        assert_eq!(c.x, [2.0, 0.0]);
    }
}
