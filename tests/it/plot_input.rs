//! `cablescope plot` on bad input: an empty log, only failed rows, a cell that is not a
//! number, no profile, a profile that does not fit, an existing figure: one `cablescope: ...`
//! line and exit status 2, or a figure that says so; never a panic, never a partial file.

use crate::support::plot::*;
use crate::support::{TempDir, batch, run_cli};

/// Runs `plot` and checks a refusal: status 2, one line, no figure or temporary file left.
fn refused(dir: &TempDir, args: &[&str]) -> String {
    let before = dir.files();
    let (code, out, err) = run_cli(args);
    assert_eq!(code, 2, "stdout {out} stderr {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("cablescope: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(dir.files(), before, "nothing written");
    err
}

#[test]
fn an_empty_file_and_a_header_without_rows_are_refused() {
    let dir = TempDir::new("plot-empty");
    let log = write_log(dir.path(), "empty.csv", "");
    let err = refused(&dir, &["plot", log.to_str().unwrap()]);
    assert!(err.contains("empty.csv") && err.contains("empty"), "{err}");
    let header_only = log_text(&[], ALL);
    let log = write_log(dir.path(), "header.csv", &header_only);
    let err = refused(&dir, &["plot", log.to_str().unwrap()]);
    assert!(err.contains("header.csv: the log has no rows"), "{err}");
}

#[test]
fn only_failed_rows_give_a_figure_that_says_there_are_no_estimates() {
    let dir = TempDir::new("plot-failed");
    let rows: Vec<Row> = (0..20).map(|i| Row::failed(i as f64 * 0.1)).collect();
    let log = write_log(dir.path(), "f.csv", &log_text(&rows, ALL));
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.path().join("f.session.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    for name in ["tensions", "fit", "tip"] {
        let p = panel(&doc, name);
        assert!(
            texts(p).iter().any(|t| t == "no estimates in this range"),
            "{name}"
        );
    }
    // The displacements were measured all the same.
    assert_eq!(
        series_names(panel(&doc, "displacements")),
        ["d1", "d2", "d3"]
    );
    assert!(
        series_names(panel(&doc, "tensions"))
            .iter()
            .all(|s| s.starts_with("applied"))
    );
    let title = texts(groups(doc.root(), "title")[0]).join(" ");
    assert!(
        title.contains("converged 0 · poor fit 0 · failed 20"),
        "{title}"
    );
}

#[test]
fn a_range_without_rows_says_so_in_the_figure() {
    let dir = TempDir::new("plot-range");
    let rows: Vec<Row> = (0..50).map(|i| Row::at(i as f64 * 0.1)).collect();
    let log = write_log(dir.path(), "r.csv", &log_text(&rows, ALL));
    let (code, _, err) = run_cli(&[
        "plot",
        log.to_str().unwrap(),
        "--from",
        "100",
        "--to",
        "200",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.path().join("r.tensions.svg")).unwrap();
    assert!(text.contains("no estimates in this range"));
    let text = std::fs::read_to_string(dir.path().join("r.session.svg")).unwrap();
    assert!(
        text.contains("0 rows of 50"),
        "the title says how many rows are in range"
    );
    let err = refused(
        &dir,
        &[
            "plot",
            log.to_str().unwrap(),
            "--from",
            "3",
            "--to",
            "1",
            "--force",
        ],
    );
    assert!(err.contains("--from 3 is after --to 1"), "{err}");
}

#[test]
fn a_cell_that_is_not_a_number_is_refused_with_its_line_and_column() {
    let dir = TempDir::new("plot-nan");
    let rows: Vec<Row> = (0..5).map(|i| Row::at(i as f64)).collect();
    let text = set_cell(&log_text(&rows, ALL), 2, "T2", "abc");
    let log = write_log(dir.path(), "bad.csv", &text);
    let err = refused(&dir, &["plot", log.to_str().unwrap()]);
    assert!(
        err.contains("bad.csv: line 3: T2 = 'abc' is not a number"),
        "{err}"
    );
}

#[test]
fn a_short_last_line_of_a_log_being_written_is_left_out() {
    let dir = TempDir::new("plot-partial");
    let rows: Vec<Row> = (0..10).map(|i| Row::at(i as f64)).collect();
    let mut text = log_text(&rows, ALL);
    text.push_str("2025-03-01T14:05:19.000Z,10.000,,test,single-3,,4.0,-");
    let log = write_log(dir.path(), "live.csv", &text);
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("cut short"), "{err}");
    let svg = std::fs::read_to_string(dir.path().join("live.session.svg")).unwrap();
    assert!(svg.contains("10 rows"), "the ten whole rows");
}

#[test]
fn a_log_without_a_profile_is_refused_naming_the_profile_to_add() {
    let dir = TempDir::new("plot-noprofile");
    let rows: Vec<Row> = (0..5).map(|i| Row::at(i as f64)).collect();
    let log = dir.path().join("alone.csv");
    std::fs::write(&log, log_text(&rows, ALL)).unwrap();
    let err = refused(&dir, &["plot", log.to_str().unwrap()]);
    assert!(err.contains("alone.profile.toml"), "{err}");
    assert!(err.contains("add --profile single-3"), "{err}");
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap(), "--profile", "single-3"]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.path().join("alone.session.svg").is_file());
}

