//! The bench app's state without a terminal: typing, moving between fields, Enter giving one
//! estimate and exactly one log row with the right values, invalid fields giving none, the
//! pickers, new logs, exports and a log that cannot be written.

use crate::support::{TempDir, app, app_with, fill, key, logs_in, press, read_csv, type_text};
use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{Profile, Robot};
use cablescope::tui::fields::FieldKind;
use cablescope::tui::layout::Pane;
use cablescope::tui::message::Level;
use cablescope::tui::mode::Mode;
use cablescope::tui::{AppOptions, Event, draw};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

const READING: [f64; 3] = [9.17, -4.48, -4.34];

fn texts(app: &cablescope::tui::App) -> Vec<String> {
    app.fields().iter().map(|f| f.text.clone()).collect()
}

/// `x` as the log writes it: six decimals, never `-0.000000`.
fn six(x: f64) -> String {
    let text = format!("{x:.6}");
    if text == "-0.000000" {
        "0.000000".to_string()
    } else {
        text
    }
}

#[test]
fn focus_starts_in_d1_and_tab_arrows_and_esc_move_it() {
    let dir = TempDir::new("focus");
    let mut app = app("single-3", dir.path());
    // d1 d2 d3, applied T1 T2 T3, note
    assert_eq!(app.fields().len(), 7);
    assert_eq!(app.focus(), Some(0));
    assert_eq!(app.fields()[0].kind, FieldKind::Displacement(0));

    type_text(&mut app, "9.1x7");
    // Tab on a reading with a value: the next empty reading.
    press(&mut app, KeyCode::Tab);
    type_text(&mut app, "-4.48");
    press(&mut app, KeyCode::Down);
    type_text(&mut app, "-4.344");
    press(&mut app, KeyCode::Backspace);
    assert_eq!(app.focus(), Some(2));
    assert_eq!(texts(&app)[..3], ["9.17", "-4.48", "-4.34"]);

    // Back to d1: the first character typed replaces the old value, Backspace edits it.
    press(&mut app, KeyCode::BackTab);
    press(&mut app, KeyCode::Up);
    assert_eq!(app.focus(), Some(0));
    type_text(&mut app, "8.5");
    assert_eq!(app.fields()[0].text, "8.5");
    // (Tab here would estimate: every reading has a value.)
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Backspace);
    assert_eq!(app.fields()[1].text, "-4.4");

    // Up from the first field wraps to the note, which takes any text.
    press(&mut app, KeyCode::BackTab);
    press(&mut app, KeyCode::Up);
    assert_eq!(app.focus(), Some(6));
    type_text(&mut app, "q? ok");
    assert_eq!(app.fields()[6].text, "q? ok");
    assert!(!app.should_quit());
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(0));

    // Esc leaves the fields; Tab comes back to where it left.
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.focus(), None);
    press(&mut app, KeyCode::Char('v'));
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(1));
    assert_eq!(
        app.fields()[1].text,
        "-4.4",
        "command keys must not type into fields"
    );

    // Ctrl-C quits from a field.
    app.on_key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(app.should_quit());
}

#[test]
fn esc_and_a_command_key_typed_together_run_the_command() {
    // A fast Esc then `v` reaches the app as Alt+v (auto -> x-z).
    let dir = TempDir::new("alt");
    let mut app = app("single-3", dir.path());
    type_text(&mut app, "1");
    app.on_key(KeyEvent::new(KeyCode::Char('v'), KeyModifiers::ALT));
    assert_eq!(app.focus(), None);
    assert_eq!(app.projection, cablescope::tui::view::Projection::XZ);
    assert_eq!(app.fields()[0].text, "1");
    app.on_key(KeyEvent::new(KeyCode::Char('i'), KeyModifiers::NONE));
    app.on_key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::ALT));
    assert!(app.should_quit());
}

