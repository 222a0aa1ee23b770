//! The app's panes and overlays piece by piece: their bars, titles, columns, ticks and numbers
//! at the widths they are given, the side view's planes, and the prompts' parsing and keys.

/// `src/tui/components/actuating.rs`, unit by unit.
mod actuating {
    use cablescope::tui::components::actuating::*;
    use cablescope::tui::view::Glyphs;

    #[test]
    fn the_sd_takes_the_bar_s_room_and_is_dropped_before_it_is_cut() {
        assert_eq!(sd_and_bar(Some(0.0312), 20), ("+- 0.031 ".to_string(), 11));
        assert_eq!(sd_and_bar(Some(0.0312), 9), ("+- 0.031 ".to_string(), 0));
        assert_eq!(sd_and_bar(Some(0.0312), 8), ("+- 0.031".to_string(), 0));
        assert_eq!(sd_and_bar(Some(0.0312), 7), (String::new(), 7));
        assert_eq!(sd_and_bar(None, 12), (String::new(), 12));
        assert_eq!(sd_and_bar(Some(123.456), 20), ("+- 123.5 ".to_string(), 11));
    }

    #[test]
    fn a_filtered_title_is_shortened_before_the_scale_goes_and_never_cut() {
        assert_eq!(heading(false, 30, 12), ("Actuating cables (N)", true));
        assert_eq!(
            heading(true, 60, 12),
            ("Actuating cables (N) · filtered", true)
        );
        assert_eq!(
            heading(true, 40, 12),
            ("Actuating cables (N) · filtered", false)
        );
        assert_eq!(heading(true, 32, 12), ("Actuating (N) · filtered", false));
        assert_eq!(heading(true, 20, 12), ("filtered (N)", false));
    }

    #[test]
    fn bars_fill_their_width() {
        assert_eq!(bar(0.5, 4, Glyphs::Ascii), "##  ");
        assert_eq!(bar(1.0, 3, Glyphs::Braille), "███");
        // Above full scale: full, with the overflow mark, never rescaled.
        assert_eq!(bar(1.5, 3, Glyphs::Braille), "██▶");
        assert_eq!(bar(1.01, 4, Glyphs::Ascii), "###>");
        assert_eq!(bar(0.0625, 2, Glyphs::Braille), "▏ ");
        assert_eq!(bar(f64::NAN, 2, Glyphs::Ascii), "  ");
    }
}

/// `src/tui/components/cables.rs`, unit by unit.
mod cables {
    use cablescope::tui::components::cables::*;

    #[test]
    fn numbers_fit_their_columns() {
        assert_eq!(fit_number(Some(5.01234), 6, false), "5.012");
        assert_eq!(fit_number(Some(123.456), 6, false), "123.46");
        assert_eq!(fit_number(Some(0.0123), 6, true), "+0.012");
        assert_eq!(fit_number(Some(-12.3456), 6, true), "-12.35");
        assert_eq!(fit_number(Some(f64::NAN), 6, false), "-");
        assert_eq!(fit_number(None, 6, false), "");
        assert_eq!(fit_number(Some(1e9), 6, false), "######");
        assert_eq!(fit_number(Some(-0.0004), 6, true), "0.000");
        assert_eq!(fixed(-0.004, 2, false), "0.00");
    }
}

/// `src/tui/components/disks.rs`, unit by unit.
mod disks {
    use cablescope::tui::components::disks::*;

    #[test]
    fn columns_are_dropped_whole_in_order() {
        assert_eq!(columns(41, 1).len(), 6);
        let names = |w| -> Vec<&str> { columns(w, 1).iter().map(|&k| COLUMNS[k].0).collect() };
        assert_eq!(names(35), ["bend", "plane", "x", "y", "z"]);
        assert_eq!(names(30), ["bend", "plane", "x", "z"]);
        assert_eq!(names(10), ["bend"]);
    }

    #[test]
    fn wide_panes_share_their_room_among_the_columns() {
        let all: Vec<usize> = (0..COLUMNS.len()).collect();
        assert_eq!(grown_widths(&all, 41, 1), [1, 5, 6, 5, 6, 6, 6]);
        // 14 more: two each, the last two columns one more.
        assert_eq!(grown_widths(&all, 55, 1), [1, 7, 8, 7, 8, 9, 9]);
        let used = |w: &[u16]| w.iter().map(|&x| usize::from(x)).sum::<usize>() + w.len() - 1;
        assert_eq!(used(&grown_widths(&all, 94, 1)), 94);
    }

