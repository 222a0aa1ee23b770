//! The estimator against the reference cases (round trip) and the paper's measured tables.

use crate::support::estimator;
use crate::support::floats;
use cablescope::estimate::{Estimator, EstimatorOptions, Quality, SlackChoice};
use serde_json::Value;

/// The model's own readings, weighed by the noise alone and with every cable that pulls at
/// all counted as pulling (no rule of parsimony): the fit must find the tensions exactly.
fn exact(name: &str) -> Estimator {
    estimator(
        name,
        EstimatorOptions {
            pull_threshold_chi2: Some(0.0),
            ..EstimatorOptions::with_readings(None, Some(0.0))
        },
    )
}

#[test]
fn round_trip_of_every_reference_case_with_a_slack_cable_per_segment() {
    let root: Value =
        serde_json::from_str(include_str!("../fixtures/reference_cases.json")).unwrap();
    let mut tried = 0;
    for case in root["cases"].as_array().unwrap() {
        let name = case["profile"].as_str().unwrap();
        let est = exact(name);
        let applied = floats(&case["tensions_n"]);
        let has_zero_per_segment = est
            .robot()
            .segments
            .iter()
            .all(|seg| seg.iter().any(|&j| applied[j] == 0.0));
        if !has_zero_per_segment {
            continue;
        }
        tried += 1;
        let sensing = floats(&case["sensing_mm"]);
        let e = est.estimate(&sensing, &SlackChoice::Auto, None).unwrap();
        assert_eq!(e.quality, Quality::Good, "{name} {applied:?}");
        for (j, (&got, &want)) in e.tensions_n.iter().zip(&applied).enumerate() {
            assert!(
                (got - want).abs() < 1e-5,
                "{name} {applied:?}: T{} = {got}",
                j + 1
            );
        }
        for &s in &e.slack {
            assert!(
                applied[s] < 1e-9 || applied.iter().all(|t| *t == 0.0),
                "{name} {applied:?}: driven cable {} taken as slack",
                s + 1
            );
        }
        println!(
            "{name} {applied:?}: {:?} slack {:?} rms {:.2e} mm in {:?}",
            e.tensions_n,
            e.slack_numbers(),
            e.rms_mm,
            e.elapsed
        );
    }
    assert!(tried >= 9, "{tried}");
}

#[test]
fn paper_tables_never_pick_a_driven_cable_and_stay_within_0_65_n() {
    let root: Value = serde_json::from_str(include_str!("../fixtures/paper_tables.json")).unwrap();
    for table in ["table2", "table3"] {
        for row in root[table].as_array().unwrap() {
            let name = row["profile"].as_str().unwrap();
            let est = estimator(name, EstimatorOptions::default());
            let applied = floats(&row["applied_n"]);
            let measured = floats(&row["measured_mm"]);
            let e = est.estimate(&measured, &SlackChoice::Auto, None).unwrap();
            println!(
                "{name} applied {applied:?} measured {measured:?} -> {:?} slack {:?} rms {:.3} {:?}",
                e.tensions_n,
                e.slack_numbers(),
                e.rms_mm,
                e.elapsed
            );
            for &s in &e.slack {
                assert!(
                    applied[s] == 0.0,
                    "{name} {applied:?}: driven cable {} taken as slack",
                    s + 1
                );
            }
            for (j, (&got, &want)) in e.tensions_n.iter().zip(&applied).enumerate() {
                assert!(
                    (got - want).abs() <= 0.65,
                    "{name} {applied:?}: T{} = {got:.3}",
                    j + 1
                );
            }
        }
    }
}