#[test]
fn enter_estimates_and_writes_exactly_one_row_with_the_estimate() {
    let dir = TempDir::new("enter");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34", "5", "", ""]);
    type_text(&mut app, "T1 = 5 N hung at the tip");
    press(&mut app, KeyCode::Enter);

    let shown = app.last().expect("an estimate is shown");
    assert_eq!(shown.estimate.measured_mm, READING);
    assert!(shown.logged);
    // The paper's reading departs from the model by 0.08 mm RMS: within the profile's model
    // error (0.564 mm, issue 21) a converged fit; at the 0.02 mm noise alone it was flagged.
    let m = app.message().unwrap();
    assert_eq!(m.level, Level::Info, "{m:?}");
    assert_eq!(m.text, "estimate 1 written to session-20250301-140509.csv");
    assert_eq!(shown.estimate.quality.label(), "converged");
    assert_eq!(app.log_rows(), 1);
    // After Enter: back in d1, the note cleared, the readings kept beside their estimate,
    // carried (the next ones typed replace them).
    assert_eq!(app.focus(), Some(0));
    assert_eq!(texts(&app), ["9.17", "-4.48", "-4.34", "5", "", "", ""]);
    assert!(app.fields()[..3].iter().all(|f| f.carried));

    // The same estimate as the estimator gives on its own.
    let profile = Profile::builtin("single-3").unwrap();
    let direct = Estimator::new(Robot::from_profile(&profile), EstimatorOptions::default())
        .unwrap()
        .estimate(&READING, &SlackChoice::Auto, None)
        .unwrap();
    // Paper Table II: applied (5, 0, 0) N.
    assert!(
        (direct.tensions_n[0] - 5.0).abs() < 0.65,
        "{:?}",
        direct.tensions_n
    );
    // Cable 1 alone pulls: cable 3 slack, cable 2 pinned (it does not earn its place).
    assert_eq!(direct.slack_numbers(), [3]);
    assert_eq!(direct.pinned_numbers(), [2]);

    let logs = logs_in(dir.path());
    assert_eq!(logs.len(), 1, "{logs:?}");
    assert_eq!(
        logs[0].file_name().unwrap().to_str().unwrap(),
        "session-20250301-140509.csv"
    );
    assert_eq!(app.log_path(), Some(logs[0].as_path()));
    let text = std::fs::read_to_string(&logs[0]).unwrap();
    assert_eq!(
        text.lines().count(),
        2,
        "header and exactly one row:\n{text}"
    );
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("timestamp,elapsed_s,device_t_s,source,profile,note,d1,d2,d3,T1,T2,T3,")
    );
    assert!(header.ends_with(",twist_deg_7,twist_deg_8,solve_us"));

    let rows = read_csv(&logs[0]);
    let row = &rows[0];
    assert_eq!(row["timestamp"], "2025-03-01T14:05:09.001Z");
    assert_eq!(row["elapsed_s"], "0.002");
    assert_eq!(row["source"], "keyboard");
    assert_eq!(row["profile"], "single-3");
    assert_eq!(row["note"], "T1 = 5 N hung at the tip");
    assert_eq!(
        [&row["d1"], &row["d2"], &row["d3"]],
        ["9.170000", "-4.480000", "-4.340000"]
    );
    for j in 0..3 {
        assert_eq!(
            row[&format!("T{}", j + 1)],
            six(direct.tensions_n[j]),
            "T{}",
            j + 1
        );
    }
    assert_eq!(row["applied_T1"], "5.000000");
    assert_eq!(row["applied_T2"], "");
    assert_eq!(row["applied_T3"], "");
    assert_eq!(row["slack"], "3");
    assert_eq!(row["pinned"], "2");
    assert_eq!(row["model_error_mm"], "0.5640");
    assert_eq!(row["rms_mm"], six(direct.rms_mm));
    assert_eq!(row["status"], "converged");
    assert_eq!(row["tip_x_mm"], six(direct.tip_mm[0]));
    assert_eq!(row["tip_z_mm"], six(direct.tip_mm[2]));
    for (i, d) in direct.disks.iter().enumerate() {
        let n = i + 1;
        assert_eq!(row[&format!("bend_deg_{n}")], six(d.bend_deg), "disk {n}");
        assert_eq!(row[&format!("plane_deg_{n}")], six(d.plane_deg), "disk {n}");
        assert_eq!(row[&format!("twist_deg_{n}")], six(d.twist_deg), "disk {n}");
    }
    assert_eq!(row["solve_us"], "1500");

    // The exact profile beside it.
    let copy = dir.path().join("session-20250301-140509.profile.toml");
    assert_eq!(Profile::from_file(&copy).unwrap(), profile);

    // Enter outside the fields estimates the same readings again: a second row in the same
    // file.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Enter);
    assert_eq!(read_csv(&logs[0]).len(), 2);
    assert_eq!(app.rows().len(), 2);
    assert_eq!(logs_in(dir.path()).len(), 1);
}

