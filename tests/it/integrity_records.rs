//! Issue 9: the log says everything needed to re-process it, in one column order for the
//! session log, export, batch and replay; messages name file lines; CSV parsing recovers.

use crate::support::{TempDir, batch, demo_log, read_csv, run_cli, s};
use cablescope::cli::report::EstimateReport;
use cablescope::estimate::{Estimator, EstimatorOptions, Quality, SlackChoice};
use cablescope::model::{Profile, Robot};
use cablescope::session::{ExportFilter, export_log_file, profile_beside};
use std::path::Path;

/// The one column order of COORD.md / the README (numbered groups by their prefix).
const ORDER: [&str; 34] = [
    "timestamp",
    "elapsed_s",
    "device_t_s",
    "source",
    "profile",
    "note",
    "d",
    "T",
    "T_sd",
    "applied_T",
    "slack",
    "slack_mode",
    "pinned",
    "rms_mm",
    "chi2",
    "dof",
    "p_value",
    "model_error_mm",
    "status",
    "reason",
    "tip_x_mm",
    "tip_y_mm",
    "tip_z_mm",
    "tip_x_sd_mm",
    "tip_y_sd_mm",
    "tip_z_sd_mm",
    "bend_deg_",
    "plane_deg_",
    "twist_deg_",
    "solve_us",
    "",
    "",
    "",
    "",
];

/// The place of a column in [`ORDER`].
fn rank(name: &str) -> usize {
    let group = if let Some(rest) = name.strip_suffix("_sd").filter(|r| r.starts_with('T')) {
        let _ = rest;
        "T_sd"
    } else if name.starts_with("applied_T") {
        "applied_T"
    } else if name.len() > 1
        && (name.starts_with('d') || name.starts_with('T'))
        && name[1..].bytes().all(|b| b.is_ascii_digit())
    {
        &name[..1]
    } else if let Some(p) = ["bend_deg_", "plane_deg_", "twist_deg_"]
        .into_iter()
        .find(|p| name.starts_with(p))
    {
        p
    } else {
        name
    };
    ORDER
        .iter()
        .position(|o| *o == group)
        .unwrap_or_else(|| panic!("column {name} is not in the one order"))
}

fn header(path: &Path) -> Vec<String> {
    let mut r = csv::Reader::from_path(path).unwrap();
    r.headers().unwrap().iter().map(String::from).collect()
}

fn assert_order(h: &[String]) {
    for pair in h.windows(2) {
        assert!(
            rank(&pair[0]) <= rank(&pair[1]),
            "{} before {}: {h:?}",
            pair[0],
            pair[1]
        );
    }
    for name in [
        "device_t_s",
        "slack_mode",
        "reason",
        "d1",
        "T1",
        "applied_T1",
        "status",
    ] {
        assert!(h.iter().any(|c| c == name), "{name}: {h:?}");
    }
}

