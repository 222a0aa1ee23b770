//! Inspecting the history (issue 26): while the display is paused (or without a stream) a
//! cursor reads out a row's time, every cable's tension with its sd and its note, `+`/`-`
//! zoom in time about it, and the rows with a note are marked on the chart.

use crate::support::{TempDir, app, demo_streamed, fill, press, render};
use crate::tui_side_view::{pane, text_of};
use cablescope::model::Profile;
use cablescope::tui::App;
use crossterm::event::KeyCode;
use ratatui::style::Color;

const SIZES: [(u16, u16); 4] = [(80, 24), (100, 30), (140, 40), (200, 60)];

/// The history pane's inner rows on a `w` x `h` screen (from 100x30 it has a place of its
/// own; at 80x24 it is in the left column).
fn history(app: &App, w: u16, h: u16) -> Vec<Vec<(String, Color)>> {
    pane(&render(app, w, h), "Tensions").expect("the history on screen")
}

/// The readout's words, the history pane's yellow text joined.
fn readout(app: &App, w: u16, h: u16) -> String {
    let rows = history(app, w, h);
    let lines: Vec<String> = rows
        .iter()
        .map(|r| {
            r.iter()
                .filter(|(s, c)| *c == Color::Yellow && s != "│")
                .map(|(s, _)| s.as_str())
                .collect::<String>()
        })
        .filter(|l| !l.trim().is_empty())
        .collect();
    lines
        .join(" ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// single-3 streaming the demo, 8 samples 2.5 s apart, then paused.
fn paused(dir: &TempDir) -> App {
    let p = Profile::builtin("single-3").unwrap();
    let mut app = demo_streamed(app("single-3", dir.path()), &p, 8);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char(' '));
    assert!(app.paused());
    app
}

/// What the readout must say of row `k` of the session.
fn expected(app: &App, k: usize) -> Vec<String> {
    let row = &app.rows()[k];
    let v = row.values.as_ref().unwrap();
    let mut words = vec![format!("t {:.3} s", row.meta.elapsed_s)];
    for (j, t) in v.tensions_n.iter().enumerate() {
        let n = j + 1;
        words.push(if v.slack.contains(&n) {
            format!("T{n} slack")
        } else if v.pinned.contains(&n) {
            format!("T{n} pinned")
        } else {
            format!("T{n} {t:.3} +- {:.3}", v.tensions_sd_n[j].unwrap())
        });
    }
    words
}

#[test]
fn a_cursor_reads_out_every_cable_at_its_row_while_paused() {
    let dir = TempDir::new("inspect-cursor");
    let mut app = paused(&dir);
    assert!(app.history_inspect().cursor.is_none());
    press(&mut app, KeyCode::Right);
    assert_eq!(
        app.history_inspect().cursor,
        Some(7),
        "the first move: the newest"
    );
    press(&mut app, KeyCode::Left);
    press(&mut app, KeyCode::Left);
    assert_eq!(app.history_inspect().cursor, Some(5));
    for (w, h) in SIZES {
        let said = readout(&app, w, h);
        for word in expected(&app, 5) {
            // The readout is wrapped between words: compare word for word.
            assert!(said.contains(&word), "{w}x{h}: '{word}' not in '{said}'");
        }
        // The cursor is a yellow line down the plot.
        let rows = history(&app, w, h);
        let cursor = rows
            .iter()
            .filter(|r| r.iter().any(|(s, c)| s == "│" && *c == Color::Yellow))
            .count();
        assert!(cursor >= 1, "{w}x{h}:\n{}", text_of(&rows).join("\n"));
    }
    // Past the ends it stays on the first and the newest row.
    for _ in 0..20 {
        press(&mut app, KeyCode::Left);
    }
    assert_eq!(app.history_inspect().cursor, Some(0));
    // Resuming clears it.
    press(&mut app, KeyCode::Char(' '));
    assert!(!app.paused());
    assert!(app.history_inspect().cursor.is_none());
    assert!(
        !readout(&app, 100, 30).contains("t "),
        "{}",
        readout(&app, 100, 30)
    );
}

#[test]
fn while_streaming_the_history_keys_wait_for_a_pause() {
    let dir = TempDir::new("inspect-live");
    let p = Profile::builtin("single-3").unwrap();
    let mut app = demo_streamed(app("single-3", dir.path()), &p, 4);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Left);
    assert!(app.history_inspect().cursor.is_none());
    assert!(app.message().unwrap().text.contains("paused"));
    let hints: Vec<&str> = app.active_keys().iter().map(|k| k.key).collect();
    assert!(!hints.contains(&"←→ +-"), "{hints:?}");
    press(&mut app, KeyCode::Char(' '));
    let hints: Vec<&str> = app.active_keys().iter().map(|k| k.key).collect();
    assert!(hints.contains(&"←→ +-"), "{hints:?}");
}

