//! The summary figure's pieces: the SVG canvas's numbers and escapes, the colours, tick labels,
//! legends, note labels, the applied tensions' steps, the tip plot's scales, the decimation of long
//! lines and the error statistics.

/// `src/plot/canvas.rs`, unit by unit.
mod canvas {
    use cablescope::plot::canvas::*;

    #[test]
    fn numbers_are_short_and_text_is_escaped() {
        assert_eq!(num(3.0), "3");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(1.0 / 3.0), "0.33");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(escape("line\nbreak"), "line break");
    }
}

/// `src/plot/style.rs`, unit by unit.
mod style {
    use cablescope::plot::style::*;

    #[test]
    fn the_time_ramp_runs_from_purple_to_yellow() {
        assert_eq!(hex(time_color(0.0)), "#440154");
        assert_eq!(hex(time_color(1.0)), "#fde725");
        assert_eq!(hex(time_color(f64::NAN)), "#440154");
        assert_eq!(cable_color(6), cable_color(0));
    }
}

/// `src/plot/decimate.rs`, unit by unit.
mod decimate {
    use cablescope::plot::decimate::*;

    #[test]
    fn a_line_keeps_steps_and_spikes_in_few_points() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / n as f64 * 10.0).collect();
        let mut y: Vec<f64> = x.iter().map(|&t| if t < 5.0 { 1.0 } else { 3.0 }).collect();
        y[12_345] = 9.0;
        let segs = line(&x, &y, (0.0, 10.0), 500);
        assert_eq!(segs.len(), 1);
        let pts = &segs[0];
        assert!(pts.len() <= 4 * 500, "{}", pts.len());
        assert!(pts.iter().any(|p| p.1 == 9.0), "the spike is kept");
        // The step: the last point at 1 and the first at 3 are one row apart.
        let k = pts.iter().position(|p| p.1 == 3.0).unwrap();
        assert!((pts[k].0 - 5.0).abs() < 1e-3 && (pts[k - 1].0 - 5.0).abs() < 1e-3);
        assert_eq!(pts.first().unwrap().0, 0.0);
        assert_eq!(pts.last().unwrap().0, x[n - 1]);
    }

    #[test]
    fn a_line_breaks_at_wide_gaps_only() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let mut y = vec![1.0; 100];
        y[10] = f64::NAN; // narrower than a column: joined
        for v in &mut y[40..60] {
            *v = f64::NAN; // wider: a break
        }
        let segs = line(&x, &y, (0.0, 99.0), 25);
        assert_eq!(segs.len(), 2);
    }

    #[test]
    fn scatter_keeps_one_point_per_cell_and_path_keeps_the_ends() {
        let x = vec![0.0, 0.001, 0.5, 1.0];
        let y = vec![0.0, 0.001, 0.5, 1.0];
        assert_eq!(scatter(&x, &y, (0.0, 1.0), (0.0, 1.0), 10).len(), 3);
        let a: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-4).collect();
        let kept = path(&a, &a, 0.01);
        assert_eq!(kept.first(), Some(&0));
        assert_eq!(kept.last(), Some(&999));
        assert!(kept.len() < 20);
    }

    #[test]
    fn a_band_outlines_the_lowest_and_highest_per_column() {
        let x = vec![0.0, 1.0, 2.0, 3.0];
        let lo = vec![0.0, -1.0, 0.0, 0.0];
        let hi = vec![1.0, 1.0, 2.0, 1.0];
        let outline = &band(&x, &lo, &hi, (0.0, 4.0), 2)[0];
        let top = outline.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let bottom = outline.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!((bottom, top), (-1.0, 2.0));
    }
}

/// `src/plot/stats.rs`, unit by unit.
mod stats {
    use cablescope::plot::data::{SessionData, Status};
    use cablescope::plot::stats::*;

    fn data(est: &[f64], applied: &[f64]) -> SessionData {
        SessionData {
            t: (0..est.len()).map(|i| i as f64).collect(),
            tension: vec![est.to_vec()],
            applied: Some(vec![applied.to_vec()]),
            status: vec![Status::Converged; est.len()],
            ..SessionData::default()
        }
    }

    #[test]
    fn errors_are_mean_nearest_rank_p95_and_max_of_absolute_errors() {
        // Errors 1..=20 (alternating sign): mean 10.5, p95 = 19 (rank 19 of 20), max 20.
        let applied = vec![0.0; 20];
        let est: Vec<f64> = (1..=20)
            .map(|k| if k % 2 == 0 { k as f64 } else { -(k as f64) })
            .collect();
        let e = cable_errors(&data(&est, &applied), 0).unwrap();
        assert_eq!(e.rows, 20);
        assert!((e.mean_abs - 10.5).abs() < 1e-12);
        assert_eq!(e.p95_abs, 19.0);
        assert_eq!(e.max_abs, 20.0);
    }