#[test]
fn an_invalid_or_empty_field_is_marked_and_nothing_is_estimated() {
    let dir = TempDir::new("invalid");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "1.2.3", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().is_none());
    assert!(app.fields()[1].invalid);
    assert!(!app.fields()[0].invalid && !app.fields()[2].invalid);
    let m = app.message().unwrap();
    assert_eq!(m.level, Level::Error);
    assert_eq!(m.text, "d2: '1.2.3' is not a number; nothing estimated");
    assert!(
        logs_in(dir.path()).is_empty(),
        "no log file without an estimate"
    );

    // The focus goes to the bad reading; editing clears the mark. An empty field is refused
    // too (Enter outside the fields: on the empty reading itself Enter only says so).
    assert_eq!(app.focus(), Some(1));
    for _ in 0..5 {
        press(&mut app, KeyCode::Backspace);
    }
    assert!(!app.fields()[1].invalid);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Enter);
    assert!(app.fields()[1].invalid);
    assert!(app.message().unwrap().text.starts_with("d2 is empty"));
    // A negative applied tension is invalid as well.
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(1));
    type_text(&mut app, "-4.48");
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    type_text(&mut app, "-1");
    press(&mut app, KeyCode::Enter);
    assert!(app.fields()[3].invalid);
    assert!(app.last().is_none());

    // A displacement the robot cannot make is refused by the estimator and marked.
    let mut app2 = app_fresh(&dir);
    fill(&mut app2, &["9.17", "-4.48", "999"]);
    press(&mut app2, KeyCode::Enter);
    assert!(app2.last().is_none());
    assert!(app2.fields()[2].invalid);
    assert!(
        app2.message().unwrap().text.contains("impossible"),
        "{:?}",
        app2.message()
    );
    assert!(logs_in(dir.path()).is_empty());
}

fn app_fresh(dir: &TempDir) -> cablescope::tui::App {
    app("single-3", dir.path())
}

#[test]
fn applied_tensions_show_the_error_of_the_estimate() {
    let dir = TempDir::new("applied");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34", "5", "0", "0"]);
    press(&mut app, KeyCode::Enter);
    let t = app.last().unwrap().estimate.tensions_n.clone();
    let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
    terminal.draw(|f| draw(f, &app)).unwrap();
    let screen = terminal.backend().to_string();
    let t1_line = screen.lines().find(|l| l.contains(" T1 ")).unwrap();
    assert!(
        t1_line.contains(&format!("{:+.3}", t[0] - 5.0)),
        "{t1_line} for T1 = {}",
        t[0]
    );
    let row = &read_csv(&logs_in(dir.path())[0])[0];
    assert_eq!(
        [&row["applied_T1"], &row["applied_T2"], &row["applied_T3"]],
        ["5.000000", "0.000000", "0.000000"]
    );
}

