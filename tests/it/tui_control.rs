//! Stream control and the prompts (issue 12.3-4), on the app without a terminal: space
//! pauses the panes while rows go on being logged, x stops the stream and returns to the
//! fields, a note typed while streaming marks exactly the next streamed row; the port prompt's
//! first key replaces the pre-filled path, Esc-then-key in a prompt is two keys, q with rows
//! that reached no file asks first, export picks a free name and shows errors in the dialog,
//! and m lists the messages with their times.

use crate::support::streaming;
use crate::support::{
    START_UNIX_S, TempDir, app, fill, key, logs_in, press, read_csv, screen, type_text,
};
use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::protocol::Sample;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Event, LiveSpec};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use time::OffsetDateTime;

/// single-3 streaming the demo (no thread: the samples are handed over by the test), and the
/// demo generator (seed 7) of the samples.
fn streaming_demo(dir: &std::path::Path) -> (App, DemoGenerator) {
    let profile = Profile::builtin("single-3").unwrap();
    (
        streaming(dir, LiveSpec::Demo { rate_hz: 50.0 }),
        DemoGenerator::new(Robot::from_profile(&profile), 7),
    )
}

/// Hands the app `n` demo samples, numbered from `from`, and estimates them.
fn feed(app: &mut App, demo: &mut DemoGenerator, from: u64, n: u64) {
    for k in from..from + n {
        let r = demo.reading(0.5 * k as f64);
        let received = OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap()
            + time::Duration::milliseconds(k as i64 * 20);
        app.handle(Event::Source(SourceEvent::Sample {
            received,
            line_no: k,
            sample: Sample {
                device_time: None,
                values: r.measured_mm.clone(),
                received_each: Vec::new(),
            },
            applied_n: Some(r.tensions_n.clone()),
        }));
    }
    app.process_source(None);
}

#[test]
fn space_pauses_the_panes_while_rows_go_on_being_logged() {
    let dir = TempDir::new("ctl-pause");
    let (mut app, mut demo) = streaming_demo(dir.path());
    feed(&mut app, &mut demo, 1, 5);
    let before = app.last().unwrap().estimate.tensions_n.clone();
    press(&mut app, KeyCode::Char(' '));
    assert!(app.paused());
    feed(&mut app, &mut demo, 6, 10);
    // The log has every row; the panes still show the estimate of row 5.
    assert_eq!(read_csv(&logs_in(dir.path())[0]).len(), 15);
    assert_eq!(app.last().unwrap().estimate.tensions_n, before);
    let s = screen(&app, 80, 24);
    assert!(s.contains("paused"), "{s}");
    assert!(s.contains("rows 15"), "{s}");
    // Resuming shows the newest.
    press(&mut app, KeyCode::Char(' '));
    assert!(!app.paused());
    assert_ne!(app.last().unwrap().estimate.tensions_n, before);
    assert!(!screen(&app, 80, 24).contains("paused"));
}

#[test]
fn x_stops_the_stream_and_returns_to_keyboard_entry() {
    let dir = TempDir::new("ctl-stop");
    let (mut app, mut demo) = streaming_demo(dir.path());
    feed(&mut app, &mut demo, 1, 4);
    let effects = app.on_key(key(KeyCode::Char('x')));
    // The main loop stops the source and hands over the rest; here the test does.
    assert!(effects.stops_source());
    assert_eq!(effects.len(), 1, "asked once");
    app.stop_source();
    assert!(app.live().is_none());
    // The keys stay outside the fields (issue 26: they went into the fields, and a q typed
    // next went into d1): q asks to quit, Tab goes to the readings.
    assert_eq!(app.focus(), None, "still on the commands");
    assert!(app.message().unwrap().text.contains("stopped after 4 rows"));
    assert!(
        app.message()
            .unwrap()
            .text
            .contains("Tab or i to type readings")
    );
    let quit = app.on_key(key(KeyCode::Char('q')));
    assert!(quit.quits(), "q quits (every row is in the log)");
    assert!(
        app.fields().iter().all(|f| f.text.is_empty()),
        "nothing typed"
    );
    // Keyboard entry goes on in the same log.
    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 5);
    assert_eq!(rows[4]["source"], "keyboard");
    assert_eq!(rows[3]["source"], "demo");
}

