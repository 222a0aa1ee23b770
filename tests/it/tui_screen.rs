//! What the screen says must be so (issue 26, "wrong on screen"): an old row brought back by
//! the results list shows that row's measured values, a tare far from rest asks first, and an
//! estimate kept on screen after the device went away is marked stale, not live.

use crate::support::{
    TempDir, app, colours, demo_streamed, estimator, fill, press, render, screen, stream_sample,
};
use cablescope::estimate::EstimatorOptions;
use cablescope::model::Profile;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Event};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// The README reading, then another one: the fields keep the second as typed.
const ROW_1: [&str; 3] = ["9.17", "-4.48", "-4.34"];
const ROW_2: [&str; 3] = ["4.424", "-2.159", "-2.115"];

/// The sensing table's rows on screen (`d1 ...`), as drawn.
fn sensing_rows(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.contains("│ d") || l.contains("│>d"))
        .map(|l| l.split('│').nth(1).unwrap_or_default().to_string())
        .collect()
}

#[test]
fn an_old_row_shows_its_own_measured_model_and_diff() {
    let dir = TempDir::new("screen-old-row");
    let mut app = app("single-3", dir.path());
    // Row 1 without an applied tension, row 2 with 2.6 N on T1: the fields keep row 2's.
    for (reading, applied) in [(ROW_1, ""), (ROW_2, "2.6")] {
        fill(&mut app, &reading);
        app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
        fill(&mut app, &[applied]);
        press(&mut app, KeyCode::Enter);
    }
    assert_eq!(app.rows().len(), 2);
    assert_eq!(app.rows()[0].meta.applied_n[0], None);
    assert_eq!(app.rows()[1].meta.applied_n[0], Some(2.6));
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('r'));
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Enter);
    let shown = app.last().expect("row 1 on screen");
    assert_eq!(shown.old_row, Some(1));
    let e = &shown.estimate;
    let text = screen(&app, 80, 24);
    assert!(text.contains("row 1 (old)"), "{text}");
    let rows = sensing_rows(&text);
    assert_eq!(rows.len(), 3, "{text}");
    for (k, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split_whitespace().collect();
        // d1, the measured value, the model's, the difference: all row 1's.
        assert_eq!(cells.len(), 4, "{row}");
        assert_eq!(cells[1].parse::<f64>().unwrap(), e.measured_mm[k], "{text}");
        assert_eq!(cells[2], format!("{:.3}", e.model_mm[k]), "{text}");
        assert_eq!(cells[3], format!("{:+.3}", e.residual_mm[k]), "{text}");
    }
    assert_eq!(e.measured_mm, [9.17, -4.48, -4.34]);
    // The applied tension and the error are row 1's too: none.
    let t1 = text.lines().find(|l| l.contains("│ T1")).expect(&text);
    let error = format!("{:+.3}", e.tensions_n[0] - 2.6);
    assert!(!t1.contains("2.6") && !t1.contains(&error), "{t1}");
    // The header's solve time is the wall time of the estimate: left out.
    let kept: Vec<&str> = text
        .lines()
        .enumerate()
        .filter(|(y, _)| *y != 1)
        .map(|(_, l)| l)
        .collect();
    crate::support::snapshots().bind(|| {
        insta::assert_snapshot!("tui_screen__old_row_80x24", kept.join("\n"));
    });
}

/// single-3 streaming the demo: 3 samples 2.5 s apart, T1 pulling (about 2.6 N).
fn demo(dir: &TempDir) -> App {
    let p = Profile::builtin("single-3").unwrap();
    let mut app = demo_streamed(app("single-3", dir.path()), &p, 3);
    press(&mut app, KeyCode::Esc);
    app
}

/// Whether the next streamed row was tared (the header says so, the row's note starts so).
fn next_row_tared(app: &mut App, k: u64) -> bool {
    let reading = app.rows().last().unwrap().meta.measured_mm.clone();
    stream_sample(app, k, &reading, None);
    app.process_source(None);
    app.rows().last().unwrap().meta.note.starts_with("tare")
}

