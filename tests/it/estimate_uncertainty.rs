//! The uncertainty of an estimate against finite differences of the estimator itself: perturb
//! each reading by 1e-4 mm, estimate again (same slack cables), and propagate,
//! `C = A diag(sigma^2) A^T` with `A = d estimate / d reading`. The sd of every free tension,
//! of the tip and of each disk's bend agree to 1 %. Also: what is printed, logged and said with
//! no degree of freedom left.

use crate::support::{TempDir, batch, run_cli};
use cablescope::estimate::{Estimate, Estimator, EstimatorOptions, Noise, Quality, SlackChoice};
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};

/// The quantities whose sd is checked: free tensions, tip x, y, z, per-disk bend.
fn quantities(e: &Estimate) -> Vec<f64> {
    let mut v = e.tensions_n.clone();
    v.extend(e.tip_mm);
    v.extend(e.disks.iter().map(|d| d.bend_deg));
    v
}

fn check_against_differences(profile: &str, tensions: &[f64], noise: Noise) {
    let robot = Robot::from_profile(&Profile::builtin(profile).unwrap());
    let mut opts = EstimatorOptions {
        noise,
        ..EstimatorOptions::with_readings(None, Some(0.0))
    };
    // Converge the fit far below the 1e-4 mm step.
    opts.fit.tolerance_mm = 1e-13;
    let est = Estimator::new(robot.clone(), opts).unwrap();
    let eq = solve_equilibrium(&robot, tensions, None, &SolverOptions::default()).unwrap();
    let d = eq.eval.sensing_mm();
    let e = est.estimate(&d, &SlackChoice::Auto, None).unwrap();
    assert_eq!(e.quality, Quality::Good);
    let fixed = SlackChoice::Fixed(e.slack.clone());
    let h = 1e-4;
    let sigma = est.sigma_mm().to_vec();
    let base = quantities(&e);
    let mut var = vec![0.0; base.len()];
    for j in 0..d.len() {
        let at = |step: f64| {
            let mut dj = d.clone();
            dj[j] += step;
            let p = est.estimate(&dj, &fixed, Some(&e)).unwrap();
            assert_eq!(
                p.tensions_sd_n.iter().flatten().count(),
                e.tensions_sd_n.iter().flatten().count()
            );
            quantities(&p)
        };
        let (plus, minus) = (at(h), at(-h));
        for k in 0..base.len() {
            let a = (plus[k] - minus[k]) / (2.0 * h);
            var[k] += a * a * sigma[j] * sigma[j];
        }
    }
    let r = robot.actuating.len();
    let mut expected: Vec<Option<f64>> = e.tensions_sd_n.clone();
    expected.extend(e.tip_sd_mm.map(Some));
    expected.extend(e.bend_sd_deg.iter().map(|&s| Some(s)));
    for (k, (sd, v)) in expected.iter().zip(&var).enumerate() {
        let fd = v.sqrt();
        match sd {
            Some(sd) => assert!(
                (sd - fd).abs() <= 0.01 * fd.max(1e-9),
                "{profile} quantity {k}: sd {sd} vs finite differences {fd}"
            ),
            // A slack or pinned cable stays at zero whatever the reading.
            None => {
                assert!(k < r, "quantity {k} has no sd");
                assert!(fd < 1e-9, "{profile} T{} moves: {fd}", k + 1);
            }
        }
    }
    println!(
        "{profile} {tensions:?}: sd {:?} N, tip sd {:?} mm, condition {:.1}",
        e.tensions_sd_n, e.tip_sd_mm, e.condition
    );
}

#[test]
fn single_3_sd_matches_finite_differences() {
    check_against_differences("single-3", &[4.0, 1.5, 0.0], Noise::Profile);
}

#[test]
fn two_6_sd_matches_finite_differences_with_unequal_noise() {
    check_against_differences(
        "two-6",
        &[2.0, 0.0, 1.0, 1.5, 3.0, 0.0],
        Noise::PerChannel(vec![0.02, 0.03, 0.02, 0.05, 0.02, 0.01]),
    );
}

#[test]
fn single_4_sd_matches_finite_differences() {
    check_against_differences("single-4", &[0.0, 3.0, 2.0], Noise::Profile);
}