#[test]
fn a_note_typed_while_streaming_marks_exactly_the_next_streamed_row() {
    let dir = TempDir::new("ctl-note");
    let (mut app, mut demo) = streaming_demo(dir.path());
    feed(&mut app, &mut demo, 1, 3);
    // To the note field (the last one), type, Enter: nothing is estimated from the fields.
    press(&mut app, KeyCode::Char('i'));
    press(&mut app, KeyCode::BackTab);
    type_text(&mut app, "load 2 kg");
    press(&mut app, KeyCode::Enter);
    let m = app.message().unwrap().text.clone();
    assert!(m.contains("goes on the next streamed row"), "{m}");
    assert!(!m.contains("empty"), "{m}");
    assert!(
        app.fields().iter().all(|f| !f.invalid),
        "no field is marked"
    );
    assert_eq!(app.pending_note(), Some("load 2 kg"));
    assert_eq!(
        read_csv(&logs_in(dir.path())[0]).len(),
        3,
        "no row from Enter"
    );
    feed(&mut app, &mut demo, 4, 3);
    let rows = read_csv(&logs_in(dir.path())[0]);
    let notes: Vec<&str> = rows.iter().map(|r| r["note"].as_str()).collect();
    assert_eq!(notes, ["", "", "", "load 2 kg", "", ""]);
    assert!(app.message().unwrap().text.contains("logged on row 4"));
    assert_eq!(app.pending_note(), None);
}

#[test]
fn the_port_prompts_first_key_replaces_the_prefilled_path() {
    let dir = TempDir::new("ctl-port");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('s'));
    let Mode::Ports(prompt) = app.mode() else {
        panic!("the port prompt")
    };
    let prefilled = prompt.path.clone();
    type_text(&mut app, "/tmp/pty-a");
    let Mode::Ports(prompt) = app.mode() else {
        panic!("the port prompt")
    };
    assert_eq!(
        prompt.path, "/tmp/pty-a",
        "replaced, not appended to '{prefilled}'"
    );
    // After the first key, typing appends.
    type_text(&mut app, "b");
    let Mode::Ports(prompt) = app.mode() else {
        panic!("the port prompt")
    };
    assert_eq!(prompt.path, "/tmp/pty-ab");
}

#[test]
fn esc_then_a_key_in_a_prompt_closes_it_and_runs_the_key() {
    let dir = TempDir::new("ctl-alt");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('e'));
    let Mode::Export(prompt) = app.mode() else {
        panic!("the export prompt")
    };
    let path = prompt.path.clone();
    // Esc and `a` typed fast: Alt+a. The path does not get an `a`; the slack picker opens.
    app.on_key(KeyEvent::new(KeyCode::Char('a'), KeyModifiers::ALT));
    assert!(matches!(app.mode(), Mode::Slack(_)), "{:?}", app.mode());
    assert!(!std::path::Path::new(&format!("{path}a")).exists());
}

#[test]
fn export_offers_a_free_name_and_shows_errors_inside_the_dialog() {
    let dir = TempDir::new("ctl-export");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('e'));
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.mode(), &Mode::Normal, "{:?}", app.message());
    let first = app.message().unwrap().text.clone();
    assert!(first.ends_with("-export.csv"), "{first}");
    press(&mut app, KeyCode::Char('e'));
    let Mode::Export(prompt) = app.mode() else {
        panic!("the export prompt")
    };
    assert!(prompt.path.ends_with("-export-2.csv"), "{}", prompt.path);
    // An export to a file that exists: the error is in the dialog.
    app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    let taken = first.rsplit(" to ").next().unwrap().to_string();
    type_text(&mut app, &taken);
    press(&mut app, KeyCode::Enter);
    let Mode::Export(prompt) = app.mode() else {
        panic!("the prompt stays")
    };
    let error = prompt.error.clone().expect("an error in the dialog");
    assert!(error.contains("exists already"), "{error}");
    let s = screen(&app, 80, 24);
    let dialog_row = s
        .lines()
        .position(|l| l.contains("Export the session"))
        .unwrap();
    let error_row = s
        .lines()
        .position(|l| l.contains("exists already"))
        .unwrap();
    let bottom = s
        .lines()
        .skip(dialog_row)
        .position(|l| l.contains('┘'))
        .unwrap()
        + dialog_row;
    assert!(error_row > dialog_row && error_row < bottom, "{s}");
}

