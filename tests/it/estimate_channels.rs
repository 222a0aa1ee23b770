//! Issue 24: more sensors in one fit (docs/model.md, "More sensors in the same fit"), on rows
//! simulated by the model with this file's seeds: each channel's sensitivity against central
//! differences, what motor encoders do to the tension sd, a load cell seeing a wrong stiffness,
//! a tip tracker seeing a wrong gravity.

use crate::support::Rng;
use cablescope::estimate::fit::sensitivities;
use cablescope::estimate::{Estimate, Estimator, EstimatorOptions, Quality, SlackChoice};
use cablescope::model::{Equilibrium, Profile, Robot, SolverOptions, solve_equilibrium};

const SINGLE3: &str = include_str!("../../profiles/single-3.toml");
const TWO6: &str = include_str!("../../profiles/two-6.toml");

/// `text` with its model error line dropped and, after each `[[actuating]]` entry's
/// `end_disk`, the `extra` keys of that cable (`extra[j]`), and `tail` appended.
fn with_channels(text: &str, extra: &[&str], tail: &str) -> Profile {
    let mut out = String::new();
    let mut actuating = 0;
    let mut in_actuating = false;
    for line in text.lines() {
        if line.starts_with("model_error_mm") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.starts_with("[[actuating]]") {
            in_actuating = true;
        } else if line.starts_with("[[") {
            in_actuating = false;
        }
        if in_actuating && line.starts_with("end_disk") {
            if let Some(e) = extra.get(actuating) {
                out.push_str(e);
                out.push('\n');
            }
            actuating += 1;
        }
    }
    out.push_str(tail);
    Profile::from_toml_str(&out, "channels.toml").unwrap()
}

fn solve(robot: &Robot, t: &[f64]) -> Equilibrium {
    solve_equilibrium(robot, t, None, &SolverOptions::default()).unwrap()
}

#[test]
fn every_channel_s_sensitivity_matches_central_differences() {
    let p = with_channels(
        SINGLE3,
        &[
            "encoder_noise_mm = 0.01\nstretch_mm_per_n = 0.05\nload_cell_noise_n = 0.05",
            "encoder_noise_mm = 0.01\nstretch_mm_per_n = 0.03",
            "encoder_noise_mm = 0.01",
        ],
        "\n[tracker]\nnoise_mm = 0.5\ntranslation_mm = [10.0, 20.0, 30.0]\nrotation_deg = [5.0, 10.0, 15.0]\n",
    );
    let robot = Robot::from_profile(&p);
    assert_eq!(robot.reading_count(), 3 + 3 + 1 + 3);
    let t = [3.0, 1.0, 0.0];
    let eq = solve(&robot, &t);
    let s = sensitivities(&eq).unwrap();
    let h = 1e-4;
    for c in 0..3 {
        let mut lo = t;
        let mut hi = t;
        lo[c] -= h;
        hi[c] += h;
        // Signed tensions: cable 3 is at zero.
        let signed = |t: &[f64]| {
            cablescope::model::equilibrium::solve_equilibrium_signed(
                &robot,
                t,
                Some(&eq),
                &SolverOptions::default(),
            )
            .unwrap()
        };
        let (a, b) = (signed(&lo), signed(&hi));
        for i in 0..robot.reading_count() {
            let fd = (b.eval.readings[i] - a.eval.readings[i]) / (2.0 * h);
            let an = s[(i, c)];
            assert!(
                (fd - an).abs() <= 1e-6 * an.abs().max(1e-3),
                "reading {i}, cable {}: {an} vs {fd}",
                c + 1
            );
        }
    }
    // The load cell reads its cable's tension, the encoders the displacement and stretch.
    assert!((eq.eval.readings[6] - 3.0).abs() < 1e-12);
    let lambda = eq.eval.actuation[0] * 1e3;
    assert!((eq.eval.readings[3] - (lambda + 0.05 * 3.0)).abs() < 1e-9);
}

/// The readings of `robot` at `t` with Gaussian noise of each channel's own sigma.
fn noisy(robot: &Robot, est: &Estimator, t: &[f64], rng: &mut Rng) -> Vec<f64> {
    let eq = solve(robot, t);
    eq.eval
        .readings
        .iter()
        .zip(est.sigma_mm())
        .map(|(r, s)| r + s * rng.normal())
        .collect()
}

fn estimate(est: &Estimator, d: &[f64]) -> Estimate {
    est.estimate(d, &SlackChoice::Auto, None).unwrap()
}

/// The tension sd of the estimator without and with motor encoders on every actuating cable,
/// and the observed spread of the estimates with encoders over 200 noisy draws.
fn encoder_gain(text: &str, t: &[f64], seed: u64) {
    let r = t.len();
    let plain = with_channels(text, &[], "");
    let encoders: Vec<&str> = vec!["encoder_noise_mm = 0.02"; r];
    let with = with_channels(text, &encoders, "");
    let opts = || EstimatorOptions {
        pull_threshold_chi2: Some(0.0),
        ..EstimatorOptions::default()
    };
    let est_plain = Estimator::new(Robot::from_profile(&plain), opts()).unwrap();
    let robot = Robot::from_profile(&with);
    let est = Estimator::new(robot.clone(), opts()).unwrap();
    let exact = |est: &Estimator, robot: &Robot| {
        let eq = solve(robot, t);
        estimate(est, eq.eval.readings.as_slice())
    };
    let a = exact(&est_plain, &Robot::from_profile(&plain));
    let b = exact(&est, &robot);
    let mut rng = Rng::raw(seed);
    let draws: Vec<Vec<f64>> = (0..200)
        .map(|_| estimate(&est, &noisy(&robot, &est, t, &mut rng)).tensions_n)
        .collect();
    for j in (0..r).filter(|&j| t[j] > 0.0) {
        let (sa, sb) = (a.tensions_sd_n[j].unwrap(), b.tensions_sd_n[j].unwrap());
        let drop = 1.0 - sb / sa;
        let mean = draws.iter().map(|d| d[j]).sum::<f64>() / 200.0;
        let spread = (draws.iter().map(|d| (d[j] - mean).powi(2)).sum::<f64>() / 199.0).sqrt();
        println!(
            "T{}: sd {sa:.4} -> {sb:.4} N ({:.0} % less); observed spread {spread:.4} N",
            j + 1,
            100.0 * drop
        );
        assert!((0.40..=0.50).contains(&drop), "T{}: {drop}", j + 1);
        assert!(
            (spread / sb - 1.0).abs() <= 0.10,
            "T{}: {spread} vs {sb}",
            j + 1
        );
    }
}