#[test]
fn fixed_slack_cables_are_used_and_logged() {
    let dir = TempDir::new("slack");
    let mut app = app("two-6", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('a'));
    let Mode::Slack(picker) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    // automatic, then one cable of each segment: 3 x 3.
    assert_eq!(picker.items.len(), 10);
    assert_eq!(picker.items[1].0, "cables 1 and 4");
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Enter);
    assert_eq!(*app.slack(), SlackChoice::Fixed(vec![0, 4]));

    // Readings of the two-6 robot with T2 = T6 = 3 N, from the model itself.
    let profile = Profile::builtin("two-6").unwrap();
    let robot = Robot::from_profile(&profile);
    let eq = cablescope::model::solve_equilibrium(
        &robot,
        &[0.0, 3.0, 0.0, 0.0, 0.0, 3.0],
        None,
        &Default::default(),
    )
    .unwrap();
    let readings: Vec<String> = eq
        .eval
        .sensing
        .iter()
        .map(|d| format!("{:.4}", d * 1e3))
        .collect();
    press(&mut app, KeyCode::Tab);
    let refs: Vec<&str> = readings.iter().map(String::as_str).collect();
    fill(&mut app, &refs);
    press(&mut app, KeyCode::Enter);
    let e = &app.last().expect("estimated").estimate;
    assert_eq!(e.slack_numbers(), [1, 5]);
    let row = &read_csv(&logs_in(dir.path())[0])[0];
    assert_eq!(row["slack"], "1;5");
}

#[test]
fn l_starts_a_new_log_file_and_a_new_session() {
    let dir = TempDir::new("newlog");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('l'));
    assert!(app.log_path().is_none());
    assert!(app.rows().is_empty());
    press(&mut app, KeyCode::Enter);
    let logs = logs_in(dir.path());
    // The same second: the second file gets a suffix rather than overwriting the first.
    let names: Vec<&str> = logs
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "session-20250301-140509-2.csv",
            "session-20250301-140509.csv"
        ]
    );
    for log in &logs {
        assert_eq!(read_csv(log).len(), 1, "{log:?}");
    }
    assert!(
        dir.path()
            .join("session-20250301-140509-2.profile.toml")
            .is_file()
    );
}

#[test]
fn export_writes_all_rows_or_only_those_with_a_note() {
    let dir = TempDir::new("export");
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34", "", "", ""]);
    type_text(&mut app, "loaded");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Enter);

    for (filter_presses, name, rows) in [(0, "all.csv", 2), (1, "noted.csv", 1)] {
        press(&mut app, KeyCode::Char('e'));
        assert!(matches!(app.mode(), Mode::Export(_)));
        app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
        let path = dir.path().join(name);
        type_text(&mut app, path.to_str().unwrap());
        for _ in 0..filter_presses {
            press(&mut app, KeyCode::Tab);
        }
        press(&mut app, KeyCode::Enter);
        assert!(matches!(app.mode(), Mode::Normal), "{:?}", app.message());
        let exported = read_csv(&path);
        assert_eq!(exported.len(), rows, "{name}");
        assert_eq!(exported[0]["note"], "loaded");
        assert_eq!(exported[0]["d1"], "9.170000");
    }

    // An existing file is never overwritten: the prompt stays with the error.
    press(&mut app, KeyCode::Char('e'));
    app.on_key(KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL));
    type_text(&mut app, dir.path().join("all.csv").to_str().unwrap());
    press(&mut app, KeyCode::Enter);
    assert!(matches!(app.mode(), Mode::Export(_)));
    assert!(app.message().unwrap().text.contains("exists already"));
    assert_eq!(read_csv(&dir.path().join("all.csv")).len(), 2);
    press(&mut app, KeyCode::Esc);
    assert!(matches!(app.mode(), Mode::Normal));
}

#[test]
fn a_log_that_cannot_be_written_is_reported_and_the_app_keeps_going() {
    let dir = TempDir::new("unwritable");
    // The log directory is a regular file: nothing can be created in it.
    let blocked = dir.path().join("not-a-dir");
    std::fs::write(&blocked, "x").unwrap();
    let mut app = app("single-3", &blocked);
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    let shown = app.last().expect("the estimate is still shown");
    assert!(!shown.logged);
    let m = app.message().unwrap();
    assert_eq!(m.level, Level::Error);
    assert!(m.text.starts_with("NOT LOGGED: "), "{}", m.text);
    assert!(m.text.contains("not-a-dir"), "{}", m.text);
    assert!(app.log_error().is_some());
    let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
    terminal.draw(|f| draw(f, &app)).unwrap();
    assert!(terminal.backend().to_string().contains("NOT WRITTEN"));
    // The next Enter (outside the fields: the same readings) tries again, and the rows are
    // kept for an export.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.rows().len(), 2);
    assert!(!app.should_quit());
}

