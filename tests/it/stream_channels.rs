//! Issue 24, item 2: every channel of a profile (sensing cables, motor encoders, load cells, a
//! tip tracker) on its way from a device's line to the log and back: the protocol's keys and
//! plain order, what a bad line is told, the units and the tare of each kind, the log's
//! columns read again by a batch and a replay, and the demo and fake device sending them.
//! Readings are simulated by the model with this file's seeds.

use cablescope::model::{ChannelKind, Profile, Robot, SolverOptions, solve_equilibrium};
use cablescope::session::{
    Columns, Pipeline, Sample, SessionLog, TareKind, Units, read_recording, run_batch,
};
use cablescope::stream::demo::{DemoGenerator, Noise};
use cablescope::stream::fake_device::format_line_of;
use cablescope::stream::protocol::{LineError, LineLayout, Parsed, parse_line_of};
use std::io::Cursor;
use time::OffsetDateTime;

const SENSORS: &str = include_str!("../../profiles/single-3-sensors.toml");

fn sensors() -> Profile {
    Profile::from_toml_str(SENSORS, "single-3-sensors.toml").unwrap()
}

fn t0() -> OffsetDateTime {
    OffsetDateTime::from_unix_timestamp(1_800_000_000).unwrap()
}

/// Every reading the model gives the robot of `profile` at tensions `t`, with noise of each
/// channel's sd from `noise`.
fn readings(profile: &Profile, t: &[f64], noise: &mut Noise) -> Vec<f64> {
    let robot = Robot::from_profile(profile);
    let eq = solve_equilibrium(&robot, t, None, &SolverOptions::default()).unwrap();
    eq.eval
        .readings
        .iter()
        .zip(robot.reading_noise())
        .map(|(r, sd)| r + sd * noise.gaussian())
        .collect()
}

fn sample(values: Vec<f64>) -> Sample {
    Sample {
        device_time: None,
        values,
        received_each: Vec::new(),
    }
}

#[test]
fn the_channels_come_in_one_order_with_their_names() {
    let p = sensors();
    let kinds = p.channels();
    assert_eq!(kinds, Robot::from_profile(&p).channels());
    let names: Vec<String> = kinds.iter().map(|k| k.name()).collect();
    assert_eq!(
        names,
        ["d1", "d2", "d3", "a1", "a2", "a3", "f1", "px", "py", "pz"]
    );
    let columns: Vec<String> = Columns::for_profile(&p).reading_names();
    assert_eq!(
        columns[7..],
        ["tracker_x_mm", "tracker_y_mm", "tracker_z_mm"],
        "a measured tip is never named like the estimated tip_x_mm"
    );
    let header = Columns::for_profile(&p).header();
    for name in &columns {
        assert_eq!(header.iter().filter(|h| *h == name).count(), 1, "{name}");
    }
    assert!(header.contains(&"tip_x_mm".to_string()));
    assert_eq!(
        LineLayout::for_profile(&p).names(),
        "d1..d3, a1, a2, a3, f1, px, py, pz"
    );
}

#[test]
fn a_line_gives_every_channel_by_key_or_in_order() {
    let layout = LineLayout::for_profile(&sensors());
    let values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 2.5, 10.0, 20.0, 30.0];
    let plain = "1,2,3,4,5,6,2.5,10,20,30";
    let keyed = "pz=30 f1=2.5 t=0.5 a3=6 d1=1 px=10 A2=5 d2=2 py=20 d3=3 a1=4";
    for (line, time) in [(plain, None), (keyed, Some(0.5))] {
        match parse_line_of(line.as_bytes(), &layout).unwrap() {
            Parsed::Sample(s) => {
                assert_eq!(s.values, values, "{line}");
                assert_eq!(s.device_time, time);
            }
            Parsed::Ignored => panic!("{line} ignored"),
        }
    }
    // A header line of the channels' names is not a sample.
    assert_eq!(
        parse_line_of(b"d1 d2 d3 a1 a2 a3 f1 px py pz", &layout).unwrap(),
        Parsed::Ignored
    );
}

