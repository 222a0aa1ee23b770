//! Issue 27: `estimate --input A.csv B.csv ... --output-dir D [--jobs N]` re-estimates several
//! files at once: each output named as its input inside D and byte for byte what a batch of
//! that file alone writes; a file that fails is reported and the others finished; every
//! wrong combination of the options refused in one line.

use crate::support::{TempDir, logs_in, run_cli};
use std::path::{Path, PathBuf};

/// A demo session of `rows` rows, moved to `dir/name.csv` with its profile copy.
fn session(dir: &Path, name: &str, rows: &str, seed_rate: &str) -> PathBuf {
    let logs = dir.join(format!("{name}-logs"));
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        seed_rate,
        "--samples",
        rows,
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let log = logs_in(&logs).pop().unwrap();
    let csv = dir.join(format!("{name}.csv"));
    std::fs::rename(&log, &csv).unwrap();
    std::fs::rename(
        log.with_extension("profile.toml"),
        csv.with_extension("profile.toml"),
    )
    .unwrap();
    csv
}

#[test]
fn several_files_at_once_write_what_each_alone_would() {
    let dir = TempDir::new("many");
    let inputs: Vec<PathBuf> = [("a", "1000"), ("b", "1500"), ("c", "500")]
        .iter()
        .map(|(n, r)| session(dir.path(), n, r, "2000"))
        .collect();
    let out = dir.path().join("out");
    let mut args = vec!["estimate".to_string(), "--input".into()];
    args.extend(inputs.iter().map(|p| p.display().to_string()));
    args.extend([
        "--output-dir".into(),
        out.display().to_string(),
        "--jobs".into(),
        "2".into(),
    ]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, err) = run_cli(&refs);
    assert_eq!(code, 0, "{err}");
    for input in &inputs {
        let name = input.file_name().unwrap();
        assert!(
            stdout.contains(&format!("== {} -> ", input.display())),
            "{stdout}"
        );
        // The same file alone, one after another.
        let alone = dir.path().join(format!("alone-{}", name.to_string_lossy()));
        let (code, _, err) = run_cli(&[
            "estimate",
            "--input",
            input.to_str().unwrap(),
            "--output",
            alone.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let many = std::fs::read_to_string(out.join(name)).unwrap();
        let one = std::fs::read_to_string(&alone).unwrap();
        // Every cell but the measured solve time is the same.
        let strip = |text: &str| -> Vec<String> {
            text.lines()
                .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
                .collect()
        };
        assert_eq!(strip(&many), strip(&one), "{}", name.to_string_lossy());
        assert!(out.join(name).with_extension("profile.toml").is_file());
    }
    // Again without --force: every output is there already, none is replaced.
    let (code, _, err) = run_cli(&refs);
    assert_eq!(code, 2);
    assert!(err.contains("3 of 3 files failed"), "{err}");
}

#[test]
fn a_file_that_fails_is_reported_and_the_others_are_finished() {
    let dir = TempDir::new("many-fail");
    let good = session(dir.path(), "good", "300", "2000");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "d1,d2\n1,2\n").unwrap();
    let out = dir.path().join("out");
    let (code, stdout, err) = run_cli(&[
        "--profile",
        "single-3",
        "estimate",
        "--input",
        bad.to_str().unwrap(),
        good.to_str().unwrap(),
        "--output-dir",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stdout}{err}");
    assert!(
        err.contains("bad.csv: the header has no column d3"),
        "{err}"
    );
    assert!(err.contains("1 of 2 files failed"), "{err}");
    assert!(out.join("good.csv").is_file());
    assert!(!out.join("bad.csv").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("good.csv"))
            .unwrap()
            .lines()
            .count(),
        301
    );
}

#[test]
fn wrong_combinations_are_refused_in_one_line() {
    let dir = TempDir::new("many-refused");
    let a = dir.path().join("a.csv");
    std::fs::write(&a, "d1,d2,d3\n1,2,3\n").unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let a2 = sub.join("a.csv");
    std::fs::write(&a2, "d1,d2,d3\n1,2,3\n").unwrap();
    let (a, a2) = (a.to_str().unwrap(), a2.to_str().unwrap());
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    for (args, says) in [
        (
            vec!["estimate", "--input", a, a2, "--output", o],
            "give --output-dir D",
        ),
        (
            vec!["estimate", "--input", a, "--output", o, "--output-dir", o],
            "cannot be used with",
        ),
        (
            vec!["estimate", "--input", a, a2, "--output-dir", o],
            "both would be written as a.csv",
        ),
        (
            vec!["estimate", "--input", a, a, "--output-dir", o],
            "given twice",
        ),
        (
            vec!["estimate", "--input", a, "--output-dir", o, "--jobs", "0"],
            "--jobs must be at least 1",
        ),
        (
            vec!["estimate", "--input", a, "--output", o, "--jobs", "2"],
            "--jobs is for several",
        ),
        (
            vec!["estimate", "--displacements", "1,2,3", "--output-dir", o],
            "--output-dir is for --input",
        ),
    ] {
        let (code, stdout, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {stdout}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
}

#[test]
fn several_logs_replayed_headless_at_once_write_what_each_alone_would() {
    let dir = TempDir::new("many-replay");
    let logs: Vec<PathBuf> = [("r1", "800"), ("r2", "400")]
        .iter()
        .map(|(n, r)| session(dir.path(), n, r, "2000"))
        .collect();
    let (l1, l2) = (logs[0].to_str().unwrap(), logs[1].to_str().unwrap());
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = run_cli(&[
        "replay",
        l1,
        l2,
        "--headless",
        "--output-dir",
        o,
        "--jobs",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    for log in &logs {
        let name = log.file_name().unwrap();
        assert!(
            stdout.contains(&format!("== {} -> ", log.display())),
            "{stdout}"
        );
        let alone = dir.path().join(format!("alone-{}", name.to_string_lossy()));
        let (code, _, err) = run_cli(&[
            "replay",
            log.to_str().unwrap(),
            "--headless",
            "--output",
            alone.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let strip = |path: &Path| -> Vec<String> {
            std::fs::read_to_string(path)
                .unwrap()
                .lines()
                .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
                .collect()
        };
        assert_eq!(strip(&out.join(name)), strip(&alone));
    }
    // What one log alone takes, refused with several; the app's replay takes one.
    for (args, says) in [
        (
            vec!["replay", l1, l2, "--headless", "--output", o],
            "several are replayed with --headless --output-dir",
        ),
        (
            vec!["replay", l1, l2],
            "several are replayed with --headless --output-dir",
        ),
        (
            vec!["replay", l1, "--headless", "--output", o, "--jobs", "2"],
            "--jobs is for several logs",
        ),
        (vec!["replay", l1, "--output-dir", o], "add --headless"),
        (
            vec![
                "replay",
                l1,
                l2,
                "--headless",
                "--output-dir",
                o,
                "--emit",
                "-",
            ],
            "--emit is for one log",
        ),
    ] {
        let (code, stdout, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {stdout}{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `src/cli/batch_many.rs`, unit by unit.
mod batch_many {
    use cablescope::cli::batch_many::*;
    use std::path::{Path, PathBuf};

    #[test]
    fn outputs_are_named_as_their_inputs_and_clashes_refused() {
        let dir = Path::new("/out");
        let ins = [PathBuf::from("/a/x.csv"), PathBuf::from("/b/y.csv")];
        assert_eq!(
            outputs(&ins, dir).unwrap(),
            [PathBuf::from("/out/x.csv"), PathBuf::from("/out/y.csv")]
        );
        let clash = [PathBuf::from("/a/x.csv"), PathBuf::from("/b/x.csv")];
        assert!(
            outputs(&clash, dir)
                .unwrap_err()
                .contains("both would be written as x.csv")
        );
        let twice = [PathBuf::from("/a/x.csv"), PathBuf::from("/a/x.csv")];
        assert!(outputs(&twice, dir).unwrap_err().contains("given twice"));
        assert_eq!(threads(Some(8), 3).unwrap(), 3);
        assert!(threads(Some(0), 3).is_err());
        assert!(threads(None, 1).unwrap() == 1);
    }
}