#[test]
fn a_broken_profile_shows_its_error_and_the_current_one_stays() {
    let dir = TempDir::new("profiles");
    let profiles = dir.path().join("profiles");
    std::fs::create_dir_all(&profiles).unwrap();
    let good = Profile::builtin("single-4").unwrap().to_toml_string();
    std::fs::write(
        profiles.join("a-broken.toml"),
        good.replace("spacing_mm = 30.0", "spacing_mm = \"thirty\""),
    )
    .unwrap();
    std::fs::write(profiles.join("b-mine.toml"), &good).unwrap();
    let options = AppOptions {
        log_dir: dir.path().join("logs"),
        profiles_dir: profiles.clone(),
        ..AppOptions::default()
    };
    let mut app = app_with("single-3", options);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('p'));
    let Mode::Profiles(picker) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    let labels: Vec<&str> = picker.labels().collect();
    assert_eq!(labels.len(), 6, "{labels:?}");
    assert!(labels[0].ends_with("a-broken.toml"));
    assert_eq!(
        &labels[2..],
        [
            "built-in single-3",
            "built-in single-4",
            "built-in two-6",
            "another file: type its path..."
        ]
    );
    assert_eq!(picker.selected, 2, "the current profile is highlighted");
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.profile().name, "single-3");
    let m = app.message().unwrap();
    assert_eq!(m.level, Level::Error);
    assert!(
        m.text.contains("a-broken.toml") && m.text.contains("spacing_mm"),
        "{}",
        m.text
    );
    assert!(m.text.ends_with("(still using single-3)"), "{}", m.text);

    press(&mut app, KeyCode::Char('p'));
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.profile().name, "single-4");
    // four sensing cables, three actuating ones, the note
    assert_eq!(app.fields().len(), 4 + 3 + 1);
    assert_eq!(app.focus(), Some(0));
}

#[test]
fn help_opens_and_closes_and_t_cycles_only_the_tabs_on_screen() {
    let dir = TempDir::new("help");
    let mut app = app("two-6", dir.path());
    press(&mut app, KeyCode::Char('?'));
    assert!(
        matches!(app.mode(), Mode::Help),
        "? opens help from a number field"
    );
    press(&mut app, KeyCode::Esc);
    assert!(matches!(app.mode(), Mode::Normal));
    assert_eq!(app.focus(), Some(0));
    press(&mut app, KeyCode::Esc);

    app.handle(Event::Resize(80, 24));
    assert_eq!(
        cablescope::tui::ui::tabs(&app, 80, 24),
        [Pane::Shape, Pane::Disks, Pane::History]
    );
    for want in [Pane::Disks, Pane::History, Pane::Shape] {
        press(&mut app, KeyCode::Char('t'));
        assert_eq!(app.view_tab, want);
    }
    app.handle(Event::Resize(160, 50));
    assert!(cablescope::tui::ui::tabs(&app, 160, 50).is_empty());
    press(&mut app, KeyCode::Char('t'));
    assert_eq!(app.message().unwrap().text, "every pane is on screen");
    press(&mut app, KeyCode::Char('q'));
    assert!(app.should_quit());
}

