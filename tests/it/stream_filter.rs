//! Issue 24, item 5: the filter over time wired into the stream, the batch and the replay
//! (`--filter cv --filter-accel A`, `[filter]` in the profile): the log's `Tf1..`, `Tf1_sd..`
//! and `filter_restart` columns beside each row's own tensions, the profile copy that keeps the
//! setting, the same filtered values from the live pipeline and from a batch over its log, and
//! every wrong combination of the options refused in one line.

use crate::support::{Rng, TempDir, logs_in, noisy_sensing, read_csv, run_cli};
use cablescope::estimate::{Estimator, EstimatorOptions, FilterSettings};
use cablescope::model::profile::FilterKeys;
use cablescope::model::{Profile, Robot};
use cablescope::session::{BatchExtras, Columns, Pipeline, Sample, Units, run_batch};
use std::io::Cursor;
use time::OffsetDateTime;

fn cell(row: &std::collections::HashMap<String, String>, name: &str) -> Option<f64> {
    row.get(name).and_then(|c| c.parse().ok())
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn sd(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

#[test]
fn a_filtered_stream_logs_the_filter_beside_each_row_and_its_profile_copy_keeps_the_setting() {
    let dir = TempDir::new("filter-stream");
    let logs = dir.path().join("logs");
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        "500",
        "--samples",
        "400",
        "--filter",
        "cv",
        "--filter-accel",
        "10",
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let log = logs_in(&logs).pop().unwrap();
    let rows = read_csv(&log);
    assert_eq!(rows.len(), 400);
    let header: Vec<String> = csv::Reader::from_path(&log)
        .unwrap()
        .headers()
        .unwrap()
        .iter()
        .map(String::from)
        .collect();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(at("Tf1"), at("T3_sd") + 1);
    assert_eq!(at("filter_restart"), at("Tf3_sd") + 1);
    // Every estimated row has its filtered tensions, never below 0, with an sd.
    let estimated: Vec<_> = rows.iter().filter(|r| cell(r, "T1").is_some()).collect();
    assert!(estimated.len() >= 390, "{}", estimated.len());
    for r in &estimated {
        for j in 1..=3 {
            let tf = cell(r, &format!("Tf{j}")).unwrap();
            assert!(tf >= 0.0, "{r:?}");
        }
    }
    // The first row starts every cable's filter that has a reading.
    assert!(!estimated[0]["filter_restart"].is_empty());
    // The demo's tensions move slowly: the filtered T1 varies less from row to row than the
    // sample's own (its difference from one row to the next).
    let diffs = |name: &str| -> Vec<f64> {
        estimated
            .windows(2)
            .skip(50)
            .map(|w| cell(w[1], name).unwrap() - cell(w[0], name).unwrap())
            .collect()
    };
    let (own, filtered) = (sd(&diffs("T1")), sd(&diffs("Tf1")));
    assert!(filtered < 0.5 * own, "filtered {filtered} own {own}");
    // The profile copy beside the log holds the filter, so that a replay filters the same way.
    let copy = std::fs::read_to_string(log.with_extension("profile.toml")).unwrap();
    let profile = Profile::from_toml_str(&copy, "copy").unwrap();
    assert_eq!(
        profile.filter,
        Some(FilterKeys {
            accel_n_per_s2: 10.0
        })
    );

    // replay --headless filters again by the copy; --filter off leaves the columns out.
    let again = dir.path().join("again.csv");
    let (code, _, err) = run_cli(&[
        "replay",
        log.to_str().unwrap(),
        "--headless",
        "--output",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let replayed = read_csv(&again);
    assert_eq!(replayed.len(), 400);
    assert!(replayed.iter().filter(|r| cell(r, "Tf1").is_some()).count() >= 390);
    let off = dir.path().join("off.csv");
    let (code, _, err) = run_cli(&[
        "replay",
        log.to_str().unwrap(),
        "--headless",
        "--filter",
        "off",
        "--output",
        off.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let unfiltered = read_csv(&off);
    assert!(
        unfiltered
            .iter()
            .all(|r| !r.contains_key("Tf1") && !r.contains_key("filter_restart")),
        "the recorded filter columns are results of another run, never copied"
    );
    // The per-sample estimates do not depend on the filter.
    for (a, b) in replayed.iter().zip(&unfiltered) {
        assert_eq!(a["T1"], b["T1"]);
    }
}

#[test]
fn the_batch_over_a_pipelines_log_filters_to_the_same_tensions() {
    // A simulated 1 kHz stream with the device's time: the live pipeline's filtered tensions
    // and those of a batch over the rows it logged agree (the batch reads the 6-decimal cells).
    let mut profile = Profile::builtin("single-3").unwrap();
    profile.filter = Some(FilterKeys {
        accel_n_per_s2: 10.0,
    });
    let options = EstimatorOptions::with_readings(None, Some(0.0));
    let started = OffsetDateTime::UNIX_EPOCH;
    let mut pipeline = Pipeline::with_options(&profile, "sim", started, options.clone()).unwrap();
    let est = Estimator::new(Robot::from_profile(&profile), options).unwrap();
    let columns = Columns::for_profile(&profile);
    assert!(columns.filtered);
    let mut csv = columns.header().join(",") + "\n";
    let mut rng = Rng::raw(2412);
    let mut warm = None;
    let mut live = Vec::new();
    for k in 0..300u32 {
        // A 1 N step on cable 1 at sample 150.
        let t = [if k < 150 { 2.0 } else { 3.0 }, 1.0, 0.0];
        let d = noisy_sensing(&est, &t, &mut warm, 0.02, &mut rng);
        let sample = Sample {
            device_time: Some(f64::from(k) / 1000.0),
            values: d,
            received_each: Vec::new(),
        };
        let row = pipeline.row(started, &sample, None, None);
        live.push(row.filtered.clone().expect("a filtered row"));
        csv += &(row.record(&columns).unwrap().join(",") + "\n");
    }
    // The step restarts cable 1 within 3 samples, and only there after the start.
    let restarts: Vec<usize> = (1..300)
        .filter(|&k| live[k].restarted.contains(&0))
        .collect();
    assert_eq!(restarts.len(), 1, "{restarts:?}");
    assert!((150..=153).contains(&restarts[0]), "{restarts:?}");
    assert!(
        (live[160].tensions_n[0] - 3.0).abs() < 0.05,
        "{:?}",
        live[160]
    );

    let mut out = Vec::new();
    run_batch(
        &est,
        &Units::for_profile(&profile),
        &cablescope::estimate::SlackChoice::Auto,
        BatchExtras {
            filter: Some(FilterSettings {
                accel_n_per_s2: 10.0,
            }),
            feed: None,
        },
        Cursor::new(csv.into_bytes()),
        &mut out,
        |_, _| {},
    )
    .unwrap();
    let mut reader = csv::Reader::from_reader(out.as_slice());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let tf1 = header.iter().position(|h| h == "Tf1").unwrap();
    let restart = header.iter().position(|h| h == "filter_restart").unwrap();
    for (k, record) in reader.records().enumerate() {
        let record = record.unwrap();
        let batch: f64 = record[tf1].parse().unwrap();
        assert!(
            (batch - live[k].tensions_n[0]).abs() < 1e-4,
            "row {k}: batch {batch} live {}",
            live[k].tensions_n[0]
        );
        assert_eq!(
            record[restart].is_empty(),
            live[k].restarted.is_empty(),
            "row {k}"
        );
    }
}

#[test]
fn a_file_without_times_and_every_wrong_combination_of_the_options_are_refused() {
    let dir = TempDir::new("filter-refusals");
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "d1,d2,d3\n9.17,-4.48,-4.34\n9.17,-4.48,-4.34\n").unwrap();
    let output = dir.path().join("out.csv");
    let (i, o) = (input.to_str().unwrap(), output.to_str().unwrap());
    let refused = |args: &[&str], says: &str| {
        let (code, out, err) = run_cli(args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    };
    let batch = |extra: &[&str]| {
        let mut v = vec![
            "--profile",
            "single-3",
            "estimate",
            "--input",
            i,
            "--output",
            o,
        ];
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    refused(
        &strs(&batch(&["--filter", "cv", "--filter-accel", "10"])),
        "the filter needs each row's time: the file has no device_t_s or elapsed_s column",
    );
    refused(
        &strs(&batch(&["--filter", "cv"])),
        "--filter cv needs its setting: --filter-accel A",
    );
    refused(
        &strs(&batch(&["--filter-accel", "10"])),
        "--filter-accel sets a filter that is off: add --filter cv",
    );
    refused(
        &strs(&batch(&["--filter", "off", "--filter-accel", "10"])),
        "--filter off turns off",
    );
    for bad in ["0", "-1", "nan", "1e7"] {
        refused(
            &strs(&batch(&["--filter", "cv", "--filter-accel", bad])),
            "--filter-accel",
        );
    }
    refused(&strs(&batch(&["--filter", "kalman"])), "kalman");
    refused(
        &[
            "--profile",
            "single-3",
            "estimate",
            "--displacements",
            "9.17,-4.48,-4.34",
            "--filter",
            "cv",
            "--filter-accel",
            "10",
        ],
        "one reading has nothing to filter",
    );
    assert!(!output.exists(), "nothing written by a refusal");

    // With an elapsed_s column the same file is filtered; without --filter it is not.
    std::fs::write(
        &input,
        "elapsed_s,d1,d2,d3\n0.000,9.17,-4.48,-4.34\n0.001,9.17,-4.48,-4.34\n",
    )
    .unwrap();
    let (code, _, err) = run_cli(&strs(&batch(&["--filter", "cv", "--filter-accel", "10"])));
    assert_eq!(code, 0, "{err}");
    let rows = read_csv(&output);
    assert_eq!(rows.len(), 2);
    assert!(cell(&rows[1], "Tf1").is_some());
    // The first row starts the filter of every cable the estimate left free.
    let free: Vec<String> = (1..=3)
        .filter(|j| cell(&rows[0], &format!("T{j}_sd")).is_some())
        .map(|j| j.to_string())
        .collect();
    assert!(!free.is_empty());
    assert_eq!(rows[0]["filter_restart"], free.join(";"));
    assert_eq!(rows[1]["filter_restart"], "");
}
