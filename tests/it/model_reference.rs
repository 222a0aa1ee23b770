//! The static model against the independent reference solutions in
//! `tests/fixtures/reference_cases.json` (copied from shared/fixtures).

use crate::support::floats;
use cablescope::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use serde_json::Value;

fn cases() -> Vec<Value> {
    let text = include_str!("../fixtures/reference_cases.json");
    let root: Value = serde_json::from_str(text).unwrap();
    root["cases"].as_array().unwrap().clone()
}

#[test]
fn every_reference_case_agrees() {
    let cases = cases();
    assert_eq!(cases.len(), 12);
    for case in cases {
        let name = case["profile"].as_str().unwrap();
        let robot = Robot::from_profile(&Profile::builtin(name).unwrap());
        let tensions = floats(&case["tensions_n"]);
        let eq = solve_equilibrium(&robot, &tensions, None, &SolverOptions::default())
            .unwrap_or_else(|e| panic!("{name} {tensions:?}: {e}"));
        let label = format!("{name} T={tensions:?}");

        let sensing = floats(&case["sensing_mm"]);
        for (j, want) in sensing.iter().enumerate() {
            let got = eq.eval.sensing[j] * 1e3;
            assert!(
                (got - want).abs() < 1e-4,
                "{label}: sensing d{} {got} vs {want}",
                j + 1
            );
        }
        let actuation = floats(&case["actuation_mm"]);
        for (j, want) in actuation.iter().enumerate() {
            let got = eq.eval.actuation[j] * 1e3;
            assert!(
                (got - want).abs() < 1e-4,
                "{label}: actuation {} {got} vs {want}",
                j + 1
            );
        }
        let tip = floats(&case["tip_mm"]);
        let got_tip = eq.eval.frames.tip() * 1e3;
        for a in 0..3 {
            assert!(
                (got_tip[a] - tip[a]).abs() < 1e-3,
                "{label}: tip {got_tip:?} vs {tip:?}"
            );
        }
        let origins = case["disk_origins_mm"].as_array().unwrap();
        assert_eq!(origins.len(), robot.n);
        for (i, o) in origins.iter().enumerate() {
            let want = floats(o);
            let got = eq.eval.frames.p[i + 1] * 1e3;
            for a in 0..3 {
                assert!(
                    (got[a] - want[a]).abs() < 1e-3,
                    "{label}: disk {} {got:?} vs {want:?}",
                    i + 1
                );
            }
        }
        let q = case["q"].as_array().unwrap();
        for (i, qi) in q.iter().enumerate() {
            let want = floats(qi);
            for a in 0..3 {
                let got = eq.q[3 * i + a];
                assert!(
                    (got - want[a]).abs() < 1e-4 * (1.0 + want[a].abs()),
                    "{label}: q {i} {got} vs {want:?}"
                );
            }
        }
    }
}

#[test]
fn model_md_reference_value_single_3() {
    let robot = Robot::from_profile(&Profile::builtin("single-3").unwrap());
    let eq = solve_equilibrium(&robot, &[5.0, 0.0, 0.0], None, &SolverOptions::default()).unwrap();
    let d = eq.eval.sensing_mm();
    for (got, want) in d.iter().zip([9.3234, -4.3898, -4.3898]) {
        assert!((got - want).abs() < 5e-5, "{d:?}");
    }
}