#[test]
fn drawing_never_panics_at_any_size_or_mode() {
    let dir = TempDir::new("sizes");
    let mut app = app("two-6", dir.path());
    fill(&mut app, &["3", "-1", "-2", "1", "-0.5", "-0.5"]);
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Enter);
    let modes: [&[KeyCode]; 5] = [
        &[],
        &[KeyCode::Esc, KeyCode::Char('?')],
        &[KeyCode::Esc, KeyCode::Esc, KeyCode::Char('p')],
        &[KeyCode::Esc, KeyCode::Char('a')],
        &[KeyCode::Esc, KeyCode::Char('e')],
    ];
    for keys in modes {
        for &k in keys {
            app.on_key(key(k));
        }
        for w in (1..=130).step_by(7) {
            for h in 1..=45 {
                let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
                terminal.draw(|f| draw(f, &app)).unwrap();
                let screen = terminal.backend().to_string();
                if w < 80 || h < 24 {
                    assert!(
                        w < 20 || h < 3 || screen.contains("enlarge the window"),
                        "{w}x{h}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_poor_fit_is_shown_with_its_reason_and_logged_as_such() {
    let dir = TempDir::new("poor");
    let mut app = app("single-3", dir.path());
    // Every cable shortening by 5 mm: no tensions bend the robot like that.
    fill(&mut app, &["5", "5", "5"]);
    press(&mut app, KeyCode::Enter);
    let e = &app.last().expect("a fit is shown").estimate;
    assert_eq!(e.quality.label(), "poor fit", "{:?}", e.quality);
    let m = app.message().unwrap();
    assert_eq!(m.level, Level::Warning);
    assert!(
        m.text
            .starts_with("poor fit: the readings do not fit: RMS residual "),
        "{}",
        m.text
    );
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    terminal.draw(|f| draw(f, &app)).unwrap();
    let screen = terminal.backend().to_string();
    assert!(
        screen.lines().take(2).any(|l| l.contains("poor fit")),
        "{screen}"
    );
    let row = &read_csv(&logs_in(dir.path())[0])[0];
    assert_eq!(row["status"], "poor fit");
    assert_eq!(row["rms_mm"], format!("{:.6}", e.rms_mm));
}

/// How a caliper or indicator in keyboard mode ends each reading it types.
#[derive(Debug, Clone, Copy)]
enum Terminator {
    Enter,
    Tab,
    /// `\r\n`: crossterm reads the LF after the CR as Ctrl-J (raw mode).
    CrLf,
    /// `\n` alone.
    Lf,
}

fn line_feed() -> KeyEvent {
    KeyEvent::new(KeyCode::Char('j'), KeyModifiers::CONTROL)
}

fn end_reading(app: &mut cablescope::tui::App, t: Terminator) {
    match t {
        Terminator::Enter => press(app, KeyCode::Enter),
        Terminator::Tab => press(app, KeyCode::Tab),
        Terminator::CrLf => {
            press(app, KeyCode::Enter);
            app.on_key(line_feed());
        }
        Terminator::Lf => {
            app.on_key(line_feed());
        }
    }
}

/// Each reading typed as a caliper types it, followed by `t`.
fn caliper(app: &mut cablescope::tui::App, readings: &[&str], t: Terminator) {
    for r in readings {
        type_text(app, r);
        end_reading(app, t);
    }
}

fn readings_of(row: &std::collections::HashMap<String, String>) -> [&str; 3] {
    [&row["d1"], &row["d2"], &row["d3"]].map(String::as_str)
}

fn applied_of(row: &std::collections::HashMap<String, String>) -> [&str; 3] {
    [&row["applied_T1"], &row["applied_T2"], &row["applied_T3"]].map(String::as_str)
}

#[test]
fn a_caliper_s_readings_ended_by_enter_tab_cr_lf_or_lf_log_one_row_each_time() {
    for t in [
        Terminator::Enter,
        Terminator::Tab,
        Terminator::CrLf,
        Terminator::Lf,
    ] {
        let dir = TempDir::new("caliper");
        let mut app = app("single-3", dir.path());
        caliper(&mut app, &["9.17", "-4.48", "-4.34"], t);
        let logs = logs_in(dir.path());
        assert_eq!(logs.len(), 1, "{t:?}: {:?}", app.message());
        let rows = read_csv(&logs[0]);
        assert_eq!(rows.len(), 1, "{t:?}");
        assert_eq!(
            readings_of(&rows[0]),
            ["9.170000", "-4.480000", "-4.340000"],
            "{t:?}"
        );
        assert_eq!(applied_of(&rows[0]), ["", "", ""], "{t:?}");
        assert_eq!(app.focus(), Some(0), "{t:?}: the next reading goes into d1");

        // The next row: each reading replaces the last row's, nothing is appended, and the
        // press after the last reading starts the row after (d1), never an applied tension.
        caliper(&mut app, &["8.5", "-4.1", "-4.2"], t);
        type_text(&mut app, "7.25");
        let rows = read_csv(&logs[0]);
        assert_eq!(rows.len(), 2, "{t:?}: {:?}", app.message());
        assert_eq!(
            readings_of(&rows[1]),
            ["8.500000", "-4.100000", "-4.200000"],
            "{t:?}"
        );
        assert_eq!(applied_of(&rows[1]), ["", "", ""], "{t:?}");
        assert_eq!(app.focus(), Some(0), "{t:?}");
        assert_eq!(texts(&app)[0], "7.25", "{t:?}");
        assert!(
            texts(&app)[3..].iter().all(String::is_empty),
            "{t:?}: {:?}",
            texts(&app)
        );
    }
}

#[test]
fn enter_or_tab_on_a_reading_goes_to_the_next_empty_reading_never_past_the_readings() {
    let dir = TempDir::new("next-empty");
    let mut app = app("single-3", dir.path());
    // d3 first, reached by an explicit move: Enter goes on to the next empty reading, d1,
    // not to applied T1 after it.
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    type_text(&mut app, "-4.34");
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.focus(), Some(0));
    type_text(&mut app, "9.17");
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(1), "d3 has its reading: d2 is next");
    // A terminator on an empty reading neither moves nor estimates, and says why.
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(1));
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.focus(), Some(1));
    assert!(app.last().is_none());
    let m = app.message().unwrap().text.clone();
    assert!(m.starts_with("d2 is empty"), "{m}");
    assert!(logs_in(dir.path()).is_empty());
    // Tab on the last empty reading estimates and logs the row.
    type_text(&mut app, "-4.48");
    press(&mut app, KeyCode::Tab);
    assert!(app.last().is_some(), "{:?}", app.message());
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 1);
    assert_eq!(
        readings_of(&rows[0]),
        ["9.170000", "-4.480000", "-4.340000"]
    );
    assert_eq!(app.focus(), Some(0));

    // The applied tensions and the note are reached by explicit moves only: Down from the
    // last reading, Up or Shift-Tab from the first.
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    assert_eq!(app.fields()[3].kind, FieldKind::Applied(0));
    assert_eq!(app.focus(), Some(3));
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::Up);
    press(&mut app, KeyCode::BackTab);
    assert_eq!(app.focus(), Some(6), "Shift-Tab from d1: the note");
}

