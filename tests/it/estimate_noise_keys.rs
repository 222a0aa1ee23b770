//! The noise and the model error of every sensing channel: `[measurement] noise_mm` and
//! `model_error_mm`, a cable's own, the estimator's options, `--noise-mm` and
//! `--model-error-mm`; `[estimation] pull_threshold_chi2` and `--driven`; bad values are refused
//! naming the key or flag.

use crate::support::run_cli;
use cablescope::estimate::{
    EstimateError, Estimator, EstimatorOptions, ModelError, Noise, SlackChoice,
};
use cablescope::model::{Profile, ProfileError, Robot, SolverOptions, solve_equilibrium};

const SINGLE_3: &str = include_str!("../../profiles/single-3.toml");

fn reject(text: &str) -> ProfileError {
    match Profile::from_toml_str(text, "lab/noisy.toml") {
        Ok(p) => panic!("accepted: {:?}", p.measurement),
        Err(e) => e,
    }
}

#[test]
fn built_in_profiles_declare_0_02_mm_of_noise_and_their_model_error() {
    for (name, model_error) in [("single-3", 0.564), ("single-4", 0.23), ("two-6", 0.214)] {
        let p = Profile::builtin(name).unwrap();
        let n = p.sensing.len();
        assert_eq!(p.measurement.noise_mm, 0.02, "{name}");
        assert_eq!(p.sensing_noise_mm(), vec![0.02; n], "{name}");
        assert_eq!(p.sensing_model_error_mm(), vec![model_error; n], "{name}");
        let sigma = p.sensing_sigma_mm();
        assert_eq!(sigma, vec![0.02f64.hypot(model_error); n], "{name}");
        assert_eq!(Robot::from_profile(&p).sensing_sigma_mm(), sigma);
        assert_eq!(p.estimation.pull_threshold_chi2, 6.63);
    }
}

#[test]
fn bad_model_errors_and_pull_thresholds_are_refused_naming_the_key() {
    let line = "model_error_mm = 0.564";
    assert!(SINGLE_3.contains(line));
    for bad in ["-0.1", "nan", "inf", "11.0", "1e300"] {
        let err = reject(&SINGLE_3.replace(line, &format!("model_error_mm = {bad}")));
        assert_eq!(
            err.key(),
            Some("measurement.model_error_mm"),
            "{bad}: {err}"
        );
        assert!(
            err.to_string()
                .starts_with("lab/noisy.toml: measurement.model_error_mm: must be"),
            "{err}"
        );
    }
    // A cable's own model error, and the threshold of parsimony.
    let last = SINGLE_3.rfind("end_disk = 8").unwrap() + "end_disk = 8".len();
    let per_cable = |v: &str| {
        format!(
            "{}
model_error_mm = {v}{}",
            &SINGLE_3[..last],
            &SINGLE_3[last..]
        )
    };
    let err = reject(&per_cable("-1"));
    assert_eq!(err.key(), Some("sensing[3].model_error_mm"), "{err}");
    let p = Profile::from_toml_str(&per_cable("0.1"), "lab/own.toml").unwrap();
    assert_eq!(p.sensing_model_error_mm(), vec![0.564, 0.564, 0.1]);
    for bad in ["-1", "nan", "101"] {
        let err = reject(&format!(
            "{SINGLE_3}
[estimation]
pull_threshold_chi2 = {bad}
"
        ));
        assert_eq!(
            err.key(),
            Some("estimation.pull_threshold_chi2"),
            "{bad}: {err}"
        );
    }
    let off = Profile::from_toml_str(
        &format!(
            "{SINGLE_3}
[estimation]
pull_threshold_chi2 = 0
"
        ),
        "lab/off.toml",
    )
    .unwrap();
    assert_eq!(off.estimation.pull_threshold_chi2, 0.0);
    // Off, the lowest chi2 wins: the README reading keeps T3's 0.046 N.
    let e = Estimator::new(Robot::from_profile(&off), EstimatorOptions::default())
        .unwrap()
        .estimate(&[9.17, -4.48, -4.34], &SlackChoice::Auto, None)
        .unwrap();
    assert!(
        e.tensions_n[2] > 0.04 && e.pinned.is_empty(),
        "{:?}",
        e.tensions_n
    );
}

