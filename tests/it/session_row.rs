//! A log row: the number formatting (the fast fixed point against the formatter), the cells of rows
//! with and without a fit, the filter's and the reception times' columns, timestamps, and the
//! correction of the readings.

/// `src/session/reading.rs`, unit by unit.
mod reading {
    use cablescope::model::Profile;
    use cablescope::session::reading::*;

    fn profile_with(gain: f64, offset_mm: f64, counts: Option<f64>) -> Profile {
        let mut p = Profile::default_builtin();
        p.sensing[1].gain = gain;
        p.sensing[1].offset_mm = offset_mm;
        p.sensing[1].counts_per_mm = counts;
        p
    }

    #[test]
    fn correction_follows_counts_and_inverts() {
        let u = Units::for_profile(&profile_with(1.25, 0.5, Some(-400.0)));
        assert!(u.corrects());
        // -400 counts/mm: 1000 counts is -2.5 mm as received, corrected (-2.5 - 0.5) / 1.25.
        let d = u.displacements(&[1.0, 1000.0, 2.0]);
        assert_eq!(d, vec![1.0, -2.4, 2.0]);
        assert_eq!(u.to_mm(&[1.0, 1000.0, 2.0]), vec![1.0, -2.5, 2.0]);
        assert_eq!(u.from_mm(&d), vec![1.0, 1000.0, 2.0]);
        let replayed = u.without_counts();
        assert_eq!(
            replayed.displacements(&[0.0, -2.5, 0.0]),
            vec![0.0, -2.4, 0.0]
        );
        assert!(!Units::for_profile(&Profile::default_builtin()).corrects());
    }
}

/// `src/session/row.rs`, unit by unit.
mod row {
    use cablescope::estimate::Filtered;
    use cablescope::session::row::*;
    use time::OffsetDateTime;

    #[test]
    fn fast_fixed_point_writes_what_the_formatter_writes() {
        // Random magnitudes over 1e-12..1e12 at every supported precision, values next to the
        // rounding half (k + 0.5 at the precision, and one ulp either side), ties, zeros.
        let exact = |x: f64, d: usize| {
            let mut s = String::new();
            push_formatted(&mut s, x, d);
            s
        };
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut values = vec![0.0, -0.0, 0.5, -0.5, 1.5, 2.5, 0.125, -0.125, 1e-300, -1e-9];
        for _ in 0..200_000 {
            let m = 10f64.powf(next() * 24.0 - 12.0);
            values.push(if next() < 0.5 { -m } else { m });
        }
        for scale in POW10 {
            for k in [0.0, 1.0, 7.0, 123.0, 98765.0] {
                let half = (k + 0.5) / scale;
                values.extend([half, half.next_up(), half.next_down(), -half]);
            }
        }
        let mut fast = 0;
        for &x in &values {
            for d in 0..=9 {
                let mut s = String::new();
                if push_fixed(&mut s, x, d) {
                    fast += 1;
                    assert_eq!(s, exact(x, d), "{x:e} at {d} decimals");
                } else {
                    assert!(s.is_empty());
                }
            }
        }
        // The fast path is the usual one.
        assert!(
            fast > values.len() * 10 * 9 / 10,
            "fast path taken {fast} times"
        );
    }

    fn number(x: f64, decimals: usize) -> String {
        let mut c = Cells::new();
        c.push("before");
        c.number(x, decimals);
        c.push("after");
        assert_eq!(
            (c.get(0), c.get(2), c.len()),
            (Some("before"), Some("after"), 3)
        );
        c.get(1).unwrap().to_string()
    }

    #[test]
    fn numbers_are_never_nan_or_negative_zero() {
        assert_eq!(number(f64::NAN, 6), "");
        assert_eq!(number(f64::INFINITY, 6), "");
        assert_eq!(number(-1e-9, 6), "0.000000");
        assert_eq!(number(-0.0, 3), "0.000");
        assert_eq!(number(-4.48, 6), "-4.480000");
        assert_eq!(number(9.17, 6), "9.170000");
    }