#[test]
fn after_a_row_its_readings_stay_selected_and_only_new_readings_make_the_next_row() {
    let dir = TempDir::new("selected");
    let mut app = app("single-3", dir.path());
    caliper(&mut app, &["9.17", "-4.48", "-4.34"], Terminator::Enter);
    assert_eq!(app.log_rows(), 1);
    // The row's readings stay on screen beside its estimate (not dimmed as edited).
    assert_eq!(texts(&app)[..3], ["9.17", "-4.48", "-4.34"]);
    assert!(!app.inputs_changed());
    // A new d1 replaces the old one; d2 and d3 still hold the last row's readings, so Enter
    // goes to d2 instead of estimating with them.
    caliper(&mut app, &["9.2"], Terminator::Enter);
    assert_eq!(app.log_rows(), 1);
    assert_eq!(app.focus(), Some(1));
    assert_eq!(texts(&app)[..3], ["9.2", "-4.48", "-4.34"]);
    // A terminator without a new reading keeps the old one out of the next row.
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(1));
    assert_eq!(app.log_rows(), 1);
    let m = app.message().unwrap().text.clone();
    assert!(
        m.starts_with("d2 still holds the last row's reading"),
        "{m}"
    );
    caliper(&mut app, &["-4.5", "-4.3"], Terminator::Enter);
    let log = logs_in(dir.path())[0].clone();
    let rows = read_csv(&log);
    assert_eq!(rows.len(), 2);
    assert_eq!(
        readings_of(&rows[1]),
        ["9.200000", "-4.500000", "-4.300000"]
    );
    // Backspace edits a selected reading into a new one.
    caliper(&mut app, &["9.2"], Terminator::Enter);
    press(&mut app, KeyCode::Backspace);
    type_text(&mut app, "4");
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.focus(), Some(2));
    assert_eq!(texts(&app)[1], "-4.4");

    // The same readings again, on purpose: Esc, then Enter outside the fields.
    let mut app = app_fresh(&dir);
    caliper(&mut app, &["9.17", "-4.48", "-4.34"], Terminator::Tab);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.log_rows(), 2);
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.focus(), Some(0), "back in the fields at d1");
}

