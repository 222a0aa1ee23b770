//! `cablescope plot`: the figures read back with an XML parser (panels, series, axis labels
//! with units, note markers, a tension step at its time), a PNG's size and content, and the
//! app's summary function.

use crate::support::plot::*;
use crate::support::{TempDir, run_cli};

fn sweep(n: usize, dt: f64) -> Vec<Row> {
    (0..n).map(|i| Row::at(i as f64 * dt)).collect()
}

fn read(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn the_summary_has_five_panels_with_their_series_units_and_note_markers() {
    let dir = TempDir::new("plot-summary");
    let mut rows = sweep(400, 0.05);
    rows[50].note = "load 1 N".into();
    rows[51].note = "touching the previous note".into();
    rows[300].note = "unload, cable 2".into();
    rows[120].status = "poor fit: rms 0.2 mm > 3 x noise".into();
    rows[200] = Row::failed(rows[200].t);
    let log = write_log(dir.path(), "run.csv", &log_text(&rows, ALL));
    let (code, out, err) = run_cli(&["plot", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let summary = dir.path().join("run.session.svg");
    assert!(
        out.lines().any(|l| l == summary.display().to_string()),
        "{out}"
    );
    for panel in ["tensions", "applied", "fit", "tip", "displacements"] {
        assert!(
            dir.path().join(format!("run.{panel}.svg")).is_file(),
            "{panel}"
        );
    }
    let text = read(&summary);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("width"), Some("210mm"));
    assert_eq!(root.attribute("height"), Some("297mm"));
    let panels: Vec<&str> = groups(doc.root(), "panel")
        .iter()
        .filter_map(|g| g.attribute("data-name"))
        .collect();
    assert_eq!(
        panels,
        ["tensions", "applied", "fit", "tip", "displacements"]
    );

    let title = texts(groups(doc.root(), "title")[0]).join(" | ");
    assert!(
        title.contains("run.csv") && title.contains("profile single-3"),
        "{title}"
    );
    assert!(title.contains("400 rows"), "{title}");
    assert!(title.contains("0–19.95 s (19.95 s)"), "{title}");
    assert!(
        title.contains("converged 398 · poor fit 1 · failed 1"),
        "{title}"
    );

    let tensions = panel(&doc, "tensions");
    assert_eq!(
        series_names(tensions),
        ["T1", "applied_T1", "T2", "applied_T2", "T3", "applied_T3"]
    );
    assert_eq!(groups(tensions, "band").len(), 3);
    let notes = groups(tensions, "note");
    assert_eq!(notes.len(), 3, "one marker per note");
    let tips: Vec<&str> = notes
        .iter()
        .map(|n| {
            n.children()
                .find(|c| c.has_tag_name("title"))
                .unwrap()
                .text()
                .unwrap()
        })
        .collect();
    assert_eq!(
        tips,
        ["load 1 N", "touching the previous note", "unload, cable 2"]
    );
    assert_eq!(groups(tensions, "poor-fit").len(), 1);
    assert_eq!(groups(tensions, "failed").len(), 1);
    let t = texts(tensions);
    for label in [
        "elapsed time [s]",
        "tension [N]",
        "T1 estimated",
        "T1 applied",
        "±1σ",
    ] {
        assert!(t.iter().any(|x| x == label), "{label} in {t:?}");
    }

    let applied = panel(&doc, "applied");
    assert_eq!(series_names(applied), ["T1", "T2", "T3"]);
    let t = texts(applied);
    for label in ["applied tension [N]", "estimated tension [N]"] {
        assert!(t.iter().any(|x| x == label), "{label} in {t:?}");
    }
    let fit = panel(&doc, "fit");
    assert_eq!(series_names(fit), ["rms_mm", "chi2_dof"]);
    let t = texts(fit);
    for label in ["RMS residual [mm]", "χ²/dof", "noise 0.02 mm"] {
        assert!(t.iter().any(|x| x == label), "{label} in {t:?}");
    }
    let tip = panel(&doc, "tip");
    assert_eq!(series_names(tip), ["tip x-z", "tip y-z", "tip x-y"]);
    assert_eq!(groups(tip, "rest-tip").len(), 3);
    let t = texts(tip);
    for label in ["x [mm]", "y [mm]", "z [mm]", "rest shape's tip"] {
        assert!(t.iter().any(|x| x == label), "{label} in {t:?}");
    }
    let disp = panel(&doc, "displacements");
    assert_eq!(series_names(disp), ["d1", "d2", "d3"]);
    assert!(texts(disp).iter().any(|x| x == "displacement [mm]"));
}

/// Data value and drawing x of the x-axis tick labels of a plot's panel.
fn x_ticks(panel: roxmltree::Node) -> Vec<(f64, f64)> {
    let axes = groups(panel, "axes")[0];
    let bottom = axes
        .descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("middle"))
        .filter_map(|n| {
            let v = n.text()?.trim().parse::<f64>().ok()?;
            let x = n.attribute("x")?.parse::<f64>().ok()?;
            let y = n.attribute("y")?.parse::<f64>().ok()?;
            Some((v, x, y))
        })
        .collect::<Vec<_>>();
    let lowest = bottom.iter().map(|t| t.2).fold(f64::MIN, f64::max);
    bottom
        .into_iter()
        .filter(|t| t.2 == lowest)
        .map(|t| (t.0, t.1))
        .collect()
}

#[test]
fn a_tension_step_is_drawn_at_its_time_on_the_axis() {
    let dir = TempDir::new("plot-step");
    // T1 steps from 1 N to 3 N at t = 6.2 s in a 20 s log sampled at 100 Hz.
    let rows: Vec<Row> = (0..2001)
        .map(|i| {
            let t = i as f64 * 0.01;
            let t1 = if t < 6.2 - 1e-9 { 1.0 } else { 3.0 };
            Row {
                tension: Some([t1, 0.5, 0.0]),
                applied: Some([t1, 0.5, 0.0]),
                ..Row::at(t)
            }
        })
        .collect();
    let log = write_log(dir.path(), "step.csv", &log_text(&rows, OLD));
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = read(&dir.path().join("step.tensions.svg"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let tensions = panel(&doc, "tensions");

    // The drawing x of t = 6.2 s from two tick labels of the axis.
    let ticks = x_ticks(tensions);
    assert!(ticks.len() >= 4, "{ticks:?}");
    let (a, b) = (ticks[0], ticks[ticks.len() - 1]);
    let expected = a.1 + (6.2 - a.0) / (b.0 - a.0) * (b.1 - a.1);

    let t1 = groups(tensions, "series")
        .into_iter()
        .find(|g| g.attribute("data-name") == Some("T1"))
        .unwrap();
    let pts = polyline_points(t1);
    let (k, jump) = pts
        .windows(2)
        .enumerate()
        .map(|(k, w)| (k, (w[1].1 - w[0].1).abs()))
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap();
    assert!(jump > 100.0, "a step of 2 N is tall: {jump}");
    let x = pts[k + 1].0;
    assert!(
        (x - expected).abs() <= 2.0,
        "the step is at x = {x}, t = 6.2 s is at {expected}"
    );
    // Up means a smaller y in SVG: the tension rises.
    assert!(pts[k + 1].1 < pts[k].1);
    // No band without T*_sd, no chi2 plot without chi2/dof.
    assert!(groups(tensions, "band").is_empty());
    let fit = read(&dir.path().join("step.fit.svg"));
    let fit = roxmltree::Document::parse(&fit).unwrap();
    assert_eq!(series_names(panel(&fit, "fit")), ["rms_mm"]);
}

#[test]
fn the_scatter_legend_states_errors_over_every_row() {
    let dir = TempDir::new("plot-errors");
    // |estimated - applied| of T1 = 0.02 k N for k = 1..=100: mean 1.01, p95 1.90, max 2.00.
    let rows: Vec<Row> = (1..=100)
        .map(|k| {
            let applied = 2.0;
            let e = 0.02 * k as f64 * if k % 2 == 0 { 1.0 } else { -1.0 };
            Row {
                tension: Some([applied + e, 1.0, 0.0]),
                applied: Some([applied, 1.0, 0.0]),
                ..Row::at(k as f64 * 0.1)
            }
        })
        .collect();
    let log = write_log(dir.path(), "err.csv", &log_text(&rows, OLD));
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap(), "--cables", "1,3"]);
    assert_eq!(code, 0, "{err}");
    let text = read(&dir.path().join("err.applied.svg"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let applied = panel(&doc, "applied");
    assert_eq!(series_names(applied), ["T1", "T3"], "--cables 1,3");
    let t = texts(groups(applied, "legend")[0]);
    assert!(t.contains(&"T1 mean 1.010 N".to_string()), "{t:?}");
    assert!(t.contains(&"p95 1.900 max 2.000".to_string()), "{t:?}");
    assert!(t.contains(&"T3 mean 0.000 N".to_string()), "{t:?}");
    let tensions = read(&dir.path().join("err.tensions.svg"));
    let tensions = roxmltree::Document::parse(&tensions).unwrap();
    assert_eq!(
        series_names(panel(&tensions, "tensions")),
        ["T1", "applied_T1", "T3", "applied_T3"]
    );
}

#[test]
fn the_tip_projections_have_equal_axes() {
    let dir = TempDir::new("plot-tip");
    let log = write_log(dir.path(), "tip.csv", &log_text(&sweep(200, 0.1), ALL));
    let out = dir.path().join("figs");
    plot_to(&log, &out);
    let text = read(&out.join("tip.tip.svg"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let plots = groups(panel(&doc, "tip"), "plot");
    assert_eq!(plots.len(), 3);
    for p in plots {
        let (x, y) = (pair(p, "data-x"), pair(p, "data-y"));
        let (px, py) = plot_pixels(p);
        let sx = (x.1 - x.0) / (px.1 - px.0);
        let sy = (y.1 - y.0) / (py.0 - py.1);
        assert!(
            (sx / sy - 1.0).abs() < 0.01,
            "{}: {sx} mm per unit across, {sy} up",
            p.attribute("data-name").unwrap()
        );
    }
}

#[test]
fn a_png_summary_is_an_a4_page_at_150_dpi_and_not_blank() {
    let dir = TempDir::new("plot-png");
    let log = write_log(dir.path(), "p.csv", &log_text(&sweep(300, 0.05), ALL));
    let png = dir.path().join("page.png");
    let out = plot_to(&log, &png);
    assert_eq!(out.trim(), png.display().to_string(), "only the summary");
    let bytes = std::fs::read(&png).unwrap();
    let pixmap = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
    assert_eq!((pixmap.width(), pixmap.height()), (1240, 1754));
    let px = pixmap.pixels();
    let ink = px
        .iter()
        .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
        .count();
    assert!(ink > px.len() / 50, "{ink} dark pixels of {}", px.len());
    // The cable colours are there (T1 green: #2e9e44).
    assert!(
        px.iter()
            .any(|p| p.red() < 80 && p.green() > 130 && p.blue() < 90)
    );
    // Text: the title's dark grey appears in the top margin band.
    let w = pixmap.width() as usize;
    let title_band = &px[w * 70..w * 110];
    assert!(
        title_band
            .iter()
            .any(|p| p.red() < 100 && p.green() < 100 && p.blue() < 100)
    );
    assert_eq!(dir.files(), ["p.csv", "p.profile.toml", "page.png"]);
}

#[test]
fn the_apps_summary_is_written_next_to_the_log_and_replaced_only_when_asked() {
    let dir = TempDir::new("plot-app");
    let log = write_log(dir.path(), "s.csv", &log_text(&sweep(50, 0.1), ALL));
    let path = cablescope::plot::write_summary(&log, None, false).unwrap();
    assert_eq!(path, dir.path().join("s.session.svg"));
    let first = read(&path);
    assert!(roxmltree::Document::parse(&first).is_ok());
    let again = cablescope::plot::write_summary(&log, None, false).unwrap_err();
    assert!(again.to_string().contains("exists"), "{again}");
    assert_eq!(
        cablescope::plot::write_summary(&log, None, true).unwrap(),
        path
    );
    assert_eq!(dir.files(), ["s.csv", "s.profile.toml", "s.session.svg"]);
}

#[test]
fn the_fit_panel_shows_the_noise_the_profile_declares() {
    let dir = TempDir::new("plot-noise");
    let log = write_log(dir.path(), "n.csv", &log_text(&sweep(40, 0.1), ALL));
    let beside = cablescope::session::profile_beside(&log);
    let mut profile = cablescope::model::Profile::builtin("single-3").unwrap();
    profile.measurement.noise_mm = 0.05;
    std::fs::write(&beside, profile.to_toml_string()).unwrap();
    let (code, _, err) = run_cli(&["plot", log.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = read(&dir.path().join("n.fit.svg"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let fit = panel(&doc, "fit");
    let reference = groups(fit, "noise")[0];
    assert_eq!(reference.attribute("data-value"), Some("0.05"));
    // The line is drawn at 0.05 mm on the RMS axis.
    let plot = groups(fit, "plot")[0];
    let nums = |name: &str| -> Vec<f64> {
        plot.attribute(name)
            .unwrap()
            .split(' ')
            .map(|s| s.parse().unwrap())
            .collect()
    };
    let (y, py) = (nums("data-y"), nums("data-py"));
    let expected = py[0] + (0.05 - y[0]) / (y[1] - y[0]) * (py[1] - py[0]);
    let drawn = polyline_points(reference)[0].1;
    assert!((drawn - expected).abs() <= 1.0, "{drawn} vs {expected}");
    assert!(texts(fit).iter().any(|t| t == "noise 0.05 mm"));
}