#[test]
fn absent_noise_is_0_02_mm_and_a_cable_overrides_it() {
    let start = SINGLE_3.find("[measurement]").unwrap();
    let end = start + SINGLE_3[start..].find("\n\n").unwrap();
    let without = format!("{}{}", &SINGLE_3[..start], &SINGLE_3[end..]);
    assert!(!without.contains("noise_mm"));
    let p = Profile::from_toml_str(&without, "lab/plain.toml").unwrap();
    assert_eq!(p.sensing_sigma_mm(), vec![0.02; 3]);
    assert_eq!(p.sensing_model_error_mm(), vec![0.0; 3]);

    let custom = SINGLE_3.replace("noise_mm = 0.02", "noise_mm = 0.05");
    let second = "angle_deg = 120.0\nend_disk = 8\n";
    // The second sensing cable is the last `angle_deg = 120.0` entry of the file.
    let at = custom.rfind(second).unwrap() + second.len();
    let custom = format!("{}noise_mm = 0.2\n{}", &custom[..at], &custom[at..]);
    let p = Profile::from_toml_str(&custom, "lab/custom.toml").unwrap();
    assert_eq!(p.sensing_noise_mm(), vec![0.05, 0.2, 0.05]);
    // The copy written beside a session log keeps both, and the model error.
    let again = Profile::from_toml_str(&p.to_toml_string(), "copy").unwrap();
    assert_eq!(again.sensing_noise_mm(), vec![0.05, 0.2, 0.05]);
    assert_eq!(again.sensing_model_error_mm(), vec![0.564; 3]);
}

