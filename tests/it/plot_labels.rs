//! The summary figure's labels in a font other than the embedded one: no two text boxes overlap
//! (boxes from the SVG, a wide font's character width), note labels stay off the data, every
//! dashed applied line has a legend entry of its colour, the tip path fills its projections; the
//! page renders with rsvg-convert and with the embedded renderer.

use crate::support::plot::*;
use crate::support::{TempDir, demo_log};
use std::process::Command;

/// A 20 s log at 20 Hz with notes, a poor fit and a failed row, all columns.
fn busy_log(dir: &TempDir, name: &str, cols: Columns) -> std::path::PathBuf {
    let mut rows: Vec<Row> = (0..400).map(|i| Row::at(i as f64 * 0.05)).collect();
    rows[50].note = "load 1 N on cable 1, by hand".into();
    rows[52].note = "touching the previous note".into();
    rows[90].note = "a third note close by".into();
    rows[300].note = "unload, cable 2".into();
    rows[120].status = "poor fit: rms 0.2 mm > 3 x noise".into();
    rows[200] = Row::failed(rows[200].t);
    write_log(dir.path(), name, &log_text(&rows, cols))
}

/// The SVG summary of `log`, written to `out`.
fn summary(log: &std::path::Path, out: &std::path::Path) -> String {
    plot_to(log, out);
    std::fs::read_to_string(out).unwrap()
}

/// A demo session of the two-6 profile (six cables, the longest legends) with a note.
fn six_cable_log(dir: &TempDir) -> std::path::PathBuf {
    let log = demo_log(&dir.path().join("six"), "two-6", 150);
    let text = std::fs::read_to_string(&log).unwrap();
    std::fs::write(&log, set_cell(&text, 40, "note", "moved the base")).unwrap();
    log
}

#[test]
fn no_two_labels_of_the_summary_overlap_in_a_wide_font() {
    let dir = TempDir::new("plot-labels");
    let logs = [
        ("all.csv", busy_log(&dir, "all.csv", ALL)),
        ("old.csv", busy_log(&dir, "old.csv", OLD)),
        ("two-6", six_cable_log(&dir)),
    ];
    for (name, log) in logs {
        let svg = dir.path().join(format!("{name}.svg"));
        let text = summary(&log, &svg);
        let doc = roxmltree::Document::parse(&text).unwrap();
        let overlaps = overlapping_texts(doc.root());
        assert!(overlaps.is_empty(), "{name}:\n{}", overlaps.join("\n"));
        // A legend ends above its panel's lowest axis title (it does not run into the next).
        for p in groups(doc.root(), "panel") {
            let lowest = |class: &str| {
                groups(p, class)
                    .into_iter()
                    .flat_map(text_boxes)
                    .map(|b| b.y1)
                    .fold(f64::MIN, f64::max)
            };
            let (legend, axes) = (lowest("legend"), lowest("axes"));
            let panel = p.attribute("data-name").unwrap();
            assert!(
                legend <= axes + 1.0,
                "{name}: the {panel} legend ends at {legend:.0}, its axes at {axes:.0}"
            );
        }
        // Every box inside the page's 12 mm (140 units) margins.
        for b in text_boxes(doc.root()) {
            assert!(
                b.x0 >= 140.0 && b.y0 >= 140.0 && b.x1 <= 2340.0 && b.y1 <= 3368.0,
                "{name}: {b:?} in the margin"
            );
        }
    }
}

#[test]
fn no_two_labels_of_a_panel_on_its_own_overlap_in_a_wide_font() {
    let dir = TempDir::new("plot-panel-labels");
    let logs = [busy_log(&dir, "busy.csv", ALL), six_cable_log(&dir)];
    for log in logs {
        let figs = dir.path().join("figs");
        plot_to(&log, &figs);
        for entry in std::fs::read_dir(&figs).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            let overlaps = overlapping_texts(doc.root());
            assert!(
                overlaps.is_empty(),
                "{}:\n{}",
                path.display(),
                overlaps.join("\n")
            );
        }
        std::fs::remove_dir_all(&figs).unwrap();
    }
}

#[test]
fn the_summary_renders_with_rsvg_convert_and_the_embedded_renderer() {
    let dir = TempDir::new("plot-render");
    let log = busy_log(&dir, "r.csv", ALL);
    let svg = dir.path().join("r.svg");
    summary(&log, &svg);
    let png = dir.path().join("rsvg.png");
    let out = Command::new("rsvg-convert")
        .args(["--width", "1240", "--output"])
        .arg(&png)
        .arg(&svg)
        .output()
        .expect("this test needs rsvg-convert (apt-get install librsvg2-bin; .ci/run installs it)");
    assert!(out.status.success(), "rsvg-convert: {out:?}");
    let embedded = dir.path().join("embedded.png");
    plot_to(&log, &embedded);
    for path in [png, embedded] {
        let bytes = std::fs::read(&path).unwrap();
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
        assert_eq!(pixmap.width(), 1240, "{}", path.display());
        let dark = pixmap.pixels().iter().filter(|p| p.red() < 100).count();
        assert!(dark > 10_000, "{}: {dark} dark pixels", path.display());
    }
}