    fn meta() -> RowMeta {
        RowMeta {
            timestamp: OffsetDateTime::from_unix_timestamp(1_740_837_909).unwrap(),
            elapsed_s: 1.5,
            device_t_s: None,
            slack_mode: SlackMode::Auto,
            source: "keyboard".into(),
            profile: "single-3".into(),
            note: String::new(),
            measured_mm: vec![9.17, -4.48, -4.34],
            applied_n: vec![Some(5.0), None, None],
            model_error_mm: vec![0.23; 3],
        }
    }

    fn columns() -> Columns {
        Columns::sensing_only(3, 3, 2)
    }

    #[test]
    fn rows_without_a_fit_leave_the_result_cells_empty() {
        let header = columns().header();
        let failed = LogRow {
            meta: meta(),
            status: "failed".into(),
            reason: "no slack choice gave a fit".into(),
            values: None,
            solve_us: Some(812),
            filtered: None,
            received_s: Vec::new(),
        };
        let cells = failed.record(&columns()).unwrap();
        assert_eq!(cells.len(), header.len());
        let cell = |name: &str| &cells[header.iter().position(|h| h == name).unwrap()];
        assert_eq!(cell("timestamp"), "2025-03-01T14:05:09.000Z");
        assert_eq!(cell("d2"), "-4.480000");
        assert_eq!(cell("applied_T1"), "5.000000");
        assert_eq!(cell("status"), "failed");
        assert_eq!(cell("reason"), "no slack choice gave a fit");
        assert_eq!(cell("slack_mode"), "auto");
        assert_eq!(cell("device_t_s"), "");
        for name in [
            "T1",
            "T3",
            "slack",
            "rms_mm",
            "T1_sd",
            "chi2",
            "dof",
            "p_value",
            "tip_x_sd_mm",
            "tip_z_mm",
            "bend_deg_2",
            "twist_deg_1",
        ] {
            assert_eq!(cell(name), "", "{name}");
        }
        assert_eq!(cell("solve_us"), "812");

        let skipped = LogRow::not_estimated(meta(), "estimator behind");
        let cells = skipped.record(&columns()).unwrap();
        assert_eq!(cells[header.len() - 1], "");
        assert!(cells.contains(&"not estimated".to_string()));
        assert!(cells.contains(&"estimator behind".to_string()));
    }

    #[test]
    fn nan_results_are_empty_cells_and_wrong_lengths_are_refused() {
        let header = columns().header();
        let mut row = LogRow {
            meta: meta(),
            status: "converged".into(),
            reason: String::new(),
            values: Some(RowValues {
                tensions_n: vec![4.973095, 0.0, f64::NAN],
                slack: vec![2, 5],
                pinned: vec![3],
                rms_mm: 0.061042,
                tensions_sd_n: vec![Some(0.031), None, Some(f64::NAN)],
                chi2: 2.71234,
                dof: 1,
                p_value: Some(0.0762),
                tip_mm: [113.9, f64::NAN, 198.1],
                tip_sd_mm: [0.12, 0.5, f64::NAN],
                bend_deg: vec![6.9, 7.3],
                plane_deg: vec![-0.6, -0.5],
                twist_deg: vec![0.0, 0.0],
            }),
            solve_us: Some(2753),
            filtered: None,
            received_s: Vec::new(),
        };
        let cells = row.record(&columns()).unwrap();
        assert!(
            cells
                .iter()
                .all(|c| !c.contains("NaN") && !c.contains("inf"))
        );
        let cell = |name: &str| cells[header.iter().position(|h| h == name).unwrap()].clone();
        assert_eq!(cell("T1"), "4.973095");
        assert_eq!(cell("T3"), "");
        assert_eq!(cell("slack"), "2;5");
        assert_eq!(cell("pinned"), "3");
        assert_eq!(cell("model_error_mm"), "0.2300");
        row.meta.model_error_mm = vec![0.1, 0.25, 0.1];
        assert_eq!(
            row.record(&columns()).unwrap()
                [header.iter().position(|h| h == "model_error_mm").unwrap()],
            "0.1000;0.2500;0.1000"
        );
        assert_eq!(cell("tip_y_mm"), "");
        assert_eq!(cell("T1_sd"), "0.031000");
        assert_eq!(cell("T2_sd"), "");
        assert_eq!(cell("T3_sd"), "");
        assert_eq!(cell("chi2"), "2.7123");
        assert_eq!(cell("dof"), "1");
        assert_eq!(cell("p_value"), "7.6200e-2");
        assert_eq!(cell("tip_x_sd_mm"), "0.120000");
        assert_eq!(cell("tip_z_sd_mm"), "");
        row.meta.measured_mm.pop();
        assert!(matches!(row.record(&columns()), Err(LogError::Columns(_))));
    }

