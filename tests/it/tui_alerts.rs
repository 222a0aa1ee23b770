//! Alerts (issue 26): a tension above the profile's `max_tension_n`, too many poor fits among
//! the last rows, the stream's rate falling: each a banner in the message lines at every size
//! and an entry in the message log, and over when the condition ends.

use crate::support::{
    START_UNIX_S, TempDir, app, app_of, demo_streamed, fill, press, render, start_streaming,
};
use cablescope::model::Profile;
use cablescope::session::Sample;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::alerts::{Alert, AlertKind};
use cablescope::tui::{App, Event, LiveSpec, ProfileSource};
use crossterm::event::KeyCode;
use ratatui::style::Color;

const SIZES: [(u16, u16); 5] = [(80, 24), (80, 30), (100, 30), (140, 40), (200, 60)];

/// The message log's texts, oldest first.
fn logged(app: &App) -> Vec<String> {
    app.messages().iter().map(|(_, m)| m.text.clone()).collect()
}

/// Asserts the banner says `words` at every size: in the rows above the help bar, white on
/// red, whatever else the message lines say.
fn banner_says(app: &App, words: &str) {
    for (w, h) in SIZES {
        let buf = render(app, w, h);
        let found = (0..h).find_map(|y| {
            let line: String = (0..w).map(|x| buf[(x, y)].symbol()).collect();
            line.find(words)
                .map(|at| (y, line[..at].chars().count() as u16))
        });
        let text: String = (0..h)
            .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
            .collect();
        let (y, x) = found.unwrap_or_else(|| panic!("{w}x{h}: no '{words}':\n{text}"));
        assert!(
            y >= h - 5 && y < h - 1,
            "{w}x{h}: the banner on row {y}:\n{text}"
        );
        let line: String = (0..w).map(|x| buf[(x, y)].symbol()).collect();
        assert!(line.trim_start().starts_with("ALERT"), "{w}x{h}: {line}");
        assert_eq!(buf[(x, y)].bg, Color::Red, "{w}x{h}");
        assert_eq!(buf[(x, y)].fg, Color::White, "{w}x{h}");
    }
}

fn no_banner(app: &App) {
    for (w, h) in SIZES {
        let buf = render(app, w, h);
        let any = (0..h).any(|y| {
            let line: String = (0..w).map(|x| buf[(x, y)].symbol()).collect();
            line.contains("ALERT")
        });
        assert!(!any, "{w}x{h}");
    }
}

#[test]
fn a_tension_above_the_profile_s_max_alerts() {
    let dir = TempDir::new("alerts-tension");
    let two_6 = Profile::builtin("two-6").unwrap();
    assert_eq!(two_6.max_tension_n, Some(10.0));
    // The built-in's 10 N: the demo's 2-3 N raise nothing.
    let calm = demo_streamed(app("two-6", dir.path()), &two_6, 3);
    assert!(calm.alerts().active().is_empty());
    no_banner(&calm);
    // The same demo under a profile that allows 2 N: T1 pulls 2.6 N.
    let mut strict = two_6.clone();
    strict.max_tension_n = Some(2.0);
    let fresh = app_of(strict, ProfileSource::BuiltIn("two-6".into()), dir.path());
    let app = demo_streamed(fresh, &two_6, 3);
    let t1 = app.last().unwrap().estimate.tensions_n[0];
    assert!(t1 > 2.0, "{t1}");
    let active = app.alerts().active();
    assert!(
        matches!(active, [Alert::Tension { cable: 1, max_n, .. }] if *max_n == 2.0),
        "{active:?}"
    );
    // Logged once, when raised (with the tension of that row); the banner has the latest.
    assert_eq!(
        logged(&app)
            .iter()
            .filter(|t| t.starts_with("ALERT"))
            .count(),
        1,
        "raised once: {:?}",
        logged(&app)
    );
    let first = logged(&app)
        .into_iter()
        .find(|t| t.starts_with("ALERT"))
        .unwrap();
    assert!(
        first.starts_with("ALERT T1 ") && first.ends_with(" N above max_tension_n 2 N"),
        "{first}"
    );
    banner_says(&app, &format!("T1 {t1:.2} N above max_tension_n 2 N"));
    // At 80x24 one row holds the messages: the banner shares it with the last message.
    let text = crate::support::screen(&app, 80, 24);
    let row = text.lines().nth(22).unwrap();
    let message = &app.message().unwrap().text;
    assert!(row.contains("ALERT T1"), "{text}");
    assert!(
        row.contains(&message[..12]),
        "'{message}' not on the row: {row}"
    );
}

/// Types a reading and estimates it.
fn estimate(app: &mut App, reading: &[&str]) {
    fill(app, reading);
    press(app, KeyCode::Enter);
}