    #[test]
    fn the_tip_title_loses_decimals_before_it_is_cut() {
        let tip = [113.967, -1.093, 198.138];
        assert_eq!(tip_title(tip, 60), " tip x 113.967 y -1.093 z 198.138 mm ");
        assert_eq!(tip_title(tip, 35), " tip x 113.97 y -1.09 z 198.14 mm ");
        assert_eq!(tip_title(tip, 33), " tip x 114.0 y -1.1 z 198.1 mm ");
    }
}

/// `src/tui/components/driven.rs`, unit by unit.
mod driven {
    use cablescope::estimate::SlackChoice;
    use cablescope::tui::components::driven::*;
    use crossterm::event::KeyModifiers;
    use crossterm::event::{KeyCode, KeyEvent};

    #[test]
    fn cable_numbers_are_one_based_and_empty_is_automatic() {
        assert_eq!(parse_driven("2, 6"), Ok(SlackChoice::Driven(vec![1, 5])));
        assert_eq!(parse_driven(" "), Ok(SlackChoice::Auto));
        assert!(parse_driven("0").is_err());
        assert!(parse_driven("2,,6").is_err());
        let mut p = DrivenPrompt::new(&SlackChoice::Driven(vec![1]));
        assert_eq!(p.text, "2");
        p.key(KeyEvent::new(KeyCode::Char('a'), KeyModifiers::NONE));
        assert!(p.error.is_some());
        assert_eq!(p.text, "2");
    }
}

/// `src/tui/components/fit_picker.rs`, unit by unit.
mod fit_picker {
    use cablescope::estimate::calibrate::FitItem;
    use cablescope::tui::components::fit_picker::*;
    use crossterm::event::KeyEvent;
    use crossterm::event::{KeyCode, KeyModifiers};

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn space_checks_and_mu_excludes_mu_per_segment() {
        let profile = cablescope::model::Profile::builtin("single-3").unwrap();
        let mut p = FitPicker::new(&profile, &[FitItem::Mu, FitItem::Stiffness], 8, 24);
        p.key(key(KeyCode::Down));
        p.key(key(KeyCode::Char(' ')));
        assert_eq!(p.chosen, [FitItem::MuPerSegment, FitItem::Stiffness]);
        p.key(key(KeyCode::Down));
        p.key(key(KeyCode::Char(' ')));
        assert_eq!(
            p.key(key(KeyCode::Enter)),
            FitPickerAction::Start(vec![FitItem::MuPerSegment])
        );
        assert!(p.lines()[1].starts_with("[x] mu-per-segment"));
        assert_eq!(p.key(key(KeyCode::Esc)), FitPickerAction::Cancel);
    }
}

/// `src/tui/components/header.rs`, unit by unit.
mod header {
    use cablescope::tui::components::header::*;
    use ratatui::text::Span;
    use std::time::Duration;

    #[test]
    fn long_paths_are_shortened_from_the_left() {
        let port = "/dev/serial/by-id/usb-FTDI_FT232R_USB_UART_A50285BI-if00-port0";
        assert_eq!(shorten_left(port, 22), "...A50285BI-if00-port0");
        assert_eq!(shorten_left("demo", 24), "demo");
    }

    #[test]
    fn parts_are_shortened_then_left_out_least_important_first() {
        let part = |p, forms: &[&str]| {
            Part::new(
                p,
                forms
                    .iter()
                    .map(|f| vec![Span::raw(f.to_string())])
                    .collect(),
            )
        };
        let text = |w| {
            let line = fit(
                w,
                vec![
                    part(0, &["aaaa"]),
                    part(2, &["cccccc", "cc"]),
                    part(1, &["bbbb"]),
                ],
            );
            line.spans
                .iter()
                .map(|s| s.content.to_string())
                .collect::<String>()
        };
        assert_eq!(text(40), " aaaa │ cccccc │ bbbb");
        assert_eq!(text(18), " aaaa │ cc │ bbbb");
        assert_eq!(text(12), " aaaa │ bbbb");
        assert_eq!(text(6), " aaaa");
    }

    #[test]
    fn durations_read_naturally() {
        assert_eq!(duration_text(Duration::from_micros(850)), "850 us");
        assert_eq!(duration_text(Duration::from_micros(12_340)), "12.3 ms");
        assert_eq!(duration_text(Duration::from_millis(1250)), "1.25 s");
    }
}

/// `src/tui/components/history.rs`, unit by unit.
mod history {
    use cablescope::tui::components::history::*;

    #[test]
    fn the_band_is_t_plus_and_minus_sd_within_the_scale() {
        let points = [
            (0.0, 2.0, Some(0.5)),
            (1.0, 4.875, Some(0.25)),
            (2.0, 0.125, None),
            (3.0, 0.125, Some(0.25)),
        ];
        let (upper, lower) = band(&points, 5.0);
        assert_eq!(upper, [(0.0, 2.5), (1.0, 5.0), (3.0, 0.375)]);
        assert_eq!(lower, [(0.0, 1.5), (1.0, 4.625), (3.0, 0.0)]);
    }
}