/// An app whose log folder is a file: its first estimate (the README reading) reaches no
/// log. Returns the app and that folder.
fn unwritable_app(dir: &TempDir) -> (App, std::path::PathBuf) {
    let blocked = dir.path().join("not-a-dir");
    std::fs::write(&blocked, "x").unwrap();
    let mut app = app("single-3", &blocked);
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    assert!(app.log_error().is_some());
    press(&mut app, KeyCode::Esc);
    (app, blocked)
}

#[test]
fn q_with_rows_that_reached_no_file_asks_first() {
    let dir = TempDir::new("ctl-quit");
    let (mut app, _) = unwritable_app(&dir);
    press(&mut app, KeyCode::Char('q'));
    assert!(!app.should_quit());
    assert_eq!(app.mode(), &Mode::ConfirmQuit);
    assert!(screen(&app, 80, 24).contains("in memory only"));
    // e offers the export; Esc there and q again, then y quits.
    press(&mut app, KeyCode::Char('e'));
    assert!(matches!(app.mode(), Mode::Export(_)));
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('q'));
    press(&mut app, KeyCode::Char('y'));
    assert!(app.should_quit());
}

#[test]
fn after_an_unwritable_log_the_export_goes_elsewhere_and_quit_knows_what_it_saved() {
    let dir = TempDir::new("ctl-quit-export");
    let (mut app, blocked) = unwritable_app(&dir);
    press(&mut app, KeyCode::Char('e'));
    // Not pre-filled inside the folder that could not take the log (issue 26).
    let Mode::Export(prompt) = app.mode() else {
        panic!("{:?}", app.mode())
    };
    assert!(
        !prompt.path.starts_with(blocked.to_str().unwrap()),
        "{}",
        prompt.path
    );
    let out = dir.path().join("saved.csv");
    app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    type_text(&mut app, out.to_str().unwrap());
    press(&mut app, KeyCode::Enter);
    assert!(out.is_file(), "{:?}", app.message());
    // Every row is in the export: q quits at once.
    assert_eq!(app.unsaved_rows(), 0);
    let quit = app.on_key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE));
    assert!(quit.quits());
    // A row after the export is in memory only, and the question says which.
    let mut app = app_after_export(&dir, &out);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('q'));
    assert_eq!(app.mode(), &Mode::ConfirmQuit);
    let s = screen(&app, 100, 30);
    assert!(s.contains("1 row of this session is in memory only"), "{s}");
    assert!(s.contains("(the 1 row before was exported to"), "{s}");
}

/// An app whose log cannot be written, one row exported beside `out`, then one more row.
fn app_after_export(dir: &TempDir, out: &std::path::Path) -> App {
    let (mut app, _) = unwritable_app(dir);
    press(&mut app, KeyCode::Char('e'));
    app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    let again = out.with_file_name("saved-again.csv");
    type_text(&mut app, again.to_str().unwrap());
    press(&mut app, KeyCode::Enter);
    assert!(again.is_file());
    press(&mut app, KeyCode::Tab);
    fill(&mut app, &["4.424", "-2.159", "-2.115"]);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.unsaved_rows(), 1);
    app
}