#[test]
fn a_bad_line_is_told_which_channel() {
    let layout = LineLayout::for_profile(&sensors());
    let err = |line: &str| parse_line_of(line.as_bytes(), &layout).unwrap_err();
    // A tracker line without all three axes.
    let e = err("d1=1 d2=2 d3=3 a1=4 a2=5 a3=6 f1=2 px=10");
    assert_eq!(
        e,
        LineError::Missing("py, pz".into(), "d1..d3, a1, a2, a3, f1, px, py, pz".into())
    );
    assert!(e.to_string().starts_with("no py, pz: "), "{e}");
    // A missing or an extra channel in plain order.
    for line in ["1,2,3,4,5,6,2,10,20", "1,2,3,4,5,6,2,10,20,30,40"] {
        let e = err(line);
        assert!(
            e.to_string()
                .starts_with("expected 10 values (d1..d3, a1, a2, a3, f1, px, py, pz), got"),
            "{e}"
        );
    }
    // A non-finite load cell, by key and in order (field 7).
    let e = err("d1=1 d2=2 d3=3 a1=4 a2=5 a3=6 f1=inf px=1 py=2 pz=3");
    assert!(matches!(e, LineError::NotFinite { field: 7, .. }), "{e:?}");
    let e = err("1,2,3,4,5,6,nan,1,2,3");
    assert!(matches!(e, LineError::NotFinite { field: 7, .. }), "{e:?}");
    // A load cell on a cable that has none, an encoder key of a cable that does not exist.
    for key in ["f2", "a4"] {
        let e = err(&format!(
            "d1=1 d2=2 d3=3 a1=4 a2=5 a3=6 f1=1 px=1 py=2 pz=3 {key}=1"
        ));
        assert_eq!(
            e,
            LineError::UnknownKey(key.into(), layout.names().into()),
            "{key}"
        );
    }
}

#[test]
fn a_load_cell_on_a_sensing_cable_is_refused_by_the_profile() {
    // A sensing cable has no motor: a load cell there is a key the table does not have.
    let text = SENSORS.replacen(
        "[[sensing]]\nradius_mm = 8.5\n",
        "[[sensing]]\nradius_mm = 8.5\nload_cell_noise_n = 0.05\n",
        1,
    );
    let e = Profile::from_toml_str(&text, "bad.toml").unwrap_err();
    assert!(e.to_string().contains("load_cell_noise_n"), "{e}");
}

#[test]
fn each_channel_is_corrected_with_its_own_units() {
    let text = SENSORS
        .replacen(
            "encoder_noise_mm = 0.01\n",
            "encoder_noise_mm = 0.01\nencoder_counts_per_mm = -400.0\nencoder_gain = 1.25\nencoder_offset_mm = 0.5\n",
            1,
        )
        .replacen(
            "load_cell_noise_n = 0.05\n",
            "load_cell_noise_n = 0.05\nload_cell_gain = 2.0\nload_cell_offset_n = 0.1\n",
            1,
        );
    let p = Profile::from_toml_str(&text, "units.toml").unwrap();
    let units = Units::for_profile(&p);
    assert_eq!(units.kinds(), p.channels());
    let raw = [1.0, 2.0, 3.0, -1000.0, 5.0, 6.0, 4.1, 7.0, 8.0, 9.0];
    let d = units.displacements(&raw);
    // a1: -1000 counts at -400 counts/mm is 2.5 mm, corrected (2.5 - 0.5) / 1.25 = 1.6;
    // f1: (4.1 - 0.1) / 2 = 2 N; the tracker as read.
    let want = [1.0, 2.0, 3.0, 1.6, 5.0, 6.0, 2.0, 7.0, 8.0, 9.0];
    let back = units.from_mm(&d);
    for j in 0..10 {
        assert!((d[j] - want[j]).abs() < 1e-12, "{d:?}");
        assert!((back[j] - raw[j]).abs() < 1e-12, "{back:?}");
    }
    assert!(units.in_counts(3) && !units.in_counts(0) && !units.in_counts(6));
}