    #[test]
    fn rows_without_a_fit_or_applied_tension_are_left_out() {
        let mut d = data(&[1.0, 5.0, f64::NAN], &[1.5, f64::NAN, 0.0]);
        d.status[2] = Status::Failed;
        let e = cable_errors(&d, 0).unwrap();
        assert_eq!((e.rows, e.max_abs), (1, 0.5));
        d.status[0] = Status::Failed;
        assert_eq!(cable_errors(&d, 0), None);
    }
}

/// `src/plot/panels/mod.rs`, unit by unit.
mod panels {
    use cablescope::plot::panels::*;

    #[test]
    fn tick_labels_have_no_float_noise() {
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(2.0), "2");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(-1e-12), "0");
        assert_eq!(tick_label(226.5), "226.5");
    }

    #[test]
    fn tick_labels_are_measured_at_the_axis_resolution() {
        assert_eq!(label_chars((-25.0, 70.0)), 3);
        assert_eq!(label_chars((0.0, 0.06)), 4);
        assert_eq!(label_chars((0.0, 1000.0)), 4);
    }

    #[test]
    fn a_tall_legend_closes_up_to_fit() {
        let entries: Vec<Entry> = (0..13).map(|_| Entry::new(Swatch::None, "T1")).collect();
        assert_eq!(spacing(&entries, 2000), (47, 15));
        let (h, gap) = spacing(&entries, 13 * 47 + 24);
        assert_eq!((h, gap), (47, 2));
        assert_eq!(spacing(&entries, 13 * 40), (40, 0));
        assert_eq!(spacing(&entries, 100), (39, 0), "never below 1.1 em");
    }

    #[test]
    fn padding_gives_a_single_value_a_span() {
        assert_eq!(padded(Some((0.0, 10.0)), 0.05), (-0.5, 10.5));
        assert_eq!(padded(Some((2.0, 2.0)), 0.05), (1.8, 2.2));
        assert_eq!(padded(Some((0.0, 0.0)), 0.05), (-1.0, 1.0));
        assert_eq!(padded(None, 0.0), (0.0, 1.0));
    }
}

/// `src/plot/panels/notes.rs`, unit by unit.
mod notes {
    use cablescope::plot::panels::notes::*;
    use cablescope::plot::style::{self};

    #[test]
    fn labels_that_would_touch_go_to_the_next_row_and_the_fourth_is_left_out() {
        let m = [(100.0, "load"), (110.0, "b"), (120.0, "c"), (130.0, "d")];
        let placed = layout(&m, 2000.0);
        let rows: Vec<usize> = placed.iter().map(|p| p.row).collect();
        assert_eq!(rows, [0, 1, 2]);
        // Far apart they share the top row; at the right edge a label is left of its marker.
        let placed = layout(&[(100.0, "a"), (900.0, "b"), (1990.0, "edge")], 2000.0);
        assert!(placed.iter().all(|p| p.row == 0));
        assert!(placed[2].left + style::text_width("edge", style::LABEL_PT) <= 1990.0);
        assert_eq!(cut(&"x".repeat(40)).chars().count(), MAX_CHARS);
    }
}

/// `src/plot/panels/tensions.rs`, unit by unit.
mod tensions {
    use cablescope::plot::panels::tensions::*;

    #[test]
    fn applied_tensions_become_steps_at_the_row_that_changes() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let a = [1.0, 1.0, 3.0, f64::NAN];
        let (xs, ys) = steps(&t, &a);
        assert_eq!(xs, vec![0.0, 1.0, 2.0, 2.0, 3.0]);
        assert_eq!(&ys[..4], &[1.0, 1.0, 1.0, 3.0]);
        assert!(ys[4].is_nan());
    }
}

/// `src/plot/panels/tip.rs`, unit by unit.
mod tip {
    use cablescope::plot::panels::tip::*;

    #[test]
    fn equal_ranges_give_both_axes_one_scale() {
        let (a, b) = equal_ranges((0.0, 10.0), (100.0, 101.0), 500.0, 400.0);
        let sa = (a.1 - a.0) / 500.0;
        let sb = (b.1 - b.0) / 400.0;
        assert!((sa - sb).abs() < 1e-12);
        assert!(a.0 <= 0.0 && a.1 >= 10.0 && b.0 <= 100.0 && b.1 >= 101.0);
        assert!((b.0 + b.1) / 2.0 - 100.5 < 1e-12);
    }

    #[test]
    fn a_fitted_plot_takes_the_paths_shape_with_one_scale() {
        // 40 mm across, 20 up in a 370 x 570 space: 370 x 185, nothing widened.
        let ((w, h), a, b) = fitted_plot((0.0, 40.0), (0.0, 20.0), 370.0, 570.0);
        assert_eq!((w, h), (370.0, 185.0));
        assert!((a.1 - a.0 - 40.0).abs() < 1e-9 && (b.1 - b.0 - 20.0).abs() < 1e-9);
        // A flat path gets the least height, its range widened at the same scale.
        let ((w, h), a, b) = fitted_plot((0.0, 40.0), (0.0, 1.0), 370.0, 570.0);
        assert_eq!((w, h), (370.0, MIN_SIDE));
        assert!(((a.1 - a.0) / w - (b.1 - b.0) / h).abs() < 1e-12);
    }
}
