//! `cablescope simulate` as a user runs it.

use crate::support::TempDir;
use crate::support::run_cli as run;

#[test]
fn json_output_has_the_documented_fields_and_values() {
    let (code, out, _) = run(&[
        "simulate",
        "--profile",
        "single-3",
        "--tensions",
        "5,0,0",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let sensing: Vec<f64> = v["sensing_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (got, want) in sensing.iter().zip([9.3234, -4.3898, -4.3898]) {
        assert!((got - want).abs() < 1e-4, "{sensing:?}");
    }
    assert_eq!(v["actuation_mm"].as_array().unwrap().len(), 3);
    assert!((v["tip_mm"][0].as_f64().unwrap() - 115.019).abs() < 1e-3);
    let disks = v["disks"].as_array().unwrap();
    assert_eq!(disks.len(), 8);
    for key in ["bend_deg", "plane_deg", "twist_deg", "origin_mm"] {
        assert!(disks[0].get(key).is_some(), "{key}");
    }
    assert!((disks[0]["bend_deg"].as_f64().unwrap() - 7.0375).abs() < 1e-3);
    assert_eq!(v["q"].as_array().unwrap().len(), 8);
    assert_eq!(v["q"][0].as_array().unwrap().len(), 3);
    assert!(v["iterations"].as_u64().unwrap() >= 1);
    assert!(v["residual"].as_f64().unwrap() < 1e-11);
}

#[test]
fn text_output_and_profile_files() {
    let (code, out, _) = run(&[
        "simulate",
        "--profile",
        "profiles/two-6.toml",
        "--tensions",
        "0, 5, 0, 0, 0, 0",
    ]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("profile two-6"));
    assert!(out.contains("sensing displacement (mm):"));
    assert!(out.contains("tip (mm):"));
    assert_eq!(
        out.lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count(),
        8
    );
}

#[test]
fn bad_input_gives_one_line_and_status_2() {
    let cases: [&[&str]; 6] = [
        &["simulate", "--tensions", "5,0"],
        &["simulate", "--tensions", "-1,0,0"],
        &["simulate", "--tensions", "five,0,0"],
        &["simulate", "--tensions", "5,,0"],
        &["simulate", "--tensions", "inf,0,0"],
        &["simulate", "--profile", "no-such", "--tensions", "1,0,0"],
    ];
    for args in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("cablescope: "), "{err}");
    }
    let dir = TempDir::new("cli");
    let dir = dir.path();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n").unwrap();
    let (code, _, err) = run(&[
        "simulate",
        "--profile",
        bad.to_str().unwrap(),
        "--tensions",
        "1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.toml") && err.contains("disks"), "{err}");
}