#[test]
fn a_sample_of_every_channel_is_estimated_over_all_of_them() {
    let p = sensors();
    let truth = [2.0, 0.8, 0.0];
    let mut noise = Noise::new(2401);
    let mut pipeline = Pipeline::new(&p, "test", t0()).unwrap();
    let row = pipeline.row(t0(), &sample(readings(&p, &truth, &mut noise)), None, None);
    assert_eq!(row.status, "converged", "{}", row.reason);
    let v = row.values.unwrap();
    // 10 readings, 2 free tensions.
    assert_eq!(v.dof, 8);
    for (t, want) in v.tensions_n.iter().zip(truth) {
        assert!((t - want).abs() < 0.05, "{:?} vs {truth:?}", v.tensions_n);
    }
    // The encoders see the tensions far better than the sensing cables alone.
    let sd = v.tensions_sd_n[0].unwrap();
    assert!(sd < 0.01, "sd {sd}");
    assert_eq!(row.meta.measured_mm.len(), 10);
}

#[test]
fn a_tare_zeroes_the_cables_and_the_unloaded_load_cell_never_the_tracker() {
    let p = sensors();
    let mut noise = Noise::new(77);
    let mut at_rest = readings(&p, &[0.0, 0.0, 0.0], &mut noise);
    // The bench's zeros are off by 1 mm on every displacement and 0.3 N on the load cell.
    for (j, k) in p.channels().iter().enumerate() {
        match k {
            ChannelKind::Sensing(_) | ChannelKind::Encoder(_) => at_rest[j] += 1.0,
            ChannelKind::LoadCell(_) => at_rest[j] += 0.3,
            ChannelKind::Tracker(_) => {}
        }
    }
    let mut pipeline = Pipeline::new(&p, "test", t0()).unwrap();
    pipeline.request_tare(TareKind::Unloaded);
    let row = pipeline.row(t0(), &sample(at_rest.clone()), None, None);
    let note = &row.meta.note;
    assert!(note.starts_with("tare unloaded: d1 "), "{note}");
    assert!(note.contains(", a3 ") && note.contains(", f1 "), "{note}");
    assert!(!note.contains("px") && !note.contains("tracker"), "{note}");
    let tare = pipeline.tare().unwrap().clone();
    let rest = {
        let robot = Robot::from_profile(&p);
        let eq = solve_equilibrium(&robot, &[0.0; 3], None, &SolverOptions::default()).unwrap();
        eq.eval.readings.as_slice().to_vec()
    };
    let tared = tare.apply(&at_rest);
    for j in 0..7 {
        assert!((tared[j] - rest[j]).abs() < 1e-12, "channel {j}");
    }
    assert_eq!(
        tared[7..],
        at_rest[7..],
        "the tracker reads the tip where it is"
    );
    // Held straight, the load cell is not tared either (the tension is not known).
    let mut straight = Pipeline::new(&p, "test", t0()).unwrap();
    straight.request_tare(TareKind::Straight);
    straight.row(t0(), &sample(at_rest.clone()), None, None);
    let tare = straight.tare().unwrap();
    let tared = tare.apply(&at_rest);
    assert!(tared[..6].iter().all(|d| d.abs() < 1e-12));
    assert_eq!(tared[6..], at_rest[6..]);
}