/// The history's time axis: its first and last labels \[s\].
fn time_axis(app: &App, w: u16, h: u16) -> (f64, f64) {
    let rows = text_of(&history(app, w, h));
    // The row under the plot (the readout's rows, when there are some, come after it).
    let axis = rows
        .iter()
        .rev()
        .find(|r| r.trim_end().ends_with(" s") && !r.trim_start().starts_with('t'))
        .unwrap();
    let numbers: Vec<f64> = axis
        .split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect();
    (numbers[0], *numbers.last().unwrap())
}

#[test]
fn zooming_in_time_keeps_the_cursor_s_row_in_view() {
    let dir = TempDir::new("inspect-zoom");
    let mut app = paused(&dir);
    // 8 samples 2.5 s apart: 0 to 17.5 s.
    // (From 10 s the axis says whole seconds.)
    let whole = time_axis(&app, 140, 40);
    assert!(whole.0 == 0.0 && (whole.1 - 17.5).abs() <= 0.5, "{whole:?}");
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Left);
    press(&mut app, KeyCode::Left);
    press(&mut app, KeyCode::Char('+'));
    press(&mut app, KeyCode::Char('+'));
    // A quarter of the session about row 6 (12.5 s).
    let (a, b) = time_axis(&app, 140, 40);
    assert!((b - a - 17.5 / 4.0).abs() < 0.11, "{a} {b}");
    let t = app.rows()[5].meta.elapsed_s;
    assert!(a <= t && t <= b, "{a} {t} {b}");
    press(&mut app, KeyCode::Char('-'));
    press(&mut app, KeyCode::Char('-'));
    assert_eq!(time_axis(&app, 140, 40), whole);
}

#[test]
fn a_row_s_note_is_marked_on_the_chart_and_read_out() {
    let dir = TempDir::new("inspect-note");
    let mut app = app("single-3", dir.path());
    for (k, scale) in [1.0, 0.9, 0.8, 0.7].into_iter().enumerate() {
        let reading: Vec<String> = [9.17, -4.48, -4.34]
            .iter()
            .map(|v| format!("{:.3}", v * scale))
            .collect();
        let mut values: Vec<&str> = reading.iter().map(String::as_str).collect();
        let note = if k == 2 { "weights on" } else { "" };
        values.extend(["", "", "", note]);
        fill(&mut app, &values);
        press(&mut app, KeyCode::Enter);
    }
    assert_eq!(app.rows().len(), 4);
    assert_eq!(app.rows()[2].meta.note, "weights on");
    press(&mut app, KeyCode::Esc);
    for (w, h) in SIZES {
        let rows = history(&app, w, h);
        let marks = rows[0]
            .iter()
            .filter(|(s, c)| s == "▾" && *c == Color::Magenta)
            .count();
        assert_eq!(marks, 1, "{w}x{h}:\n{}", text_of(&rows).join("\n"));
    }
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Left);
    assert_eq!(app.history_inspect().cursor, Some(2));
    let said = readout(&app, 100, 30);
    assert!(said.contains("note 'weights on'"), "{said}");
}

#[test]
fn the_help_tells_of_inspection_alerts_and_profile_files_where_it_has_room() {
    let dir = TempDir::new("inspect-help");
    let mut app = paused(&dir);
    press(&mut app, KeyCode::Char('?'));
    // The keys at every size (the cursor and zoom are keys of the commands while paused).
    for (w, h) in SIZES {
        let text = crate::support::screen(&app, w, h);
        assert!(
            text.contains("←→ +- history cursor, zoom"),
            "{w}x{h}:\n{text}"
        );
    }
    // The notes on a tall terminal.
    let text = crate::support::screen(&app, 200, 60);
    for line in [
        "←/→ put a cursor on the history: its",
        "A red ALERT line: a T above the",
        "p lists profiles/*.toml, the built-",
    ] {
        assert!(text.contains(line), "{line}\n{text}");
    }
}
