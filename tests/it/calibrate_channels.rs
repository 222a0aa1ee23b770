//! Issue 24, item 4: calibration fits the other channels' parameters (docs/model.md, "More
//! sensors in the same fit"): the motor encoders' gains, offsets and cable stretches, the load
//! cells' gains and offsets and the tracker's translation, recovered from rows simulated
//! with seeds of this test through a "true" single-3-sensors that differs from the nominal
//! one; the calibrated TOML carries them; `--applied-from-load-cells` takes the known tensions
//! from the load cells; and an item the profile has nothing for is refused.

use crate::support::{Rng, TempDir, rows_read_by, run_cli, sensors_profile};
use cablescope::estimate::calibrate::{CalibrateOptions, FitItem, RunRow, calibrate};
use cablescope::model::{ChannelKind, Profile, Robot, SolverOptions, solve_equilibrium};

fn nominal() -> Profile {
    Profile::from_file(&sensors_profile()).unwrap()
}

/// The bench as it really is: each encoder a little off in scale and zero, the cables
/// stretching otherwise, the load cell's scale and zero off, the tracker's origin elsewhere.
fn truth() -> Profile {
    let mut p = nominal();
    let enc = [
        (1.02, 0.30, 0.050),
        (0.985, -0.20, 0.030),
        (1.01, 0.10, 0.040),
    ];
    for (c, (gain, offset, stretch)) in p.actuating.iter_mut().zip(enc) {
        c.encoder_gain = gain;
        c.encoder_offset_mm = offset;
        c.stretch_mm_per_n = stretch;
    }
    p.actuating[0].load_cell_gain = 1.05;
    p.actuating[0].load_cell_offset_n = 0.20;
    p.tracker.as_mut().unwrap().translation_mm = [5.0, -3.0, 2.0];
    p
}

/// Every channel's reading as the bench sends it: `a h + o` with the channel's own noise.
fn readings(truth: &Profile, t: &[f64], rng: &mut Rng) -> Vec<f64> {
    let robot = Robot::from_profile(truth);
    let eq = solve_equilibrium(&robot, t, None, &SolverOptions::default()).unwrap();
    let noise = robot.reading_noise();
    truth
        .channels()
        .iter()
        .enumerate()
        .map(|(k, &kind)| {
            let (_, a, o) = truth.channel_scale(kind);
            a * eq.eval.readings[k] + o + noise[k] * rng.normal()
        })
        .collect()
}

fn rows(truth: &Profile, count: usize, seed: u64) -> Vec<RunRow> {
    rows_read_by(truth, count, seed, 5.0, |t, rng| readings(truth, t, rng))
}

#[test]
fn the_encoders_load_cell_and_tracker_parameters_are_recovered_within_their_sd() {
    let truth = truth();
    let rows = rows(&truth, 60, 2412);
    let fit = FitItem::parse_list(
        "encoder-gains,encoder-offsets,stretch,load-cell-gains,load-cell-offsets,tracker-translation",
    )
    .unwrap();
    let options = CalibrateOptions {
        fit,
        folds: Some(3),
        ..CalibrateOptions::default()
    };
    let c = calibrate(&nominal(), &rows, &options, &mut |_, _| {}).unwrap();
    let expected = [
        ("encoder_gain_1", 1.02),
        ("encoder_gain_2", 0.985),
        ("encoder_gain_3", 1.01),
        ("encoder_offset_mm_1", 0.30),
        ("encoder_offset_mm_2", -0.20),
        ("encoder_offset_mm_3", 0.10),
        ("stretch_mm_per_n_1", 0.050),
        ("stretch_mm_per_n_2", 0.030),
        ("stretch_mm_per_n_3", 0.040),
        ("load_cell_gain_1", 1.05),
        ("load_cell_offset_n_1", 0.20),
        ("tracker_x_mm", 5.0),
        ("tracker_y_mm", -3.0),
        ("tracker_z_mm", 2.0),
    ];
    for p in &c.parameters {
        eprintln!("{} {:.5} -> {:.5} +- {:.5}", p.key, p.before, p.after, p.sd);
    }
    assert_eq!(c.parameters.len(), expected.len());
    for (key, value) in expected {
        let p = c
            .parameters
            .iter()
            .find(|p| p.key == key)
            .unwrap_or_else(|| panic!("no {key}"));
        assert!(p.determined, "{key}: {p:?}");
        // Within 4 sd of the truth, and the sd small against the change to find.
        assert!(
            (p.after - value).abs() <= 4.0 * p.sd,
            "{key}: {p:?} vs {value}"
        );
        assert!(
            p.sd < 0.2 * (value - p.before).abs().max(0.05),
            "{key}: {p:?}"
        );
    }
    // The other channels are weighed by their own noise: the fit explains them as the
    // noise says, and the sensing cables need no model error (the truth is the model).
    assert!((0.6..1.5).contains(&c.after.chi2_per_dof), "{:?}", c.after);
    assert_eq!(c.model_error.model_error_mm, 0.0);
    let kinds = nominal().channels();
    assert_eq!(c.after.rms_mm.len(), kinds.len());
    let f1 = kinds
        .iter()
        .position(|k| *k == ChannelKind::LoadCell(0))
        .unwrap();
    assert!(c.after.rms_mm[f1] < 0.08, "{:?}", c.after.rms_mm);
    // The calibrated profile reads the truth's readings back to the truth's tensions.
    let cv = c.cross_validation.as_ref().unwrap();
    eprintln!(
        "cv mean {} vs {}; chi2/dof {}",
        cv.calibrated.mean_n, cv.uncalibrated.mean_n, c.after.chi2_per_dof
    );
    assert_eq!(cv.failed_folds, 0);
    assert!(cv.rows.iter().all(|r| r.calibrated.is_some()));
    assert!(
        cv.calibrated.mean_n < 0.5 * cv.uncalibrated.mean_n,
        "calibrated {:?} uncalibrated {:?}",
        cv.calibrated.mean_n,
        cv.uncalibrated.mean_n
    );
}