#[test]
fn a_profile_that_does_not_fit_the_columns_is_refused_with_both_counts() {
    let dir = TempDir::new("plot-mismatch");
    let rows: Vec<Row> = (0..5).map(|i| Row::at(i as f64)).collect();
    let log = dir.path().join("three.csv");
    std::fs::write(&log, log_text(&rows, ALL)).unwrap();
    let err = refused(&dir, &["plot", log.to_str().unwrap(), "--profile", "two-6"]);
    assert!(
        err.contains("3 displacement columns") && err.contains("3 tension columns"),
        "{err}"
    );
    assert!(
        err.contains("'two-6' has 6 sensing and 6 actuating cables"),
        "{err}"
    );
    // Same counts, another profile's name in the rows.
    let text = log_text(&rows, ALL).replace(",single-3,", ",other-3,");
    std::fs::write(&log, text).unwrap();
    let err = refused(
        &dir,
        &["plot", log.to_str().unwrap(), "--profile", "single-3"],
    );
    assert!(
        err.contains("made with profile 'other-3', not with 'single-3'"),
        "{err}"
    );
    std::fs::write(&log, log_text(&rows, ALL)).unwrap();
    let err = refused(
        &dir,
        &[
            "plot",
            log.to_str().unwrap(),
            "--profile",
            "single-3",
            "--cables",
            "4",
        ],
    );
    assert!(err.contains("--cables 4"), "{err}");
}

#[test]
fn existing_figures_are_replaced_only_with_force() {
    let dir = TempDir::new("plot-force");
    let rows: Vec<Row> = (0..5).map(|i| Row::at(i as f64)).collect();
    let log = write_log(dir.path(), "x.csv", &log_text(&rows, ALL));
    let fit = dir.path().join("x.fit.svg");
    std::fs::write(&fit, "mine").unwrap();
    let err = refused(&dir, &["plot", log.to_str().unwrap()]);
    assert!(
        err.contains("x.fit.svg: exists already; add --force to replace it"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&fit).unwrap(), "mine");
    let (code, out, err) = run_cli(&["plot", log.to_str().unwrap(), "--force"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 6);
    assert!(std::fs::read_to_string(&fit).unwrap().starts_with("<svg"));
    assert!(
        !dir.files().iter().any(|f| f.contains(".tmp")),
        "{:?}",
        dir.files()
    );
}

#[test]
fn a_batch_output_without_times_is_plotted_against_the_row_number() {
    let dir = TempDir::new("plot-batch");
    let input = dir.path().join("in.csv");
    std::fs::write(
        &input,
        "d1,d2,d3\n5.2257,-2.5462,-2.5294\n5.1,-2.4,-2.5\n4.9,-2.3,-2.4\n4.7,-2.0,-2.5\n",
    )
    .unwrap();
    let output = dir.path().join("out.csv");
    let (code, _, err) = batch(&input, &output);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_cli(&["plot", output.to_str().unwrap(), "--profile", "single-3"]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(dir.path().join("out.tensions.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let t = texts(panel(&doc, "tensions"));
    assert!(t.iter().any(|x| x == "row"), "{t:?}");
    assert_eq!(series_names(panel(&doc, "tensions")), ["T1", "T2", "T3"]);
    let applied = std::fs::read_to_string(dir.path().join("out.applied.svg")).unwrap();
    assert!(applied.contains("no applied tensions in this log"));
}

#[test]
fn several_logs_each_get_their_figures_and_one_file_takes_only_one_log() {
    let dir = TempDir::new("plot-several");
    let rows: Vec<Row> = (0..10).map(|i| Row::at(i as f64)).collect();
    let a = write_log(dir.path(), "a.csv", &log_text(&rows, ALL));
    let b = write_log(dir.path(), "b.csv", &log_text(&rows, OLD));
    let figs = dir.path().join("figs");
    let (code, out, err) = run_cli(&[
        "plot",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--output",
        figs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 12, "{out}");
    for stem in ["a", "b"] {
        for what in [
            "session",
            "tensions",
            "applied",
            "fit",
            "tip",
            "displacements",
        ] {
            assert!(
                figs.join(format!("{stem}.{what}.svg")).is_file(),
                "{stem}.{what}"
            );
        }
    }
    let one = dir.path().join("one.svg");
    let err = refused(
        &dir,
        &[
            "plot",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--output",
            one.to_str().unwrap(),
        ],
    );
    assert!(err.contains("give a folder to plot 2 logs"), "{err}");
    let err = refused(
        &dir,
        &[
            "plot",
            a.to_str().unwrap(),
            "--output",
            one.to_str().unwrap(),
            "--format",
            "png",
        ],
    );
    assert!(err.contains("disagree"), "{err}");
}

#[test]
fn columns_are_found_by_name_in_any_order() {
    let dir = TempDir::new("plot-order");
    let rows: Vec<Row> = (0..30).map(|i| Row::at(i as f64 * 0.1)).collect();
    let text = log_text(&rows, ALL);
    let a = write_log(dir.path(), "a.csv", &text);
    // The same log with its columns in reverse order.
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let mut w = csv::Writer::from_writer(Vec::new());
    let rev = |r: &csv::StringRecord| r.iter().rev().map(String::from).collect::<Vec<_>>();
    w.write_record(rev(reader.headers().unwrap())).unwrap();
    for r in reader.records() {
        w.write_record(rev(&r.unwrap())).unwrap();
    }
    let reversed = String::from_utf8(w.into_inner().unwrap()).unwrap();
    let b = write_log(dir.path(), "b.csv", &reversed);
    for log in [&a, &b] {
        let (code, _, err) = run_cli(&["plot", log.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    for what in ["tensions", "applied", "fit", "tip", "displacements"] {
        let fa = std::fs::read_to_string(dir.path().join(format!("a.{what}.svg"))).unwrap();
        let fb = std::fs::read_to_string(dir.path().join(format!("b.{what}.svg"))).unwrap();
        assert_eq!(fa, fb, "{what}");
    }
}
