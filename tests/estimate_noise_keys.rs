//! The noise of every sensing channel: `[measurement] noise_mm`, a cable's own `noise_mm`, the
//! estimator's option and `--noise-mm`; bad values are refused naming the key or flag.

mod common;

use cablescope::estimate::{EstimateError, Estimator, EstimatorOptions, Noise, SlackChoice};
use cablescope::model::{Profile, ProfileError, Robot, SolverOptions, solve_equilibrium};
use common::run_cli;

const SINGLE_3: &str = include_str!("../profiles/single-3.toml");

fn reject(text: &str) -> ProfileError {
    match Profile::from_toml_str(text, "lab/noisy.toml") {
        Ok(p) => panic!("accepted: {:?}", p.measurement),
        Err(e) => e,
    }
}

#[test]
fn built_in_profiles_declare_0_02_mm_on_every_channel() {
    for name in ["single-3", "single-4", "two-6"] {
        let p = Profile::builtin(name).unwrap();
        assert_eq!(p.measurement.noise_mm, 0.02, "{name}");
        let sigma = p.sensing_sigma_mm();
        assert_eq!(sigma, vec![0.02; p.sensing.len()], "{name}");
        assert_eq!(Robot::from_profile(&p).sensing_sigma_mm(), sigma.as_slice());
    }
}

#[test]
fn absent_noise_is_0_02_mm_and_a_cable_overrides_it() {
    let start = SINGLE_3.find("[measurement]").unwrap();
    let end = start + SINGLE_3[start..].find("\n\n").unwrap();
    let without = format!("{}{}", &SINGLE_3[..start], &SINGLE_3[end..]);
    assert!(!without.contains("noise_mm"));
    let p = Profile::from_toml_str(&without, "lab/plain.toml").unwrap();
    assert_eq!(p.sensing_sigma_mm(), vec![0.02; 3]);

    let custom = SINGLE_3.replace("noise_mm = 0.02", "noise_mm = 0.05");
    let second = "angle_deg = 120.0\nend_disk = 8\n";
    // The second sensing cable is the last `angle_deg = 120.0` entry of the file.
    let at = custom.rfind(second).unwrap() + second.len();
    let custom = format!("{}noise_mm = 0.2\n{}", &custom[..at], &custom[at..]);
    let p = Profile::from_toml_str(&custom, "lab/custom.toml").unwrap();
    assert_eq!(p.sensing_sigma_mm(), vec![0.05, 0.2, 0.05]);
    // The copy written beside a session log keeps both.
    let again = Profile::from_toml_str(&p.to_toml_string(), "copy").unwrap();
    assert_eq!(again.sensing_sigma_mm(), vec![0.05, 0.2, 0.05]);
}

#[test]
fn bad_noise_values_are_refused_naming_the_key() {
    for bad in ["0.0", "-0.02", "nan", "inf"] {
        let text = SINGLE_3.replace("noise_mm = 0.02", &format!("noise_mm = {bad}"));
        let err = reject(&text);
        assert_eq!(err.key(), Some("measurement.noise_mm"), "{bad}: {err}");
        let msg = err.to_string();
        assert!(
            msg.starts_with("lab/noisy.toml: measurement.noise_mm: must be"),
            "{msg}"
        );
    }
    let last = SINGLE_3.rfind("end_disk = 8").unwrap() + "end_disk = 8".len();
    let text = format!("{}\nnoise_mm = 0.0{}", &SINGLE_3[..last], &SINGLE_3[last..]);
    let err = reject(&text);
    assert_eq!(err.key(), Some("sensing[3].noise_mm"), "{err}");
    assert!(err.to_string().contains("greater than 0 (got 0)"), "{err}");
}

#[test]
fn the_estimator_option_sets_sigma_per_channel_and_refuses_bad_ones() {
    let robot = Robot::from_profile(&Profile::builtin("single-3").unwrap());
    let e = Estimator::new(robot.clone(), EstimatorOptions::default()).unwrap();
    assert_eq!(e.sigma_mm(), &[0.02, 0.02, 0.02]);
    let e = Estimator::new(robot.clone(), EstimatorOptions::with_noise_mm(Some(0.1))).unwrap();
    assert_eq!(e.sigma_mm(), &[0.1, 0.1, 0.1]);
    let per = EstimatorOptions {
        noise: Noise::PerChannel(vec![0.01, 0.02, 0.04]),
        ..EstimatorOptions::default()
    };
    let e = Estimator::new(robot.clone(), per).unwrap();
    assert_eq!(e.sigma_mm(), &[0.01, 0.02, 0.04]);

    // chi2 weighs each residual by its own sigma: the same reading with a 4x noisier
    // channel 3 has the residual of that channel counted 16x less.
    let eq = solve_equilibrium(&robot, &[3.0, 1.0, 0.0], None, &SolverOptions::default()).unwrap();
    let mut d = eq.eval.sensing_mm();
    d[2] += 0.1;
    let even = Estimator::new(robot.clone(), EstimatorOptions::with_noise_mm(Some(0.02)))
        .unwrap()
        .estimate(&d, &SlackChoice::Fixed(vec![2]), None)
        .unwrap();
    let manual: f64 = even.residual_mm.iter().map(|r| (r / 0.02).powi(2)).sum();
    assert!(
        (even.chi2 - manual).abs() < 1e-6 * manual,
        "{} vs {manual}",
        even.chi2
    );
    // One degree of freedom: the fit absorbs part of the 5-sigma offset.
    assert!(even.chi2 > 5.0, "chi2 {}", even.chi2);
    let uneven = Estimator::new(
        robot.clone(),
        EstimatorOptions {
            noise: Noise::PerChannel(vec![0.02, 0.02, 0.08]),
            ..EstimatorOptions::default()
        },
    )
    .unwrap()
    .estimate(&d, &SlackChoice::Fixed(vec![2]), None)
    .unwrap();
    let manual: f64 = uneven
        .residual_mm
        .iter()
        .zip([0.02, 0.02, 0.08])
        .map(|(r, s)| (r / s).powi(2))
        .sum();
    assert!((uneven.chi2 - manual).abs() < 1e-6 * manual);
    assert!(
        uneven.chi2 < 0.8 * even.chi2,
        "{} vs {}",
        uneven.chi2,
        even.chi2
    );

    for bad in [
        Noise::Uniform(0.0),
        Noise::Uniform(f64::NAN),
        Noise::PerChannel(vec![0.02, -0.02, 0.02]),
        Noise::PerChannel(vec![0.02, 0.02]),
    ] {
        let opts = EstimatorOptions {
            noise: bad.clone(),
            ..EstimatorOptions::default()
        };
        match Estimator::new(robot.clone(), opts) {
            Err(EstimateError::Noise(msg)) => assert!(!msg.is_empty()),
            other => panic!(
                "{bad:?} accepted: {:?}",
                other.map(|e| e.sigma_mm().to_vec())
            ),
        }
    }
}

#[test]
fn noise_flag_is_used_and_checked() {
    let (code, out, err) = run_cli(&[
        "estimate",
        "--displacements",
        "9.3234,-4.3898,-4.3898",
        "--noise-mm",
        "0.1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["noise_mm"], serde_json::json!([0.1, 0.1, 0.1]));
    for bad in ["0", "-0.1", "nan", "inf"] {
        let (code, _, err) = run_cli(&["estimate", "--displacements", "1,2,3", "--noise-mm", bad]);
        assert_eq!(code, 2, "{bad}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.starts_with("cablescope: --noise-mm must be a positive finite number"),
            "{err}"
        );
    }
}