#[test]
fn the_log_of_every_channel_is_read_again_by_a_batch_and_a_replay() {
    let p = sensors();
    let dir = tempfile::tempdir().unwrap();
    let mut noise = Noise::new(9001);
    let mut pipeline = Pipeline::new(&p, "test", t0()).unwrap();
    let mut log = SessionLog::create(dir.path(), t0(), &p).unwrap();
    let mut logged = Vec::new();
    for k in 0..12 {
        let phase = k as f64 * 0.5;
        let truth = [
            2.0 * phase.cos().max(0.0),
            2.0 * (phase - 2.1).cos().max(0.0),
            2.0 * (phase - 4.2).cos().max(0.0),
        ];
        let row = pipeline.row(t0(), &sample(readings(&p, &truth, &mut noise)), None, None);
        log.append(&row).unwrap();
        logged.push(row);
    }
    let path = log.path().to_path_buf();
    drop(log);

    // The batch finds every reading by its column and estimates the same tensions.
    let estimator = pipeline.estimator().clone();
    let mut out = Vec::new();
    let input = std::fs::read(&path).unwrap();
    let summary = run_batch(
        &estimator,
        &Units::for_profile(&p),
        &cablescope::estimate::SlackChoice::Auto,
        Default::default(),
        Cursor::new(input),
        &mut out,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(summary.rows, 12);
    assert!(summary.bad_rows.is_empty(), "{:?}", summary.bad_rows);
    let text = String::from_utf8(out).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let header = rdr.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    for (rec, row) in rdr.records().zip(&logged) {
        let rec = rec.unwrap();
        let v = row.values.as_ref().unwrap();
        let t1: f64 = rec[col("T1")].parse().unwrap();
        assert!(
            (t1 - v.tensions_n[0]).abs() < 1e-5,
            "{t1} vs {:?}",
            v.tensions_n
        );
        let f1: f64 = rec[col("f1")].parse().unwrap();
        assert!((f1 - row.meta.measured_mm[6]).abs() < 1e-5);
    }

    // The replay keeps every reading of each row.
    let mut rec = read_recording(&path, &Columns::for_profile(&p)).unwrap();
    assert_eq!(rec.len(), 12);
    let first = rec.row(0).unwrap().unwrap();
    assert_eq!(first.readings_mm.len(), 10);
    for (a, b) in first.readings_mm.iter().zip(&logged[0].meta.measured_mm) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }

    // A log written without the tracker cannot be read as if it had one.
    let old = Profile::builtin("single-3").unwrap();
    let mut old_log = SessionLog::create(dir.path(), t0(), &old).unwrap();
    let mut old_pipe = Pipeline::new(&old, "test", t0()).unwrap();
    let row = old_pipe.row(t0(), &sample(vec![1.0, -0.5, -0.5]), None, None);
    old_log.append(&row).unwrap();
    let old_path = old_log.path().to_path_buf();
    drop(old_log);
    let e = match read_recording(&old_path, &Columns::for_profile(&p)) {
        Ok(_) => panic!("a sensing-only log read with a tracker"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("no column a1"), "{e}");
    // ... and reads as it always did with its own profile.
    let mut again = read_recording(&old_path, &Columns::for_profile(&old)).unwrap();
    assert_eq!(
        again.row(0).unwrap().unwrap().readings_mm,
        [1.0, -0.5, -0.5]
    );
}

#[test]
fn the_demo_and_the_fake_device_send_every_channel() {
    let p = sensors();
    let robot = Robot::from_profile(&p);
    let mut demo = DemoGenerator::new(robot.clone(), 5);
    let layout = LineLayout::for_profile(&p);
    let units = Units::for_profile(&p);
    let counts: Vec<bool> = (0..units.channels()).map(|j| units.in_counts(j)).collect();
    let mut pipeline = Pipeline::new(&p, "demo", t0()).unwrap();
    for k in 0..20 {
        let r = demo.reading(k as f64 * 3.0);
        assert_eq!(r.measured_mm.len(), 10);
        let line = format_line_of(r.t, &r.measured_mm, units.kinds(), &counts);
        assert!(line.contains(" a2=") && line.contains(" f1=") && line.contains(" pz="));
        let Parsed::Sample(s) = parse_line_of(line.trim_end().as_bytes(), &layout).unwrap() else {
            panic!("{line}")
        };
        for (a, b) in s.values.iter().zip(&r.measured_mm) {
            assert!((a - b).abs() < 1e-6);
        }
        let row = pipeline.row(t0(), &s, Some(&r.tensions_n), None);
        let v = row.values.unwrap();
        for (t, want) in v.tensions_n.iter().zip(&r.tensions_n) {
            assert!(
                (t - want).abs() < 0.1,
                "{:?} vs {:?}",
                v.tensions_n,
                r.tensions_n
            );
        }
    }
}

#[test]
fn a_gauge_per_channel_log_keeps_each_readings_reception_time_and_old_logs_still_load() {
    use crate::support::{TempDir, demo_log, read_csv, run_cli, s};
    let dir = TempDir::new("reception-times");
    let p = Profile::builtin("single-3").unwrap();
    let columns = Columns::for_profile(&p).with_received(true);
    let mut log = SessionLog::create_with(dir.path(), t0(), &p, columns).unwrap();
    let mut pipe = Pipeline::new(&p, "d1=a d2=b d3=c", t0()).unwrap();
    let at = |ms: i64| Some(t0() + time::Duration::milliseconds(ms));
    let gauges = |values: Vec<f64>, received_each| Sample {
        device_time: None,
        values,
        received_each,
    };
    let samples = [
        gauges(vec![9.17, -4.48, -4.34], vec![at(980), at(1000), at(990)]),
        gauges(
            vec![9.171, f64::NAN, -4.341],
            vec![at(2010), None, at(2000)],
        ),
        gauges(
            vec![9.172, -4.48, -4.342],
            vec![at(3000), at(3004), at(3002)],
        ),
    ];
    for sample in &samples {
        let received = sample
            .received_each
            .iter()
            .flatten()
            .max()
            .copied()
            .unwrap();
        log.append(&pipe.row(received, sample, None, None)).unwrap();
    }
    assert_eq!((pipe.counts.incomplete, pipe.counts.not_estimated), (1, 1));
    // A tare asked for waits for a whole sample: none is taken without d2.
    let mut tared = Pipeline::new(&p, "d1=a d2=b d3=c", t0()).unwrap();
    tared.request_tare(TareKind::Unloaded);
    assert_eq!(tared.row(t0(), &samples[1], None, None).meta.note, "");
    let whole = tared.row(t0(), &samples[2], None, None);
    assert!(
        whole.meta.note.starts_with("tare unloaded"),
        "{}",
        whole.meta.note
    );
    let path = log.path().to_path_buf();
    drop(log);
    let header = |path: &std::path::Path| -> Vec<String> {
        let text = std::fs::read_to_string(path).unwrap();
        text.lines()
            .next()
            .unwrap()
            .split(',')
            .map(String::from)
            .collect()
    };
    let h = header(&path);
    let d3 = h.iter().position(|c| c == "d3").unwrap();
    assert_eq!(h[d3 + 1..d3 + 4], ["t_d1_s", "t_d2_s", "t_d3_s"]);
    let rows = read_csv(&path);
    let times = |r: &std::collections::HashMap<String, String>| {
        ["t_d1_s", "t_d2_s", "t_d3_s"].map(|c| r[c].clone())
    };
    assert_eq!(times(&rows[0]), ["0.980", "1.000", "0.990"]);
    assert_eq!(times(&rows[1]), ["2.010", "", "2.000"]);
    assert_eq!(rows[0]["elapsed_s"], "1.000");
    assert_eq!(rows[1]["d2"], "");
    assert_eq!(rows[1]["status"], "not estimated");
    assert!(
        rows[1]["reason"].starts_with("no reading of d2"),
        "{:?}",
        rows[1]
    );
    assert_eq!(rows[2]["status"], "converged");

    // Re-estimated, the times stay where they were, as the log had them.
    for (args, out) in [
        (vec!["estimate", "--input"], "estimated.csv"),
        (vec!["replay", "--headless", "--input"], "replayed.csv"),
    ] {
        let out = dir.path().join(out);
        let mut args = args;
        if args[0] == "replay" {
            args.pop();
        }
        args.extend([s(&path), "--output", s(&out)]);
        let (_, _, err) = run_cli(&args);
        assert!(out.exists(), "{args:?}: {err}");
        assert_eq!(header(&out)[..h.len()], h[..], "{args:?}");
        let again = read_csv(&out);
        assert_eq!(again.len(), 3);
        for (a, b) in again.iter().zip(&rows) {
            assert_eq!(times(a), times(b));
        }
        assert_eq!(again[2]["status"], "converged");
        assert!(again[1]["reason"].contains("d2 is empty"), "{:?}", again[1]);
    }
    // The app's replay reads the whole rows and names the one without d2.
    let rec = read_recording(&path, &Columns::for_profile(&p)).unwrap();
    assert_eq!(rec.len(), 2);

    // A log of one line a sample has no such columns, and loads as it always did.
    let old = demo_log(&dir.path().join("old"), "single-3", 5);
    assert!(!header(&old).iter().any(|c| c.starts_with("t_")));
    let out = dir.path().join("old-estimated.csv");
    let (code, _, err) = run_cli(&["estimate", "--input", s(&old), "--output", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read_csv(&out).len(), 5);
    assert!(!header(&out).iter().any(|c| c.starts_with("t_")));
}