/// The SVG summary of a busy log, in a folder of its own.
fn busy_summary(name: &str) -> String {
    let dir = TempDir::new(name);
    let log = busy_log(&dir, "busy.csv", ALL);
    summary(&log, &dir.path().join("busy.svg"))
}

#[test]
fn note_labels_cover_no_data() {
    let text = busy_summary("plot-notes");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let tensions = panel(&doc, "tensions");
    let labels: Vec<TextBox> = groups(tensions, "note-label")
        .into_iter()
        .flat_map(text_boxes)
        .collect();
    assert!(labels.len() >= 2, "{labels:?}");
    let mut data = Vec::new();
    for class in ["series", "band", "poor-fit", "failed"] {
        for g in groups(tensions, class) {
            data.extend(drawn_points(g));
        }
    }
    assert!(data.len() > 100);
    for label in &labels {
        let inside = data.iter().filter(|p| label.contains(**p)).count();
        assert_eq!(inside, 0, "{label:?} covers {inside} data points");
    }
}

/// The stroke colours of the polylines under `node`.
fn strokes(node: roxmltree::Node) -> Vec<String> {
    let mut out: Vec<String> = node
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| n.attribute("stroke").map(String::from))
        .collect();
    out.dedup();
    out
}

#[test]
fn every_dashed_applied_line_has_a_legend_entry_of_its_colour() {
    let text = busy_summary("plot-applied-legend");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let tensions = panel(&doc, "tensions");
    let legend = groups(tensions, "legend")[0];
    let dashed: Vec<String> = legend
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("stroke-dasharray").is_some())
        .flat_map(strokes)
        .collect();
    let lines = groups(tensions, "applied");
    assert_eq!(lines.len(), 3);
    for line in lines {
        let name = line.attribute("data-name").unwrap();
        for c in strokes(line) {
            assert!(
                dashed.contains(&c),
                "{name} is drawn in {c}, the legend's dashed swatches are {dashed:?}"
            );
        }
    }
    let t = texts(legend);
    for j in 1..=3 {
        assert!(t.contains(&format!("T{j} applied")), "{t:?}");
    }
}

#[test]
fn the_tip_path_fills_each_projection_with_equal_axes() {
    let dir = TempDir::new("plot-tip-fill");
    let profile = cablescope::model::Profile::builtin("single-3").unwrap();
    let rest = cablescope::plot::figure::rest_tip_mm(&profile).unwrap();
    // A helix 40 mm across in x and y, 20 mm in z: around the rest tip, and 60 mm beside it.
    for (name, off) in [("around.csv", 0.0), ("beside.csv", 60.0)] {
        let rows: Vec<Row> = (0..400)
            .map(|i| {
                let a = i as f64 / 400.0 * std::f64::consts::TAU;
                Row {
                    tip: [
                        rest[0] + off + 20.0 * a.cos(),
                        rest[1] + 20.0 * a.sin(),
                        rest[2] - 10.0 + 20.0 * i as f64 / 400.0,
                    ],
                    ..Row::at(i as f64 * 0.05)
                }
            })
            .collect();
        let log = write_log(dir.path(), name, &log_text(&rows, ALL));
        let text = summary(&log, &dir.path().join(format!("{name}.svg")));
        let doc = roxmltree::Document::parse(&text).unwrap();
        let plots = groups(panel(&doc, "tip"), "plot");
        assert_eq!(plots.len(), 3);
        for p in plots {
            let plane = p.attribute("data-name").unwrap();
            let fill = path_fill(p);
            assert!(
                fill.0 > 0.75 && fill.1 > 0.75,
                "{name} {plane}: the path fills {fill:.2?} of the plot (across, up)"
            );
        }
    }
}

/// How much of a tip plot's width and height its path spans.
fn path_fill(plot: roxmltree::Node) -> (f64, f64) {
    let ((left, right), (bottom, top)) = plot_pixels(plot);
    let pts: Vec<(f64, f64)> = groups(plot, "path")
        .into_iter()
        .flat_map(drawn_points)
        .collect();
    let span = |v: Vec<f64>| {
        v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
    };
    let across = span(pts.iter().map(|p| p.0).collect()) / (right - left);
    let up = span(pts.iter().map(|p| p.1).collect()) / (bottom - top);
    (across, up)
}