#[test]
fn too_many_poor_fits_among_the_last_rows_alert_and_end() {
    let dir = TempDir::new("alerts-poor");
    let mut app = app("single-3", dir.path());
    // A reading no tensions explain: nine poor fits are not enough rows to judge.
    for _ in 0..9 {
        estimate(&mut app, &["5", "5", "5"]);
        assert_eq!(app.rows().last().unwrap().status, "poor fit");
    }
    assert!(app.alerts().active().is_empty());
    estimate(&mut app, &["5", "5", "5"]);
    assert_eq!(
        app.alerts().active(),
        [Alert::PoorFits { poor: 10, of: 10 }]
    );
    assert!(logged(&app).contains(&"ALERT 10 of the last 10 fits poor".to_string()));
    banner_says(&app, "10 of the last 10 fits poor");
    // Good fits after: 5 poor of the last 20 is a quarter, no longer above it.
    for k in 0..15 {
        estimate(&mut app, &["9.17", "-4.48", "-4.34"]);
        let active = !app.alerts().active().is_empty();
        assert_eq!(active, k < 14, "after {} good fits", k + 1);
    }
    assert!(logged(&app).contains(&"alert over: the fits are good again".to_string()));
    no_banner(&app);
}

/// A sample of the README reading received `at_ms` after the start.
fn sample_at(app: &mut App, k: u64, at_ms: i64) {
    let received = time::OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap()
        + time::Duration::milliseconds(at_ms);
    app.handle(Event::Source(SourceEvent::Sample {
        received,
        line_no: k + 1,
        sample: Sample {
            device_time: None,
            values: vec![9.17, -4.48, -4.34],
            received_each: Vec::new(),
        },
        applied_n: None,
    }));
    app.process_source(None);
}

#[test]
fn the_stream_s_rate_falling_to_under_half_alerts() {
    let dir = TempDir::new("alerts-rate");
    let mut app = app("single-3", dir.path());
    start_streaming(&mut app, LiveSpec::Demo { rate_hz: 50.0 });
    // Two seconds at 50 samples a second.
    let mut at = 0;
    for k in 0..100 {
        sample_at(&mut app, k, at);
        at += 20;
    }
    assert!(app.alerts().active().is_empty());
    // Then one every 200 ms: the last second's count falls under 25.
    let mut k = 100;
    while app.alerts().active().is_empty() && k < 120 {
        at += 200;
        sample_at(&mut app, k, at);
        k += 1;
    }
    let active = app.alerts().active();
    assert!(
        matches!(active, [Alert::Rate { now_hz, had_hz }] if *now_hz < 25 && *had_hz >= 50),
        "{active:?}"
    );
    assert!(logged(&app).iter().any(|t| t.starts_with("ALERT rate ")));
    banner_says(&app, "rate ");
    // Back at 50 a second: over.
    for _ in 0..60 {
        at += 20;
        sample_at(&mut app, k, at);
        k += 1;
    }
    assert!(
        app.alerts()
            .active()
            .iter()
            .all(|a| a.kind() != AlertKind::Rate)
    );
    assert!(logged(&app).contains(&"alert over: the stream's rate is back".to_string()));
}

/// `src/tui/alerts.rs`, unit by unit.
mod alerts {
    use cablescope::tui::alerts::*;

    #[test]
    fn a_tension_above_the_limit_alerts_once_and_ends() {
        let mut a = Alerts::default();
        assert!(
            a.on_row("converged", Some(&[2.0, 9.0]), Some(10.0))
                .is_empty()
        );
        let raised = a.on_row("converged", Some(&[2.0, 12.4]), Some(10.0));
        assert_eq!(raised.len(), 1);
        assert_eq!(
            raised[0].text(),
            "ALERT T2 12.40 N above max_tension_n 10 N"
        );
        assert!(
            a.on_row("converged", Some(&[11.0, 12.0]), Some(10.0))
                .is_empty()
        );
        assert_eq!(a.active().len(), 1);
        let over = a.on_row("converged", Some(&[1.0, 1.0]), Some(10.0));
        assert_eq!(over, [Change::Over(AlertKind::Tension)]);
        // Without the profile's key, never.
        assert!(a.on_row("converged", Some(&[100.0]), None).is_empty());
    }

    #[test]
    fn poor_fits_alert_past_a_quarter_of_the_last_twenty() {
        let mut a = Alerts::default();
        // Nine poor fits: too few judged yet.
        for _ in 0..9 {
            assert!(a.on_row("poor fit", None, None).is_empty());
        }
        let raised = a.on_row("failed", None, None);
        assert_eq!(raised[0].text(), "ALERT 10 of the last 10 fits poor");
        // Rows not estimated are not fits.
        for _ in 0..30 {
            a.on_row("not estimated", None, None);
        }
        assert_eq!(a.active().len(), 1);
        // 5 of 20 is a quarter: not above it.
        let mut over = Vec::new();
        for _ in 0..15 {
            over.extend(a.on_row("converged", None, None));
        }
        assert_eq!(over, [Change::Over(AlertKind::PoorFits)]);
        assert!(a.active().is_empty());
    }

    #[test]
    fn a_rate_below_half_the_stream_s_best_alerts() {
        let mut a = Alerts::default();
        for hz in [1, 2, 3, 2, 1] {
            assert!(a.on_rate(hz).is_empty(), "a slow stream is not judged");
        }
        for hz in [10, 50, 49, 26, 25] {
            assert!(a.on_rate(hz).is_empty(), "{hz}");
        }
        assert_eq!(a.on_rate(24)[0].text(), "ALERT rate 24/s, was 50/s");
        assert_eq!(a.on_rate(40), [Change::Over(AlertKind::Rate)]);
    }
}