#[test]
fn session_log_export_batch_and_replay_share_one_column_order() {
    let dir = TempDir::new("int-order");
    let logs = dir.path().join("logs");
    let log = demo_log(&logs, "two-6", 20);
    let h = header(&log);
    assert_order(&h);
    let rows = read_csv(&log);
    assert_eq!(rows.len(), 20);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["slack_mode"], "auto", "row {k}");
        let t: f64 = row["device_t_s"].parse().unwrap();
        assert!((t - k as f64 / 200.0).abs() < 1e-6, "row {k}: device t {t}");
        if row["status"] == "converged" {
            assert_eq!(row["reason"], "", "row {k}");
        } else {
            assert!(!row["reason"].is_empty(), "row {k}: {row:?}");
            assert!(
                !row["status"].contains(':'),
                "the reason has its own column: {row:?}"
            );
        }
    }

    let batch = dir.path().join("batch.csv");
    let (code, _, err) = run_cli(&["estimate", "--input", s(&log), "--output", s(&batch)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(header(&batch), h, "batch output");
    let replay = dir.path().join("replay.csv");
    let (code, _, err) = run_cli(&["replay", s(&log), "--headless", "--output", s(&replay)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(header(&replay), h, "replay output");
    let export = dir.path().join("export.csv");
    assert_eq!(
        export_log_file(&log, &export, ExportFilter::All).unwrap(),
        20
    );
    assert_eq!(header(&export), h, "export");
    assert_eq!(
        std::fs::read(profile_beside(&export)).unwrap(),
        std::fs::read(profile_beside(&log)).unwrap(),
        "the export has its profile copy"
    );
    // What the input said is kept: times, source, device times.
    let (a, b) = (read_csv(&log), read_csv(&batch));
    for (x, y) in a.iter().zip(&b) {
        for c in [
            "timestamp",
            "elapsed_s",
            "device_t_s",
            "source",
            "applied_T4",
        ] {
            assert_eq!(x[c], y[c], "{c}");
        }
    }
}

#[test]
fn a_fixed_slack_choice_is_logged_as_fixed() {
    let dir = TempDir::new("int-fixed");
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "d1,d2,d3\n9.17,-4.48,-4.34\n").unwrap();
    let out = dir.path().join("out.csv");
    let (code, _, err) = run_cli(&[
        "estimate",
        "--profile",
        "single-3",
        "--slack",
        "2",
        "--input",
        s(&input),
        "--output",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = read_csv(&out);
    assert_eq!(rows[0]["slack_mode"], "fixed");
    assert_eq!(rows[0]["slack"], "2");
    assert_eq!(rows[0]["profile"], "single-3");
}

#[test]
fn messages_name_file_lines_and_parsing_recovers_after_a_broken_quote() {
    let dir = TempDir::new("int-lines");
    let input = dir.path().join("in.csv");
    // Line 3 has a stray quote; line 5 a non-UTF-8 byte in its note; line 6 a bad number.
    let mut bytes = b"note,d1,d2,d3\n\
a,9.17,-4.48,-4.34\n\
\"b,4.32,6.94,-9.29\n\
c,0.5,0.2,-0.6\n"
        .to_vec();
    bytes.extend_from_slice(b"caf\xe9,9.17,-4.48,-4.34\n");
    bytes.extend_from_slice(b"e,1.2.3,0,0\n");
    bytes.extend_from_slice(b"f,4.32,6.94,-9.29\n");
    std::fs::write(&input, &bytes).unwrap();
    let out = dir.path().join("out.csv");
    let (code, _, err) = batch(&input, &out);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("line 3") && err.contains("quote"), "{err}");
    assert!(err.contains("line 5") && err.contains("UTF-8"), "{err}");
    assert!(err.contains("line 6") && err.contains("1.2.3"), "{err}");
    assert!(!err.contains("line 4") && !err.contains("line 7"), "{err}");
    assert!(!err.contains("d1 is empty"), "{err}");
    let rows = read_csv(&out);
    assert_eq!(rows.len(), 6, "one output row per input line");
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    // A fit (the reference readings are a poor fit under the fit test at 0.02 mm noise).
    let fit = |s: &str| s == "converged" || s == "poor fit";
    assert!(fit(status[0]), "{status:?}");
    assert_eq!(status[1], "refused");
    assert!(rows[1]["reason"].contains("line 3"), "{:?}", rows[1]);
    assert!(fit(status[2]), "recovered after the quote: {status:?}");
    assert!(
        fit(status[3]),
        "the reading of a non-UTF-8 note is used: {status:?}"
    );
    assert_eq!(status[4], "refused");
    assert!(rows[4]["reason"].contains("line 6"), "{:?}", rows[4]);
    assert!(fit(status[5]), "{status:?}");
}

#[test]
fn a_failed_fit_prints_no_nan() {
    let robot = Robot::from_profile(&Profile::default_builtin());
    let estimator = Estimator::new(robot.clone(), EstimatorOptions::default()).unwrap();
    let mut e = estimator
        .estimate(&[9.17, -4.48, -4.34], &SlackChoice::Auto, None)
        .unwrap();
    // What a failed estimate holds (estimate/mod.rs): NaN numbers, no shape.
    e.quality = Quality::Failed("no slack choice gave a fit".into());
    e.tensions_n = vec![f64::NAN; 3];
    e.model_mm = vec![f64::NAN; 3];
    e.residual_mm = vec![f64::NAN; 3];
    e.rms_mm = f64::NAN;
    e.tip_mm = [f64::NAN; 3];
    e.slack.clear();
    e.disks.clear();
    e.equilibrium = None;
    let text = EstimateReport::new(&estimator, &e).to_text();
    assert!(!text.contains("NaN"), "{text}");
    assert!(text.contains("failed"), "{text}");
    assert!(text.contains("tensions (N):      -  -  -"), "{text}");
}

#[test]
fn refused_readings_are_counted_apart_from_those_not_estimated_in_time() {
    use cablescope::session::{Pipeline, Sample};
    let profile = Profile::default_builtin();
    let start = time::OffsetDateTime::from_unix_timestamp(1_740_837_909).unwrap();
    let mut pipeline = Pipeline::new(&profile, "demo", start).unwrap();
    let at = |ms: i64| start + time::Duration::milliseconds(ms);
    let good = Sample {
        device_time: Some(0.25),
        values: vec![9.17, -4.48, -4.34],
        received_each: Vec::new(),
    };
    // 500 mm: no robot of this geometry can make it (|d| <= 240 mm).
    let impossible = Sample {
        device_time: None,
        values: vec![500.0, 0.0, 0.0],
        received_each: Vec::new(),
    };
    let a = pipeline.row(at(10), &good, None, None);
    let b = pipeline.row(at(20), &impossible, None, None);
    let c = pipeline.row(
        at(30),
        &good,
        None,
        Some("the estimator was behind the stream"),
    );
    assert!(
        a.status == "converged" || a.status == "poor fit",
        "{}",
        a.status
    );
    assert_eq!(a.meta.device_t_s, Some(0.25));
    assert_eq!(b.status, "refused");
    assert!(b.reason.contains("500"), "{}", b.reason);
    assert_eq!(b.meta.device_t_s, None);
    assert_eq!(c.status, "not estimated");
    assert_eq!(c.reason, "the estimator was behind the stream");
    let counts = &pipeline.counts;
    assert_eq!(
        (counts.rows, counts.refused, counts.not_estimated),
        (3, 1, 1)
    );
    let cells = b
        .record(&cablescope::session::Columns::for_profile(&profile))
        .unwrap();
    let header = cablescope::session::Columns::for_profile(&profile).header();
    let cell = |n: &str| cells[header.iter().position(|h| h == n).unwrap()].clone();
    assert_eq!(cell("status"), "refused");
    assert_eq!(cell("device_t_s"), "");
    assert_eq!(cell("slack_mode"), "auto");
}