#[test]
fn bad_noise_values_are_refused_naming_the_key() {
    for bad in ["0.0", "-0.02", "nan", "inf", "1e-320", "11.0"] {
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
    assert_eq!(e.noise_mm(), &[0.02, 0.02, 0.02]);
    assert_eq!(e.model_error_mm(), &[0.564, 0.564, 0.564]);
    assert_eq!(e.sigma_mm(), &[0.02f64.hypot(0.564); 3]);
    // A new noise leaves the model error: it is not the instrument.
    let e = Estimator::new(robot.clone(), EstimatorOptions::with_noise_mm(Some(0.1))).unwrap();
    assert_eq!(e.sigma_mm(), &[0.1f64.hypot(0.564); 3]);
    let e = Estimator::new(
        robot.clone(),
        EstimatorOptions::with_readings(Some(0.1), Some(0.0)),
    )
    .unwrap();
    assert_eq!(e.sigma_mm(), &[0.1, 0.1, 0.1]);
    let per = EstimatorOptions {
        noise: Noise::PerChannel(vec![0.01, 0.02, 0.04]),
        model_error: ModelError::Uniform(0.0),
        ..EstimatorOptions::default()
    };
    let e = Estimator::new(robot.clone(), per).unwrap();
    assert_eq!(e.sigma_mm(), &[0.01, 0.02, 0.04]);

    // chi2 weighs each residual by its own sigma: the same reading with a 4x noisier
    // channel 3 has the residual of that channel counted 16x less.
    let eq = solve_equilibrium(&robot, &[3.0, 1.0, 0.0], None, &SolverOptions::default()).unwrap();
    let mut d = eq.eval.sensing_mm();
    d[2] += 0.1;
    let even = Estimator::new(
        robot.clone(),
        EstimatorOptions::with_readings(Some(0.02), Some(0.0)),
    )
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
            model_error: ModelError::Uniform(0.0),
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
        Noise::Uniform(1e-320),
        Noise::PerChannel(vec![0.02, -0.02, 0.02]),
        Noise::PerChannel(vec![0.02, 0.02]),
    ] {
        let opts = EstimatorOptions {
            noise: bad.clone(),
            ..EstimatorOptions::default()
        };
        match Estimator::new(robot.clone(), opts) {
            Err(EstimateError::Noise(msg)) => assert!(!msg.to_string().is_empty()),
            other => panic!(
                "{bad:?} accepted: {:?}",
                other.map(|e| e.sigma_mm().to_vec())
            ),
        }
    }
    for bad in [
        ModelError::Uniform(-0.1),
        ModelError::Uniform(f64::INFINITY),
        ModelError::PerChannel(vec![0.1]),
    ] {
        let opts = EstimatorOptions {
            model_error: bad.clone(),
            ..EstimatorOptions::default()
        };
        assert!(
            matches!(
                Estimator::new(robot.clone(), opts),
                Err(EstimateError::ModelError(_))
            ),
            "{bad:?}"
        );
    }
    let opts = EstimatorOptions {
        pull_threshold_chi2: Some(-1.0),
        ..EstimatorOptions::default()
    };
    assert!(matches!(
        Estimator::new(robot, opts),
        Err(EstimateError::PullThreshold(_))
    ));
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
    assert_eq!(
        v["model_error_mm"],
        serde_json::json!([0.564, 0.564, 0.564])
    );
    for (flag, bad) in [
        ("--noise-mm", "0"),
        ("--noise-mm", "-0.1"),
        ("--noise-mm", "nan"),
        ("--noise-mm", "inf"),
        ("--noise-mm", "1e-320"),
        ("--model-error-mm", "-0.1"),
        ("--model-error-mm", "nan"),
        ("--model-error-mm", "1e9"),
    ] {
        for command in ["estimate", "stream", "replay"] {
            let mut args = vec![command];
            match command {
                "estimate" => args.extend(["--displacements", "1,2,3"]),
                "stream" => args.extend(["--demo", "--samples", "1", "--log-dir", "/nonexistent"]),
                _ => args.extend([
                    "/nonexistent.csv",
                    "--headless",
                    "--output",
                    "/nonexistent-out.csv",
                    "--profile",
                    "single-3",
                ]),
            }
            args.extend([flag, bad]);
            let (code, _, err) = run_cli(&args);
            assert_eq!(code, 2, "{args:?}");
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(
                err.starts_with(&format!("cablescope: {flag} must be ")),
                "{args:?}: {err}"
            );
        }
    }
}

#[test]
fn driven_cables_are_checked_against_the_robot() {
    let reading = "-3.23,5.62,-1.96,1.81,3.56,-5.21";
    let estimate = |extra: &[&str]| {
        let mut args = vec![
            "estimate",
            "--profile",
            "two-6",
            "--displacements",
            reading,
            "--json",
        ];
        args.extend(extra);
        run_cli(&args)
    };
    let (code, out, err) = estimate(&["--driven", "2"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let t = v["tensions_n"].as_array().unwrap();
    assert!(t[1].as_f64().unwrap() > 4.0, "{v}");
    for j in [0, 2, 3, 4, 5] {
        assert_eq!(t[j].as_f64().unwrap(), 0.0, "T{}: {v}", j + 1);
    }
    assert_eq!(v["slack"], serde_json::json!([1, 4]));
    assert_eq!(v["pinned"], serde_json::json!([3, 5, 6]));
    for (bad, says) in [
        ("2,2", "cable 2 is named twice"),
        ("0", "'0' is not a cable number"),
        (
            "7",
            "cable 7 does not exist (the robot has 6 actuating cables)",
        ),
        (
            "1,2,3",
            "every cable of segment 1 (cables 1, 2, 3) is driven",
        ),
        ("x", "'x' is not a cable number"),
    ] {
        let (code, _, err) = estimate(&["--driven", bad]);
        assert_eq!(code, 2, "{bad}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(says), "{bad}: {err}");
    }
    let (code, _, err) = estimate(&["--driven", "2", "--slack", "1,4"]);
    assert_eq!(code, 2);
    assert!(err.contains("either --driven or --slack"), "{err}");
}