#[test]
fn a_tare_far_from_rest_asks_first_and_says_why() {
    let dir = TempDir::new("screen-tare-far");
    let mut app = demo(&dir);
    let e = &app.last().unwrap().estimate;
    let (t1, sd1) = (e.tensions_n[0], e.tensions_sd_n[0].unwrap());
    assert!(t1 > 1.96 * sd1, "the demo pulls T1: {t1} +- {sd1}");

    press(&mut app, KeyCode::Char('z'));
    assert!(
        matches!(app.mode(), Mode::ConfirmTare(..)),
        "{:?}",
        app.mode()
    );
    let text = screen(&app, 100, 30);
    assert!(text.contains("Tare?"), "{text}");
    let said = &app.message().unwrap().text;
    assert!(
        said.contains(&format!("T1 is {t1:.2} +- {sd1:.2} N")) && said.contains("y tares"),
        "{said}"
    );
    // n keeps the zero: the next row is as read.
    press(&mut app, KeyCode::Char('n'));
    assert_eq!(app.mode(), &Mode::Normal);
    assert!(!next_row_tared(&mut app, 3));
    // y tares anyway.
    press(&mut app, KeyCode::Char('z'));
    press(&mut app, KeyCode::Char('y'));
    assert_eq!(app.mode(), &Mode::Normal);
    assert!(next_row_tared(&mut app, 4));
}

#[test]
fn a_tare_near_rest_is_taken_at_once() {
    let dir = TempDir::new("screen-tare-near");
    let mut app = demo(&dir);
    let rest = estimator("single-3", EstimatorOptions::default())
        .rest()
        .eval
        .sensing_mm();
    stream_sample(&mut app, 3, &rest, None);
    app.process_source(None);
    press(&mut app, KeyCode::Char('z'));
    assert_eq!(app.mode(), &Mode::Normal);
    assert!(
        app.message()
            .unwrap()
            .text
            .contains("the next reading becomes the zero")
    );
    assert!(next_row_tared(&mut app, 4));
}

/// The header's first line and its colours.
fn header(app: &App, w: u16) -> (String, String) {
    let buf = render(app, w, 30);
    let text: String = (0..w).map(|x| buf[(x, 0)].symbol()).collect();
    let colour = colours(&buf, 'k').lines().next().unwrap().to_string();
    (text, colour)
}

#[test]
fn an_estimate_kept_after_a_disconnect_is_stale_not_live() {
    let dir = TempDir::new("screen-stale");
    let mut app = demo(&dir);
    let (live, live_colour) = header(&app, 120);
    let at = live.find("converged").expect(&live);
    assert!(
        live_colour[at..].starts_with("GGGG"),
        "{live}\n{live_colour}"
    );

    app.handle(Event::Source(SourceEvent::Disconnected(
        "demo: the device went away".into(),
    )));
    app.process_source(None);
    let (text, colour) = header(&app, 120);
    let at = text.find("stale").expect(&text);
    assert!(text[at..].starts_with("stale since 14:05:"), "{text}");
    assert!(
        !colour.contains('G') && !colour.contains('g'),
        "{text}\n{colour}"
    );
    // The panes dim what they keep.
    let buf = render(&app, 120, 30);
    let t1 = (0..30)
        .find(|&y| {
            (0..120)
                .map(|x| buf[(x, y)].symbol())
                .collect::<String>()
                .contains("│ T1")
        })
        .unwrap();
    let row: String = colours(&buf, 'k')
        .lines()
        .nth(usize::from(t1))
        .unwrap()
        .into();
    assert!(row.contains("dddddd"), "{row}");

    // Connected again, the next estimate is live.
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    let reading = app.rows().last().unwrap().meta.measured_mm.clone();
    stream_sample(&mut app, 3, &reading, None);
    app.process_source(None);
    let (text, _) = header(&app, 120);
    assert!(!text.contains("stale"), "{text}");
}

#[test]
fn one_row_is_one_row_not_1_rows() {
    use cablescope::tui::message::count;
    assert_eq!(count(1, "row"), "1 row");
    assert_eq!(count(0, "row"), "0 rows");
    assert_eq!(count(12, "reading"), "12 readings");
    let dir = TempDir::new("screen-one-row");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &ROW_1);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('r'));
    let text = screen(&app, 100, 30);
    assert!(text.contains("Results (1 row, newest first)"), "{text}");
    assert!(!text.contains("1 rows"), "{text}");
}

