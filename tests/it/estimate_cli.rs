//! `cablescope estimate` as a user runs it: one reading, bad input, and batches.

use crate::support::run_cli as run;
use crate::support::{TempDir, batch};

#[test]
fn json_estimate_of_the_paper_reading() {
    let (code, out, err) = run(&[
        "estimate",
        "--profile",
        "single-3",
        "--displacements",
        "9.17,-4.48,-4.34",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let t: Vec<f64> = v["tensions_n"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (t[0] - 5.0).abs() < 0.65 && t[1].abs() < 0.65 && t[2].abs() < 0.65,
        "{t:?}"
    );
    // T3 (0.046 N with the noise alone) does not earn its place at the profile's model error
    // of 0.564 mm: pinned, and T1 alone explains the reading.
    assert!((t[0] - 4.952).abs() < 0.001, "{t:?}");
    assert_eq!(v["status"], "converged");
    assert_eq!(v["pinned"], serde_json::json!([2]));
    assert_eq!(v["noise_mm"], serde_json::json!([0.02, 0.02, 0.02]));
    assert_eq!(
        v["model_error_mm"],
        serde_json::json!([0.564, 0.564, 0.564])
    );
    let sigma = v["sigma_mm"][0].as_f64().unwrap();
    assert!((sigma - 0.02f64.hypot(0.564)).abs() < 1e-12, "{sigma}");
    let sd = v["tensions_sd_n"][0].as_f64().unwrap();
    assert!((0.15..0.3).contains(&sd), "{sd}");
    assert!(v["tensions_sd_n"][2].is_null());
    let slack = v["slack"].as_array().unwrap();
    assert_eq!(slack.len(), 1);
    assert_ne!(slack[0].as_u64().unwrap(), 1, "cable 1 is driven");
    assert_eq!(v["residual_mm"].as_array().unwrap().len(), 3);
    assert!(v["rms_mm"].as_f64().unwrap() < 0.1);
    assert_eq!(v["converged"], true);
    assert!(v["iterations"].as_u64().unwrap() > 0);
    assert_eq!(v["tip_mm"].as_array().unwrap().len(), 3);
    assert_eq!(v["disks"].as_array().unwrap().len(), 8);
    assert!(v["disks"][7].get("plane_deg").is_some());
}

#[test]
fn fixed_slack_is_used() {
    let (code, out, _) = run(&[
        "estimate",
        "--displacements",
        "9.17,-4.48,-4.34",
        "--slack",
        "3",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["slack"][0], 3);
    assert_eq!(v["tensions_n"][2].as_f64().unwrap(), 0.0);
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: [&[&str]; 7] = [
        &["estimate", "--displacements", "9.17,-4.48"],
        &["estimate", "--displacements", "nan,0,0"],
        &["estimate", "--displacements", "9.17,,-4.34"],
        &["estimate", "--displacements", "1000,0,0"],
        &["estimate", "--displacements", "x,0,0"],
        &["estimate", "--displacements", "1,0,0", "--slack", "4"],
        &[
            "estimate",
            "--profile",
            "two-6",
            "--displacements",
            "1,0,0,0,0,0",
            "--slack",
            "1",
        ],
    ];
    for args in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("cablescope: "), "{err}");
    }
    let (_, _, err) = run(&["estimate", "--displacements", "1000,0,0"]);
    assert!(err.contains("d1") && err.contains("1000"), "{err}");
}

#[test]
fn unexplainable_readings_are_flagged_not_silently_fitted() {
    let (code, out, _) = run(&["estimate", "--displacements", "50,50,50", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["status"], "poor fit");
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.starts_with(
            "the readings do not fit: RMS residual 50.001 mm against noise 0.02 + model 0.564 mm"
        ) && reason.contains("declare the model error (n in the app, --model-error-mm)"),
        "{reason}"
    );
}

#[test]
fn batch_copies_columns_reports_bad_rows_and_summarises_errors() {
    let dir = TempDir::new("batch");
    let dir = dir.path();
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(
        &input,
        "time,note,d1,d2,d3,applied_T1,applied_T2,applied_T3\n\
         0.0,first,9.17,-4.48,-4.34,5,0,0\n\
         1.0,,4.32,6.94,-9.29,5,5,0\n\
         2.0,bad,1.2.3,0,0,,,\n\
         3.0,,-1.61,-5.81,7.63,2,0,5\n",
    )
    .unwrap();
    let (code, out, err) = batch(&input, &output);
    assert_eq!(code, 0, "{err}");
    // File line 4 (the header is line 1).
    assert!(err.contains("line 4") && err.contains("1.2.3"), "{err}");
    assert!(out.contains("tension error against applied_T*"), "{out}");
    assert!(
        out.contains("rows with a driven cable taken as slack: 0"),
        "{out}"
    );

    let mut rd = csv::Reader::from_path(&output).unwrap();
    let header = rd.headers().unwrap().clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    for name in [
        "time",
        "note",
        "applied_T3",
        "T1",
        "T2",
        "T3",
        "slack",
        "rms_mm",
        "status",
        "reason",
        "tip_x_mm",
        "bend_deg_8",
        "plane_deg_1",
        "twist_deg_8",
    ] {
        col(name);
    }
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    assert_eq!(&rows[0][col("note")], "first");
    let t1: f64 = rows[0][col("T1")].parse().unwrap();
    assert!((t1 - 4.952).abs() < 0.001, "{t1}");
    assert_eq!(&rows[0][col("status")], "converged");
    assert_eq!(&rows[0][col("pinned")], "2");
    assert_eq!(&rows[0][col("model_error_mm")], "0.5640");
    assert_eq!(&rows[2][col("status")], "refused");
    assert!(rows[2][col("reason")].contains("line 4"));
    assert_eq!(&rows[2][col("T1")], "");
    assert_eq!(&rows[3][col("slack")], "2");
}

#[test]
fn batch_reprocesses_its_own_output_without_duplicating_columns() {
    let dir = TempDir::new("rebatch");
    let dir = dir.path();
    let first = dir.join("a.csv");
    let second = dir.join("b.csv");
    let third = dir.join("c.csv");
    std::fs::write(&first, "d1,d2,d3\n9.17,-4.48,-4.34\n4.32,6.94,-9.29\n").unwrap();
    assert_eq!(batch(&first, &second).0, 0);
    assert_eq!(batch(&second, &third).0, 0);
    let b = std::fs::read_to_string(&second).unwrap();
    let c = std::fs::read_to_string(&third).unwrap();
    let hb = b.lines().next().unwrap();
    let hc = c.lines().next().unwrap();
    assert_eq!(hb, hc);
    assert_eq!(hc.split(',').filter(|h| *h == "T1").count(), 1);
    // Same tensions both times (solve_us may differ).
    let t = |s: &str| {
        let k = s
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|h| h == "T1")
            .unwrap();
        s.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(k)
            .unwrap()
            .to_string()
    };
    assert_eq!(t(&b), t(&c));
}

#[test]
fn batch_without_d_columns_is_refused() {
    let dir = TempDir::new("nod");
    let dir = dir.path();
    let input = dir.join("in.csv");
    std::fs::write(&input, "a,b\n1,2\n").unwrap();
    let (code, _, err) = batch(&input, &dir.join("o.csv"));
    assert_eq!(code, 2);
    assert!(err.contains("d1"), "{err}");
}