#[test]
fn motor_encoders_cut_the_tension_sd_by_40_to_50_percent() {
    encoder_gain(SINGLE3, &[5.0, 2.0, 0.0], 0x24_1001);
    encoder_gain(TWO6, &[3.0, 1.0, 0.0, 0.0, 2.0, 1.0], 0x24_1002);
}

/// Share of `rows` random single-3 readings of a robot whose stiffness is `scale` times the
/// profile's that the estimator with `profile` flags.
fn flagged_share(profile: &Profile, truth: &Profile, rows: usize, seed: u64) -> f64 {
    let est = Estimator::new(Robot::from_profile(profile), EstimatorOptions::default()).unwrap();
    let robot = Robot::from_profile(truth);
    let mut rng = Rng::raw(seed);
    let mut flagged = 0;
    for _ in 0..rows {
        let t = [1.0 + 4.0 * rng.uniform(), 2.0 * rng.uniform(), 0.0];
        let d = noisy(&robot, &est, &t, &mut rng);
        if matches!(estimate(&est, &d).quality, Quality::Poor(_)) {
            flagged += 1;
        }
    }
    flagged as f64 / rows as f64
}

/// `p` with its core's moduli times `scale`.
fn stiffer(mut p: Profile, scale: f64) -> Profile {
    p.core.youngs_modulus_pa *= scale;
    p.core.shear_modulus_pa *= scale;
    p
}

#[test]
fn a_load_cell_sees_a_wrong_stiffness_that_displacements_cannot() {
    let load_cell = ["load_cell_noise_n = 0.05"];
    let nominal = with_channels(SINGLE3, &load_cell, "");
    let truth = stiffer(nominal.clone(), 1.2);
    let with = flagged_share(&nominal, &truth, 300, 0x24_2001);
    let plain = with_channels(SINGLE3, &[], "");
    let without = flagged_share(&plain, &stiffer(plain.clone(), 1.2), 300, 0x24_2002);
    println!(
        "stiffness x1.2: flagged {:.1} % with a load cell, {:.1} % without",
        100.0 * with,
        100.0 * without
    );
    assert!(with >= 0.75, "{with}");
    assert!(without <= 0.02, "{without}");
}

#[test]
fn a_tip_tracker_sees_a_wrong_gravity() {
    let tracker = "\n[tracker]\nnoise_mm = 0.5\n";
    let nominal = with_channels(SINGLE3, &[], tracker);
    let mut truth = nominal.clone();
    truth.environment.gravity_mps2 = [0.0, -9.81, 0.0];
    let share = flagged_share(&nominal, &truth, 200, 0x24_3001);
    println!(
        "gravity turned 90 deg: {:.1} % flagged with a tracker",
        100.0 * share
    );
    assert!(share >= 0.95, "{share}");
}

#[test]
fn a_robot_with_encoders_and_no_sensing_cable_is_estimated() {
    // Two free tensions, three encoder readings: enough.
    let text: String = SINGLE3.split("[[sensing]]").next().unwrap().to_string();
    let p = with_channels(&text, &["encoder_noise_mm = 0.01"; 3], "");
    assert!(p.sensing.is_empty());
    let robot = Robot::from_profile(&p);
    let est = Estimator::new(robot.clone(), EstimatorOptions::default()).unwrap();
    let eq = solve(&robot, &[4.0, 1.0, 0.0]);
    let e = estimate(&est, eq.eval.readings.as_slice());
    assert!(e.converged());
    assert!((e.tensions_n[0] - 4.0).abs() < 1e-4 && (e.tensions_n[1] - 1.0).abs() < 1e-4);
    // Bad input: a profile declaring too few readings, a load cell noise out of range.
    let too_few = text.replace(
        "[[actuating]]\nradius_mm = 12.5\nangle_deg = 0.0\nend_disk = 8",
        "[[actuating]]\nradius_mm = 12.5\nangle_deg = 0.0\nend_disk = 8\nencoder_noise_mm = 0.01",
    );
    let err = Profile::from_toml_str(&too_few, "few.toml").unwrap_err();
    assert_eq!(err.key(), Some("sensing"), "{err}");
    let bad = SINGLE3.replacen("end_disk = 8", "end_disk = 8\nload_cell_noise_n = -1", 1);
    let err = Profile::from_toml_str(&bad, "bad.toml").unwrap_err();
    assert_eq!(err.key(), Some("actuating[1].load_cell_noise_n"), "{err}");
    // A reading count other than the channels' is refused naming them.
    let e = est
        .estimate(&[1.0, 2.0], &SlackChoice::Auto, None)
        .unwrap_err();
    assert_eq!(e.to_string(), "expected 3 readings (a1, a2, a3), got 2");
    let e = est
        .estimate(&[1.0, f64::NAN, 2.0], &SlackChoice::Auto, None)
        .unwrap_err();
    assert!(e.to_string().starts_with("reading a2 is NaN"), "{e}");
}