#[test]
fn two_6_has_weakly_seen_tension_directions() {
    // More proximal and less distal tension in the same bending direction is seen weakly: the
    // tensions of a two-6 estimate are not all known alike.
    let robot = Robot::from_profile(&Profile::builtin("two-6").unwrap());
    let est = Estimator::new(
        robot.clone(),
        EstimatorOptions::with_readings(None, Some(0.0)),
    )
    .unwrap();
    let eq = solve_equilibrium(
        &robot,
        &[3.0, 1.0, 0.0, 2.0, 0.0, 0.5],
        None,
        &SolverOptions::default(),
    )
    .unwrap();
    let e = est
        .estimate(&eq.eval.sensing_mm(), &SlackChoice::Auto, None)
        .unwrap();
    assert_eq!(e.dof, 2);
    assert!(e.condition > 3.0, "condition {}", e.condition);
    assert!(e.min_singular_value > 0.0);
    let sds: Vec<f64> = e.tensions_sd_n.iter().flatten().copied().collect();
    assert_eq!(sds.len(), 4);
    assert!(e.tensions_sd_n[2].is_none() && e.tensions_sd_n[4].is_none());
    let (lo, hi) = sds
        .iter()
        .fold((f64::MAX, 0.0f64), |(l, h), &s| (l.min(s), h.max(s)));
    assert!(hi > 1.3 * lo, "sd {sds:?}");
}

#[test]
fn with_no_degree_of_freedom_no_test_is_possible_and_it_says_so() {
    // Two sensing cables for two free tensions: any reading fits exactly. A profile file
    // like that is refused (a robot needs more readings than free tensions), so single-3
    // loses its last sensing cable after loading.
    let text = include_str!("../../profiles/single-3.toml");
    let last = text.rfind("[[sensing]]").unwrap();
    let err = Profile::from_toml_str(&text[..last], "two-sensing.toml").unwrap_err();
    assert!(err.to_string().contains("sensing"), "{err}");
    let mut p = Profile::from_toml_str(text, "single-3.toml").unwrap();
    p.sensing.pop();
    assert_eq!(p.sensing.len(), 2);
    let robot = Robot::from_profile(&p);
    let est = Estimator::new(
        robot.clone(),
        EstimatorOptions::with_readings(None, Some(0.0)),
    )
    .unwrap();
    let eq = solve_equilibrium(&robot, &[2.0, 1.0, 0.0], None, &SolverOptions::default()).unwrap();
    let d: Vec<f64> = eq.eval.sensing_mm().iter().map(|d| d + 0.05).collect();
    let e = est
        .estimate(&d, &SlackChoice::Fixed(vec![2]), None)
        .unwrap();
    assert_eq!(e.tensions_sd_n.iter().flatten().count(), 2);
    assert_eq!(e.dof, 0);
    assert_eq!(e.p_value, None);
    assert_eq!(e.quality, Quality::Untested);
    assert_eq!(e.quality.label(), "converged");
    let reason = e.reason().unwrap();
    assert!(
        reason.starts_with("no fit test was possible: 0 degrees of freedom"),
        "{reason}"
    );
}