/// The rows as a log would hold them: every reading column of the profile, and the applied
/// tensions of the cables `applied` names (1-based).
fn write_runs(path: &std::path::Path, rows: &[RunRow], applied: &[usize]) {
    let kinds = nominal().channels();
    let mut text: Vec<String> = vec![
        kinds
            .iter()
            .map(|k| k.column())
            .chain(applied.iter().map(|j| format!("applied_T{j}")))
            .collect::<Vec<_>>()
            .join(","),
    ];
    for row in rows {
        text.push(
            row.readings_mm
                .iter()
                .map(|v| format!("{v:.6}"))
                .chain(
                    applied
                        .iter()
                        .map(|j| format!("{:.6}", row.applied_n[j - 1])),
                )
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    std::fs::write(path, text.join("\n") + "\n").unwrap();
}

#[test]
fn the_command_line_writes_the_channels_parameters_and_takes_tensions_from_load_cells() {
    let dir = TempDir::new("calibrate-channels");
    let profile = sensors_profile();
    let profile = profile.to_str().unwrap();
    let truth = truth();
    let rows = rows(&truth, 40, 77);
    let all = dir.path().join("all.csv");
    write_runs(&all, &rows, &[1, 2, 3]);
    let out = dir.path().join("cal.toml");
    let o = out.to_str().unwrap();
    let (code, text, err) = run_cli(&[
        "calibrate",
        "--profile",
        profile,
        "--input",
        all.to_str().unwrap(),
        "--fit",
        "encoder-offsets,tracker-translation",
        "--output",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("RMS a1 (mm)") && text.contains("RMS f1 (N)"),
        "{text}"
    );
    let written = Profile::from_file(&out).unwrap();
    for (c, want) in written.actuating.iter().zip([0.30, -0.20, 0.10]) {
        // The fit of offsets alone absorbs part of the gain and stretch errors.
        assert!((c.encoder_offset_mm - want).abs() < 0.2, "{c:?}");
        assert!(c.encoder_noise_mm.is_some() && c.load_cell_noise_n.is_some() == (want == 0.30));
    }
    let t = written.tracker.unwrap().translation_mm;
    assert!(
        (t[0] - 5.0).abs() < 1.0 && (t[1] + 3.0).abs() < 1.0,
        "{t:?}"
    );
    let toml = std::fs::read_to_string(&out).unwrap();
    assert!(toml.contains("encoder_offset_mm = ") && toml.contains("translation_mm = ["));

    // The known tension of cable 1 from its load cell: no applied_T1 column needed.
    let cells = dir.path().join("cells.csv");
    write_runs(&cells, &rows, &[2, 3]);
    let args = |extra: &[&str]| {
        let mut v = vec![
            "calibrate".to_string(),
            "--profile".into(),
            profile.into(),
            "--input".into(),
            cells.to_str().unwrap().into(),
            "--output".into(),
            o.into(),
            "--force".into(),
        ];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |v: Vec<String>| {
        let refs: Vec<&str> = v.iter().map(String::as_str).collect();
        run_cli(&refs)
    };
    let (code, _, err) = run(args(&["--fit", "stiffness"]));
    assert_eq!(code, 2, "without the flag applied_T1 is missing: {err}");
    assert!(err.contains("applied_T"), "{err}");
    let (code, text, err) = run(args(&[
        "--fit",
        "encoder-offsets",
        "--applied-from-load-cells",
    ]));
    assert_eq!(code, 0, "{err}");
    // The load cell is no reading of that fit, and the written profile keeps it.
    assert!(!text.contains("RMS f1"), "{text}");
    assert!(text.contains("RMS a1 (mm)"), "{text}");
    let written = Profile::from_file(&out).unwrap();
    assert_eq!(written.actuating[0].load_cell_noise_n, Some(0.05));
    for (args_extra, says) in [
        (
            vec!["--fit", "load-cell-gains", "--applied-from-load-cells"],
            "nothing is left to fit them to",
        ),
        (
            vec![
                "--fit",
                "stiffness",
                "--applied-from-load-cells",
                "--profile",
                "single-3",
            ],
            "has no load cell",
        ),
    ] {
        let mut v = args(&[]);
        // A later --profile replaces the first.
        if let Some(k) = args_extra.iter().position(|a| *a == "--profile") {
            v[2] = args_extra[k + 1].to_string();
            v.extend(args_extra[..k].iter().map(|s| s.to_string()));
        } else {
            v.extend(args_extra.iter().map(|s| s.to_string()));
        }
        let (code, _, err) = run(v);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(says), "{says}: {err}");
    }
    // An item the profile has nothing for, named.
    let (code, _, err) = run_cli(&[
        "calibrate",
        "--profile",
        "single-3",
        "--input",
        all.to_str().unwrap(),
        "--fit",
        "stretch",
        "--output",
        dir.path().join("x.toml").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--fit stretch: the profile single-3 has no motor encoder"),
        "{err}"
    );
}