#[test]
fn m_lists_the_messages_with_their_times() {
    let dir = TempDir::new("ctl-messages");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    for _ in 0..3 {
        press(&mut app, KeyCode::Char('l'));
    }
    press(&mut app, KeyCode::Char('m'));
    assert_eq!(app.mode(), &Mode::Messages(0));
    assert_eq!(app.messages().len(), 4);
    let s = screen(&app, 100, 30);
    let (_, first) = app.messages().iter().next().unwrap();
    let start: String = first.text.chars().take(30).collect();
    assert!(s.contains(&format!("14:05:09  {start}")), "{s}");
    assert!(
        s.contains("14:05:09  new session: the next estimate"),
        "{s}"
    );
    press(&mut app, KeyCode::Char('m'));
    assert_eq!(app.mode(), &Mode::Normal);
    // At most 200 are kept.
    for _ in 0..250 {
        app.on_key(key(KeyCode::Char('x')));
    }
    assert_eq!(app.messages().len(), 200);
}

#[test]
fn r_lists_the_rows_newest_first_and_enter_shows_an_old_one() {
    let dir = TempDir::new("ctl-results");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34", "", "", "", "first"]);
    press(&mut app, KeyCode::Enter);
    fill(&mut app, &["2", "1", "-3"]);
    press(&mut app, KeyCode::Enter);
    let logged = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(logged.len(), 2);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('r'));
    assert_eq!(app.mode(), &Mode::Results(0));
    let s = screen(&app, 100, 30);
    let newest = s
        .lines()
        .position(|l| l.contains("     2  14:05:09"))
        .expect(&s);
    let oldest = s
        .lines()
        .position(|l| l.contains("     1  14:05:09"))
        .expect(&s);
    assert!(newest < oldest, "newest first:\n{s}");
    assert!(s.contains("first"), "the note is listed:\n{s}");
    // Down to the first row, Enter: it is in every pane, marked as old.
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.mode(), &Mode::Normal);
    let shown = app.last().unwrap();
    assert_eq!(shown.old_row, Some(1));
    for j in 0..3 {
        let t = format!("{:.6}", shown.estimate.tensions_n[j]);
        assert_eq!(t, logged[0][&format!("T{}", j + 1)], "the logged estimate");
    }
    assert!(!app.inputs_changed(), "an old row is not stale input");
    let s = screen(&app, 100, 30);
    assert!(s.lines().next().unwrap().contains("row 1 (old)"), "{s}");
    assert!(
        s.contains(&format!("T1  {:.3}", shown.estimate.tensions_n[0])),
        "{s}"
    );
}

#[test]
fn the_help_bar_offers_only_keys_that_do_something() {
    let dir = TempDir::new("ctl-bar");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    app.handle(Event::Resize(160, 48));
    let keys: Vec<&str> = app.active_keys().iter().map(|k| k.key).collect();
    assert!(!keys.contains(&"t"), "no tabs at 160x48: {keys:?}");
    assert!(
        !keys.contains(&"x") && !keys.contains(&"space"),
        "no stream: {keys:?}"
    );
    app.handle(Event::Resize(80, 24));
    app.start_source(LiveSpec::Demo { rate_hz: 50.0 });
    let keys: Vec<&str> = app.active_keys().iter().map(|k| k.key).collect();
    assert!(
        keys.contains(&"t") && keys.contains(&"x") && keys.contains(&"space"),
        "{keys:?}"
    );
}

#[test]
fn a_device_for_the_wrong_profile_turns_the_header_red_and_says_why() {
    use cablescope::stream::protocol::LineError;
    let dir = TempDir::new("ctl-wrong");
    let mut app = app("two-6", dir.path());
    assert!(
        app.start_source(LiveSpec::Demo { rate_hz: 50.0 })
            .source()
            .is_some()
    );
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    for k in 1..=20u64 {
        app.handle(Event::Source(SourceEvent::BadLine {
            received: OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap(),
            line_no: k,
            bytes: b"1.0,2.0,3.0".to_vec(),
            error: LineError::FieldCount {
                expected: 6,
                got: 3,
                names: "d1..d6".into(),
            },
            channel: None,
        }));
    }
    app.process_source(None);
    let s = screen(&app, 80, 24);
    let first = s.lines().next().unwrap();
    assert!(first.contains("lines have 3 values; two-6 needs 6"), "{s}");
}