#[test]
fn json_text_and_batch_carry_the_uncertainty() {
    let (code, out, err) = run_cli(&[
        "estimate",
        "--profile",
        "two-6",
        "--displacements",
        "-3.237,5.602,-1.968,1.890,3.639,-5.131",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["status"], "converged", "{v}");
    let sd = v["tensions_sd_n"].as_array().unwrap();
    assert_eq!(sd.len(), 6);
    for (j, t) in v["tensions_n"].as_array().unwrap().iter().enumerate() {
        // Slack and pinned cables (exactly zero) have null sd; the others a positive one.
        if t.as_f64().unwrap() == 0.0 {
            assert!(sd[j].is_null(), "T{} sd {}", j + 1, sd[j]);
        } else {
            let s = sd[j].as_f64().unwrap();
            assert!(s > 0.005 && s < 0.2, "T{} sd {s}", j + 1);
        }
    }
    assert_eq!(v["dof"], 6 - sd.iter().filter(|s| !s.is_null()).count());
    let chi2 = v["chi2"].as_f64().unwrap();
    let p = v["p_value"].as_f64().unwrap();
    assert!(chi2 >= 0.0 && p > 1e-3 && p <= 1.0, "chi2 {chi2}, p {p}");
    assert_eq!(v["tip_sd_mm"].as_array().unwrap().len(), 3);
    assert_eq!(v["bend_sd_deg"].as_array().unwrap().len(), 8);
    assert!(v["condition"].as_f64().unwrap() >= 1.0);

    // The model's own reading of T1 = 5 N: weighed by the caliper's 0.02 mm alone, then by the
    // built-in profile's model error too (0.564 mm).
    let reading = "9.3234,-4.3898,-4.3898";
    let tensions = |args: &[&str]| {
        let (code, out, _) = run_cli(args);
        assert_eq!(code, 0);
        let line = out
            .lines()
            .find(|l| l.starts_with("tensions (N):"))
            .unwrap()
            .to_string();
        (line, out)
    };
    let (line, out) = tensions(&[
        "estimate",
        "--displacements",
        reading,
        "--model-error-mm",
        "0",
    ]);
    assert!(line.contains("5.000 +- 0.008"), "{line}");
    assert!(out.contains("fit test: chi2 0.00 for 2 dof"), "{out}");
    let (line, _) = tensions(&["estimate", "--displacements", reading]);
    assert!(line.contains("5.000 +- 0.236"), "{line}");

    // A batch over a file in the old log format (no sd, chi2 or p-value columns) loads and
    // gets them.
    let dir = TempDir::new("sdbatch");
    let dir = dir.path();
    let input = dir.join("old.csv");
    std::fs::write(
        &input,
        "timestamp,elapsed_s,source,profile,note,d1,d2,d3,T1,T2,T3,applied_T1,applied_T2,\
         applied_T3,slack,rms_mm,status,tip_x_mm,tip_y_mm,tip_z_mm,solve_us\n\
         2025-03-01T14:05:09.000Z,0.0,keyboard,single-3,,9.3234,-4.3898,-4.3898,5,0,0,5,0,0,2,0,\
         converged,115,0,197,100\n\
         2025-03-01T14:05:10.000Z,1.0,keyboard,single-3,,50,50,50,,,,,,,,,failed,,,,\n",
    )
    .unwrap();
    let output = dir.join("new.csv");
    let (code, _, err) = batch(&input, &output);
    assert_eq!(code, 0, "{err}");
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // The old log has no pinned or model_error_mm column: the new output has both.
    let t1_sd: f64 = rows[0][col("T1_sd")].parse().unwrap();
    assert!((t1_sd - 0.236).abs() < 0.001, "{t1_sd}");
    assert_eq!(&rows[0][col("model_error_mm")], "0.5640");
    // Cable 1 pulls alone: cables 2 and 3 are slack and pinned (which is which is a tie).
    let mut zero = [&rows[0][col("slack")], &rows[0][col("pinned")]];
    zero.sort();
    assert_eq!(zero, ["2", "3"]);
    assert_eq!(&rows[0][col("T2_sd")], "");
    assert_eq!(&rows[0][col("dof")], "2");
    assert!(rows[0][col("p_value")].parse::<f64>().unwrap() > 0.99);
    assert!(rows[0][col("tip_x_sd_mm")].parse::<f64>().unwrap() > 0.1);
    assert_eq!(&rows[1][col("status")], "poor fit");
    assert!(
        rows[1][col("reason")].starts_with("the readings do not fit: RMS residual "),
        "{:?}",
        &rows[1]
    );
    assert!(rows[1][col("chi2")].parse::<f64>().unwrap() > 1e3);
}

/// `src/estimate/uncertainty.rs`, unit by unit.
mod uncertainty {
    use cablescope::estimate::uncertainty::*;
    use cablescope::model::Robot;
    use cablescope::model::kinematics::Frames;
    use cablescope::model::{Profile, SolverOptions, solve_equilibrium};

    #[test]
    fn p_values_are_the_chi_square_tail() {
        // Quantiles of chi-square: 0.999 with 1 dof is 10.828, 0.5 with 2 dof is 2 ln 2.
        assert!((p_value(10.828, 1).unwrap() - 1e-3).abs() < 1e-6);
        assert!((p_value(2.0 * 2f64.ln(), 2).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(p_value(3.0, 0), None);
        assert_eq!(fit_test(10.0, 1), FitTest::Pass);
        let FitTest::Fail(reason) = fit_test(41.23, 2) else {
            panic!("chi2 41.2 on 2 dof must fail");
        };
        assert_eq!(
            reason,
            "chi2 = 41.2 for 2 degrees of freedom: the readings do not fit this robot; check \
             the profile, the zero and the cable order"
        );
        assert!(matches!(fit_test(1e6, 0), FitTest::NotPossible(r) if r.contains("no fit test")));
    }

    #[test]
    fn tip_jacobian_matches_central_differences() {
        let robot = Robot::from_profile(&Profile::builtin("two-6").unwrap());
        let eq = solve_equilibrium(
            &robot,
            &[2.0, 0.5, 0.0, 0.0, 1.0, 3.0],
            None,
            &SolverOptions::default(),
        )
        .unwrap();
        let jac = tip_jacobian(&robot, &eq);
        let h = 1e-6;
        for k in 0..robot.coordinate_count() {
            let mut plus = eq.q.as_slice().to_vec();
            let mut minus = plus.clone();
            plus[k] += h;
            minus[k] -= h;
            let fd = (Frames::new(&plus, robot.l0).tip() - Frames::new(&minus, robot.l0).tip())
                / (2.0 * h);
            for i in 0..3 {
                assert!(
                    (fd[i] - jac[(i, k)]).abs() < 1e-8,
                    "coordinate {k}, axis {i}: {} vs {}",
                    jac[(i, k)],
                    fd[i]
                );
            }
        }
    }
}
