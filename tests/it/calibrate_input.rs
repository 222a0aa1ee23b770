//! `cablescope calibrate` on bad input: files without applied tensions, another cable count,
//! cells that are not numbers, a fit that cannot be done, an output that exists. Each refusal is
//! one line, exit status 2, and nothing is written.

use crate::support;
use crate::support::{TempDir, calibrate_cli};
use crate::support::{rows, write_csv};
use cablescope::estimate::calibrate::{CalibrateError, CalibrateOptions, calibrate};
use cablescope::model::Profile;
use std::path::Path;

/// A refusal: exit 2, one `cablescope: ` line containing `needle`, no output file.
fn assert_refused(result: (i32, String, String), needle: &str, output: &Path) {
    let (code, out, err) = result;
    assert_eq!(code, 2, "stdout {out} stderr {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("cablescope: "), "{err}");
    assert!(err.contains(needle), "{err} does not say {needle:?}");
    assert!(!output.exists(), "{} was written", output.display());
}

/// No temporary files are left beside the output.
fn assert_no_temporary(dir: &Path) {
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_file_without_applied_tensions_is_refused() {
    let dir = TempDir::new("calib-noapplied");
    let input = dir.path().join("log.csv");
    std::fs::write(
        &input,
        "timestamp,d1,d2,d3,T1,T2,T3\nx,9.2,-4.4,-4.3,5,0,0\n",
    )
    .unwrap();
    let output = dir.path().join("out.toml");
    assert_refused(
        calibrate_cli("single-3", &input, &output, &[]),
        "log.csv: no applied_T1..applied_T3 columns",
        &output,
    );
}

#[test]
fn another_cable_count_is_refused() {
    let dir = TempDir::new("calib-count");
    let input = dir.path().join("two6.csv");
    write_csv(
        &input,
        &rows(&Profile::builtin("two-6").unwrap(), 5, 1, 5.0, 0.02),
    );
    let output = dir.path().join("out.toml");
    assert_refused(
        calibrate_cli("single-3", &input, &output, &[]),
        "6 reading columns (d1..d6), but the profile single-3 has 3 sensing cables",
        &output,
    );
}

#[test]
fn non_numeric_cells_and_rows_without_tensions_are_skipped_and_counted() {
    let dir = TempDir::new("calib-cells");
    let profile = support::changed("single-3", &[0.2], 1.0, &[0.05, 0.0, 0.0]);
    let good = rows(&profile, 30, 7, 8.0, 0.02);
    let input = dir.path().join("runs.csv");
    write_csv(&input, &good);
    let mut text = std::fs::read_to_string(&input).unwrap();
    text += "run,9.1,abc,-4.3,5,0,0\n"; // a reading that is not a number
    text += "run,9.1,-4.4,-4.3,5,x,0\n"; // an applied tension that is not a number
    text += "run,9.1,-4.4,-4.3,5,,0\n"; // a tension not recorded
    text += "run,,-4.4,-4.3,5,0,0\n"; // a reading missing
    std::fs::write(&input, text).unwrap();
    let output = dir.path().join("out.toml");
    let (code, out, err) = calibrate_cli("single-3", &input, &output, &["--json", "--folds", "3"]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["input"]["rows"], 30);
    assert_eq!(report["input"]["non_numeric"], 2);
    assert_eq!(report["input"]["without_applied"], 1);
    assert_eq!(report["input"]["without_readings"], 1);
    assert_eq!(report["rows"], 30);
    assert_eq!(report["cross_validation"]["folds"], 3);
    // The text report says so too.
    let again = dir.path().join("again.toml");
    let (code, out, err) = calibrate_cli("single-3", &input, &again, &["--folds", "3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(
            "skipped 4 rows: 1 without every applied tension, 1 without every reading, 2 with a \
             cell that is not a number"
        ),
        "{out}"
    );
    assert!(out.contains("uncalibrated"), "{out}");
    assert!(out.contains(&format!("wrote {}", again.display())), "{out}");
}

#[test]
fn a_fit_stopped_before_it_converges_writes_nothing() {
    // One iteration is not enough to move mu and the stiffness from the book values.
    let dir = TempDir::new("calib-noconv");
    let input = dir.path().join("runs.csv");
    let truth = support::changed("single-3", &[0.3], 0.7, &[0.0; 3]);
    write_csv(&input, &rows(&truth, 20, 9, 8.0, 0.02));
    let output = dir.path().join("out.toml");
    assert_refused(
        calibrate_cli("single-3", &input, &output, &["--max-iterations", "1"]),
        "the fit did not converge after 1 iterations",
        &output,
    );
    assert_no_temporary(dir.path());
}

#[test]
fn a_fit_that_does_not_converge_says_so() {
    // One iteration is not enough to move mu and the stiffness from the book values.
    let truth = support::changed("single-3", &[0.3], 0.7, &[0.0; 3]);
    let fitted = rows(&truth, 20, 13, 8.0, 0.02);
    let options = CalibrateOptions {
        max_iterations: 1,
        ..CalibrateOptions::default()
    };
    let err = calibrate(
        &Profile::default_builtin(),
        &fitted,
        &options,
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(
        matches!(err, CalibrateError::NoConvergence { iterations: 1, .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.starts_with("the fit did not converge after 1 iterations"),
        "{msg}"
    );
    assert!(msg.contains("nothing written"), "{msg}");
    assert_eq!(msg.lines().count(), 1);
}

#[test]
fn an_existing_output_needs_force_and_is_replaced_whole() {
    let dir = TempDir::new("calib-force");
    let input = dir.path().join("runs.csv");
    write_csv(
        &input,
        &rows(&Profile::default_builtin(), 20, 17, 6.0, 0.02),
    );
    let output = dir.path().join("out.toml");
    std::fs::write(&output, "keep me").unwrap();
    let (code, _, err) = calibrate_cli("single-3", &input, &output, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("exists already; add --force"), "{err}");
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "keep me");
    let (code, _, err) = calibrate_cli("single-3", &input, &output, &["--force"]);
    assert_eq!(code, 0, "{err}");
    let p = Profile::from_file(&output).expect("a whole profile");
    assert_eq!(p.name, "single-3");
    assert_no_temporary(dir.path());
}

#[test]
fn unknown_fit_words_and_bad_folds_are_refused() {
    let dir = TempDir::new("calib-args");
    let input = dir.path().join("runs.csv");
    write_csv(&input, &rows(&Profile::default_builtin(), 12, 3, 6.0, 0.02));
    let output = dir.path().join("out.toml");
    assert_refused(
        calibrate_cli("single-3", &input, &output, &["--fit", "mu,springs"]),
        "--fit: unknown parameter 'springs'",
        &output,
    );
    assert_refused(
        calibrate_cli("single-3", &input, &output, &["--folds", "1"]),
        "--folds must be at least 2",
        &output,
    );
}