#[test]
fn while_streaming_enter_is_hinted_as_what_it_does() {
    let dir = TempDir::new("screen-stream-enter");
    let profile = Profile::builtin("single-3").unwrap();
    let mut app = demo_streamed(app("single-3", dir.path()), &profile, 3);
    press(&mut app, KeyCode::Esc);
    let keys: Vec<(&str, &str)> = app
        .active_keys()
        .iter()
        .map(|k| (k.key, k.action))
        .collect();
    assert!(keys.contains(&("Enter", "note next row")), "{keys:?}");
    assert!(!keys.contains(&("Enter", "estimate")), "{keys:?}");
    press(&mut app, KeyCode::Char('?'));
    let help = screen(&app, 120, 40);
    assert!(help.contains("note next row"), "{help}");
    // Without a stream Enter estimates, and says so.
    let mut typed = app_in(&dir);
    press(&mut typed, KeyCode::Esc);
    let keys: Vec<(&str, &str)> = typed
        .active_keys()
        .iter()
        .map(|k| (k.key, k.action))
        .collect();
    assert!(keys.contains(&("Enter", "estimate")), "{keys:?}");
}

fn app_in(dir: &TempDir) -> App {
    app("single-3", &dir.path().join("typed"))
}

#[test]
fn the_bar_scale_is_named_only_where_bars_are_drawn() {
    let dir = TempDir::new("screen-bar");
    let profile = Profile::builtin("single-3").unwrap();
    let app = demo_streamed(app("single-3", dir.path()), &profile, 5);
    for (w, h, named_here) in [
        (80, 24, false),
        (100, 30, false),
        (140, 40, true),
        (200, 60, true),
    ] {
        let text = screen(&app, w, h);
        let lines: Vec<&str> = text.lines().collect();
        let top = lines
            .iter()
            .position(|l| l.contains("Actuating cables"))
            .expect("the actuating table");
        let named = lines[top].contains("bar 0-");
        let drawn = lines[top + 1..]
            .iter()
            .take_while(|l| !l.contains('└'))
            .any(|l| l.contains(['█', '▉', '▊', '▋', '▌', '▍', '▎', '▏']));
        assert_eq!(named, named_here, "{w}x{h}:\n{text}");
        if named {
            assert!(
                drawn,
                "{w}x{h}: the title names a bar that is not drawn:\n{text}"
            );
        }
    }
}

/// The rows of the actuating table on a `w` x `h` screen, by cable (`T1 ...`).
fn tension_rows(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            let cell = l.split('│').nth(1)?;
            let t = cell.trim_start_matches(['>', ' ']);
            t.starts_with('T').then(|| t.to_string())
        })
        .collect()
}

#[test]
fn a_pinned_cable_says_pinned_at_every_size() {
    let dir = TempDir::new("screen-pinned");
    let mut poor = app("single-3", dir.path());
    fill(&mut poor, &["5", "5", "5"]);
    press(&mut poor, KeyCode::Enter);
    let two_6 = Profile::builtin("two-6").unwrap();
    let demo = demo_streamed(app("two-6", dir.path()), &two_6, 12);
    for app in [&poor, &demo] {
        let e = &app.last().unwrap().estimate;
        assert!(!e.pinned.is_empty(), "{:?}", e.quality.label());
        for (w, h) in [(80, 30), (100, 30), (140, 40), (200, 60)] {
            let text = screen(app, w, h);
            let rows = tension_rows(&text);
            assert_eq!(rows.len(), e.tensions_n.len(), "{text}");
            for (j, row) in rows.iter().enumerate() {
                let said = if e.pinned.contains(&j) {
                    "pinned"
                } else if e.slack.contains(&j) {
                    "slack"
                } else {
                    "+-"
                };
                assert!(row.contains(said), "{w}x{h} T{}: {row}\n{text}", j + 1);
            }
        }
    }
}

#[test]
fn the_disks_pane_says_its_sentence_whole() {
    let dir = TempDir::new("screen-disks-wait");
    let app = app("single-3", dir.path());
    for (w, h) in [(100, 30), (120, 30), (140, 40)] {
        let text = screen(&app, w, h);
        let rows = crate::tui_side_view::pane(&crate::support::render(&app, w, h), "Disks")
            .expect("the disks pane");
        let words = crate::tui_side_view::text_of(&rows)
            .iter()
            .map(|l| l.trim())
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            words.contains("the shape appears after the first estimate"),
            "{w}x{h}:\n{text}"
        );
    }
}