    #[test]
    fn timestamps_are_rfc3339_utc() {
        let t = OffsetDateTime::from_unix_timestamp_nanos(1_740_837_909_250_000_000).unwrap();
        assert_eq!(timestamp_rfc3339(t), "2025-03-01T14:05:09.250Z");
        assert_eq!(session_stem(t), "session-20250301-140509");
    }

    #[test]
    fn the_filter_columns_follow_the_tensions_and_name_restarts_one_based() {
        let filtered = columns().with_filter(true);
        let header = filtered.header();
        let at = |name: &str| header.iter().position(|h| h == name).unwrap();
        assert_eq!(at("Tf1"), at("T3_sd") + 1);
        assert_eq!(at("Tf1_sd"), at("Tf3") + 1);
        assert_eq!(at("filter_restart"), at("Tf3_sd") + 1);
        assert_eq!(at("applied_T1"), at("filter_restart") + 1);
        assert!(!columns().header().iter().any(|h| is_filter_column(h)));
        let mut row = LogRow::not_estimated(meta(), "behind");
        let cells = row.record(&filtered).unwrap();
        assert_eq!(cells.len(), header.len());
        assert_eq!(cells[at("Tf1")], "");
        assert_eq!(cells[at("filter_restart")], "");
        row.filtered = Some(Filtered {
            tensions_n: vec![2.5, 0.0, 1.25],
            sd_n: vec![Some(0.012), None, Some(0.5)],
            restarted: vec![0, 2],
        });
        let cells = row.record(&filtered).unwrap();
        assert_eq!(cells[at("Tf1")], "2.500000");
        assert_eq!(cells[at("Tf2_sd")], "");
        assert_eq!(cells[at("Tf3_sd")], "0.500000");
        assert_eq!(cells[at("filter_restart")], "1;3");
        // Without the filter's columns the row keeps the log's own.
        assert_eq!(
            row.record(&columns()).unwrap().len(),
            columns().header().len()
        );
    }

    #[test]
    fn each_readings_reception_time_follows_the_readings_when_asked_for() {
        let plain = columns().header();
        assert!(!plain.iter().any(|h| is_reception_column(h)));
        let received = columns().with_received(true);
        let header = received.header();
        let at = |name: &str| header.iter().position(|h| h == name).unwrap();
        assert_eq!(
            header[at("d3") + 1..at("T1")],
            ["t_d1_s", "t_d2_s", "t_d3_s"]
        );
        let mut row = LogRow::not_estimated(meta(), "no reading of d2");
        row.received_s = vec![Some(1.25), None, Some(1.2504)];
        let cells = row.record(&received).unwrap();
        assert_eq!(cells.len(), header.len());
        assert_eq!(
            [
                &cells[at("t_d1_s")],
                &cells[at("t_d2_s")],
                &cells[at("t_d3_s")]
            ],
            ["1.250", "", "1.250"]
        );
        // A row of one line in such a log leaves them empty; the wrong count is refused.
        row.received_s.clear();
        assert_eq!(row.record(&received).unwrap()[at("t_d1_s")], "");
        row.received_s = vec![Some(1.0)];
        assert!(matches!(row.record(&received), Err(LogError::Columns(_))));
        assert_eq!(row.record(&columns()).unwrap().len(), plain.len());
        for name in ["t_d1_s", "t_a12_s", "t_f2_s", "t_px_s"] {
            assert!(is_reception_column(name), "{name}");
        }
        for name in ["t_s", "t_d_s", "t_dx_s", "tip_x_mm", "t_tip_s", "t_d1"] {
            assert!(!is_reception_column(name), "{name}");
        }
    }

    #[test]
    fn filter_columns_are_known_by_name() {
        for name in ["Tf1", "Tf12", "Tf3_sd", "filter_restart"] {
            assert!(is_filter_column(name), "{name}");
        }
        for name in ["Tf", "Tf_sd", "Tfx", "T1", "T1_sd", "Tf1_sdx", "tf1"] {
            assert!(!is_filter_column(name), "{name}");
        }
    }
}