/// `src/tui/components/noise.rs`, unit by unit.
mod noise {
    use cablescope::tui::components::noise::*;
    use crossterm::event::KeyModifiers;
    use crossterm::event::{KeyCode, KeyEvent};

    #[test]
    fn only_noise_and_model_errors_in_their_ranges_are_taken() {
        assert_eq!(parse_noise(" 0.05 "), Ok(Some(0.05)));
        assert_eq!(parse_noise(""), Ok(None));
        for bad in [
            "0", "-0.02", "inf", "NaN", "abc", "1e400", "1e-320", "1e-5", "11",
        ] {
            assert!(parse_noise(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_model_error("0"), Ok(Some(0.0)));
        assert_eq!(parse_model_error("0.23"), Ok(Some(0.23)));
        for bad in ["-0.1", "nan", "20", "x"] {
            assert!(parse_model_error(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn tab_moves_between_the_fields_and_enter_applies_both() {
        let mut p = NoisePrompt::new(None, Some(0.2), ("0.02".into(), "0.2".into()));
        let key = |c| KeyEvent::new(c, KeyModifiers::NONE);
        for c in "0.05".chars() {
            assert_eq!(p.key(key(KeyCode::Char(c))), NoiseAction::Stay);
        }
        p.key(key(KeyCode::Tab));
        p.key(key(KeyCode::Backspace));
        p.key(key(KeyCode::Char('3')));
        assert_eq!(
            p.key(key(KeyCode::Enter)),
            NoiseAction::Apply {
                noise_mm: Some(0.05),
                model_error_mm: Some(0.3)
            }
        );
        p.key(key(KeyCode::Char('x')));
        assert_eq!(p.key(key(KeyCode::Enter)), NoiseAction::Stay);
        assert!(p.error.as_deref().unwrap().contains("model error"));
    }
}

/// `src/tui/components/shape.rs`, unit by unit.
mod shape {
    use cablescope::tui::components::shape::*;
    use cablescope::tui::view::Projection;
    use nalgebra::Vector3;

    #[test]
    fn arrows_point_the_way() {
        assert_eq!(arrow(0.0, -1.0, false), "↓");
        assert_eq!(arrow(0.2, 0.9, true), "^");
        assert_eq!(arrow(-1.0, 0.1, true), "<");
        assert_eq!(arrow(1.0, -0.5, false), "→");
    }

    #[test]
    fn scale_bars_are_round() {
        assert_eq!(scale_length(400.0), 100.0);
        assert_eq!(scale_length(300.0), 50.0);
        assert_eq!(scale_length(90.0), 20.0);
        assert_eq!(scale_length(3.0), 0.5);
    }

    #[test]
    fn the_bend_plane_goes_through_the_tip() {
        assert_eq!(bend_plane_deg(&Vector3::new(0.0, 0.0, 0.2)), 0.0);
        assert!((bend_plane_deg(&Vector3::new(0.05, 0.05, 0.2)) - 45.0).abs() < 1e-9);
        assert!((bend_plane_deg(&Vector3::new(0.0, -0.08, 0.1)) + 90.0).abs() < 1e-9);
        // The auto plane holds the tip, to the whole degree it is rounded to.
        let tip = Vector3::new(0.114, -0.0011, 0.198);
        let plane = Plane::new(Projection::Auto, &tip, &Vector3::zeros());
        let lateral = tip.x.hypot(tip.y);
        assert!(tip.dot(&plane.toward).abs() < lateral * 0.5f64.to_radians().sin());
        assert!(plane.project(&tip).1 > 113.9);
        assert_eq!(plane.name, "bend plane -1 deg");
        // A tip on the axis has no bend plane: x-z, said so.
        let straight = Plane::new(
            Projection::Auto,
            &Vector3::new(0.001, 0.0, 0.2),
            &Vector3::zeros(),
        );
        assert_eq!(straight.name, "straight: x-z");
    }

    #[test]
    fn gravity_in_the_auto_plane_is_drawn_down_never_up() {
        let g = Vector3::new(-9.81, 0.0, 0.0);
        // A tip bent toward gravity (166 deg): the same plane, its axis turned to -14 deg.
        let tip = Vector3::new(-0.097, 0.024, 0.21);
        let plane = Plane::new(Projection::Auto, &tip, &g);
        assert_eq!(plane.name, "bend plane -14 deg");
        assert!(plane.project(&g).1 < 0.0);
        assert!(plane.project(&tip).1 < 0.0);
        // Bent away from gravity: as it was.
        let plane = Plane::new(Projection::Auto, &Vector3::new(0.1, 0.0, 0.2), &g);
        assert_eq!(plane.name, "bend plane 0 deg");
        assert!(plane.project(&g).1 < 0.0);
        let plane = Plane::new(Projection::Auto, &Vector3::new(-0.1, 0.0, 0.2), &g);
        assert_eq!(plane.name, "bend plane 0 deg");
    }

    #[test]
    fn the_top_view_says_how_far_the_tip_is_off_the_axis() {
        let tip = [113.967, -1.093, 198.138];
        assert_eq!(top_title(tip, 40), " tip 114.0 mm off the axis at -1 deg ");
        assert_eq!(top_title(tip, 30), " tip 114.0 mm off the axis ");
    }

    #[test]
    fn directions_are_told_in_words() {
        assert_eq!(side_words(0.0, 1.0, 0.0), "up");
        assert_eq!(side_words(0.0, 0.0, -1.0), "away from you");
        assert_eq!(side_words(-0.7, 0.7, 0.0), "up-left");
        assert_eq!(side_words(0.0, -0.7, 0.7), "down, toward you");
    }

    #[test]
    fn disk_ticks_follow_the_disk() {
        let ink = Ink { ascii: true };
        assert_eq!(ink.disk(Some((0.0, 5.0))), '|');
        assert_eq!(ink.disk(Some((5.0, 0.1))), '-');
        assert_eq!(ink.disk(Some((3.0, 3.0))), '/');
        assert_eq!(ink.disk(Some((-3.0, 3.0))), '\\');
        assert_eq!(ink.disk(None), 'o');
    }
}

/// `src/tui/components/slack.rs`, unit by unit.
mod slack {
    use cablescope::estimate::SlackChoice;
    use cablescope::tui::components::slack::*;

    #[test]
    fn slack_labels_are_one_based() {
        assert_eq!(slack_label(&SlackChoice::Auto), "automatic");
        assert_eq!(slack_label(&SlackChoice::Fixed(vec![1])), "cable 2");
        assert_eq!(
            slack_label(&SlackChoice::Fixed(vec![1, 4])),
            "cables 2 and 5"
        );
    }
}

/// `src/tui/components/status.rs`, unit by unit.
mod status {
    use cablescope::tui::components::status::wrap;

    #[test]
    fn messages_are_wrapped_between_words() {
        assert_eq!(wrap("a bc def", 4), ["a bc", "def"]);
        assert_eq!(wrap("abcdefghij k", 4), ["abcd", "efgh", "ij k"]);
        assert_eq!(wrap("", 4), [""]);
    }
}

/// `src/tui/components/tension_plot.rs`, unit by unit.
mod tension_plot {
    use cablescope::tui::components::tension_plot::*;

    #[test]
    fn the_axis_is_labelled_at_0_and_full_scale_and_more_where_rows_allow() {
        let values =
            |rows| -> Vec<f64> { ticks((0.0, 10.0), rows, 4).iter().map(|t| t.0).collect() };
        assert_eq!(values(2), [0.0, 10.0]);
        assert_eq!(values(4), [0.0, 5.0, 10.0]);
        assert_eq!(values(8), [0.0, 2.5, 5.0, 7.5, 10.0]);
        // Each label on the row its value is drawn on.
        for (v, r) in ticks((0.0, 10.0), 8, 4) {
            assert_eq!(r, value_dot(v, (0.0, 10.0), 32) / 4);
        }
        // A signed range: the floor, the top and 0 between them.
        let signed: Vec<f64> = ticks((-20.0, 20.0), 4, 4).iter().map(|t| t.0).collect();
        assert_eq!(signed, [-20.0, 0.0, 20.0]);
        assert_eq!(value_dot(0.0, (-20.0, 20.0), 17), 8);
    }

    #[test]
    fn a_shared_cell_goes_to_the_cable_with_fewer_cells() {
        let mut cells = std::collections::BTreeMap::new();
        cells.insert((0, 0), vec![(0, 1), (1, 2)]);
        cells.insert((1, 0), vec![(0, 1), (1, 2)]);
        cells.insert((2, 0), vec![(0, 1)]);
        let owners: Vec<usize> = owners(&cells, 2).iter().map(|o| o.1).collect();
        assert_eq!(owners, [1, 0, 0]);
        assert_eq!(
            cablescope::tui::components::tension_plot::owners(&cells, 2)[0].2,
            3,
            "both cables' dots"
        );
    }
}