#[test]
fn an_lf_after_a_cr_is_part_of_it_and_an_lf_alone_is_an_enter() {
    let dir = TempDir::new("crlf");
    let mut app = app("single-3", dir.path());
    type_text(&mut app, "9.17");
    press(&mut app, KeyCode::Enter);
    app.on_key(line_feed());
    assert_eq!(app.focus(), Some(1));
    assert!(
        app.message().is_none(),
        "the LF of CR LF is no terminator on the empty d2: {:?}",
        app.message()
    );
    // An LF on its own ends a reading as Enter does: on the empty d2 it says so.
    app.on_key(line_feed());
    assert_eq!(app.focus(), Some(1));
    assert!(
        app.message().unwrap().text.starts_with("d2 is empty"),
        "{:?}",
        app.message()
    );
    type_text(&mut app, "-4.48");
    app.on_key(line_feed());
    assert_eq!(app.focus(), Some(2));
    // The CR LF after the last reading estimates once; the LF leaves d1 alone.
    type_text(&mut app, "-4.34");
    press(&mut app, KeyCode::Enter);
    app.on_key(line_feed());
    assert_eq!(app.log_rows(), 1);
    assert_eq!(app.focus(), Some(0));
    let m = app.message().unwrap().text.clone();
    assert!(m.starts_with("estimate 1 written to "), "{m}");
    // Two CRs are two terminators: the second one, on d2 of the next row, moves nothing.
    type_text(&mut app, "9.2");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.focus(), Some(1));
    assert_eq!(app.log_rows(), 1);
}

#[test]
fn a_refused_reading_gets_the_focus_and_the_next_one_typed_replaces_it() {
    for (bad, good, message) in [
        ("999", "-4.34", "impossible"),
        ("1.2.3", "-4.34", "is not a number"),
    ] {
        let dir = TempDir::new("refused");
        let mut app = app("single-3", dir.path());
        caliper(&mut app, &["9.17", "-4.48", bad], Terminator::Enter);
        assert!(app.last().is_none(), "{bad}");
        assert!(app.fields()[2].invalid, "{bad}");
        assert!(app.message().unwrap().text.contains(message), "{bad}");
        assert_eq!(app.focus(), Some(2), "{bad}");
        caliper(&mut app, &[good], Terminator::Enter);
        assert_eq!(app.log_rows(), 1, "{bad}: {:?}", app.message());
        let rows = read_csv(&logs_in(dir.path())[0]);
        assert_eq!(
            readings_of(&rows[0]),
            ["9.170000", "-4.480000", "-4.340000"]
        );
    }
    // A bad d1 among good readings: the focus goes back to it.
    let dir = TempDir::new("refused-d1");
    let mut app = app("single-3", dir.path());
    caliper(&mut app, &["9.1.7", "-4.48", "-4.34"], Terminator::Tab);
    assert_eq!(app.focus(), Some(0));
    caliper(&mut app, &["9.17"], Terminator::Tab);
    assert_eq!(app.log_rows(), 1, "{:?}", app.message());
}
