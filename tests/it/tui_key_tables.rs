//! The key tables against what the keys do, in every place the keys go (the fields, the
//! commands, each overlay): every key a table takes changes something (the app's state, or
//! an effect for the loop), it reaches the entry that lists it (no entry is shadowed by an
//! earlier one), and every other key of a wide set (each character and special key with and
//! without Shift, Ctrl, Alt) changes nothing. The keys the help does not name are listed
//! here, so that one more is a decision.

use crate::support::TempDir;
use cablescope::estimate::SlackChoice;
use cablescope::estimate::calibrate::{CalibrateOptions, FitItem, RunRow, calibrate};
use cablescope::model::{Profile, Robot};
use cablescope::session::ExportFilter;
use cablescope::stream::demo::DemoGenerator;
use cablescope::tui::app::ANYWHERE_KEYS;
use cablescope::tui::app::calibration::{Calibrated, Running};
use cablescope::tui::app::{App, AppOptions, commands, entry};
use cablescope::tui::clock::SteppingClock;
use cablescope::tui::components::{
    bad_lines, calibration, driven, export, fit_picker, help, messages, monitor, noise, picker,
    ports, profile_path, quit, results, send, slack, tare,
};
use cablescope::tui::keys::{Key, KeyTable};
use cablescope::tui::message::Level;
use cablescope::tui::mode::Mode;
use cablescope::tui::profiles::{ProfileSource, profile_picker};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::fmt::Debug;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn new_app(dir: &Path) -> App {
    let options = AppOptions {
        log_dir: dir.join("logs"),
        profiles_dir: dir.join("no-profiles-here"),
        ..AppOptions::default()
    };
    let clock = SteppingClock::new(
        time::OffsetDateTime::from_unix_timestamp(1_750_000_000).unwrap(),
        Duration::from_micros(1500),
    );
    App::new(
        Profile::builtin("single-3").unwrap(),
        ProfileSource::BuiltIn("single-3".into()),
        options,
        Box::new(clock),
    )
    .unwrap()
}

/// Three logged rows, the focus back in d1 with a reading typed, and a message said.
fn with_rows(app: &mut App) {
    for readings in [
        ["9.17", "-4.48", "-4.34"],
        ["2", "1", "-3"],
        ["1", "2", "-3"],
    ] {
        for (f, r) in app.fields.iter_mut().zip(readings) {
            f.text = r.to_string();
            f.carried = false;
        }
        app.submit();
    }
    assert_eq!(app.rows.len(), 3, "{:?}", app.message);
    app.fields[0].text = "9.1".into();
    app.fields[0].carried = false;
    app.say(Level::Info, "the message before the key");
}

/// A calibration result of the app's robot (the model error alone, fitted to demo rows).
fn calibration_result(app: &App, dir: &Path, confirm: bool) -> Calibrated {
    let mut demo = DemoGenerator::new(Robot::from_profile(&app.profile), 5);
    let rows: Vec<RunRow> = (0..8)
        .map(|k| {
            let r = demo.reading(f64::from(k) * 0.7);
            RunRow {
                readings_mm: r.measured_mm,
                applied_n: r.tensions_n,
                origin: format!("row {k}"),
            }
        })
        .collect();
    let options = CalibrateOptions {
        fit: Vec::new(),
        ..CalibrateOptions::default()
    };
    let calibration = calibrate(&app.profile, &rows, &options, &mut |_, _| {}).unwrap();
    Calibrated {
        calibration,
        path: dir.join("logs").join("x.calibrated.toml"),
        confirm,
    }
}

/// Where the keys go: how the app is put there, and the table the keys are looked up in.
struct Place {
    name: &'static str,
    enter: fn(&mut App, &Path),
    takes: fn(&App, KeyEvent) -> bool,
}

fn anywhere(key: KeyEvent) -> bool {
    ANYWHERE_KEYS.command(key).is_some()
}

fn places() -> Vec<Place> {
    fn overlay(app: &mut App, mode: Mode) {
        app.focus = None;
        app.mode = mode;
    }
    fn show_calibration(app: &mut App, calibrated: Calibrated) {
        app.calibrated = Some(calibrated);
        overlay(app, Mode::Calibration);
    }
    fn calibration_takes(app: &App, k: KeyEvent) -> bool {
        anywhere(k) || calibration::keys(app).command(k).is_some()
    }
    vec![
        Place {
            name: "fields",
            enter: |_, _| {},
            takes: |_, k| entry::KEYS.command(k).is_some(),
        },
        Place {
            name: "commands",
            enter: |app, _| app.focus = None,
            takes: |_, k| anywhere(k) || commands::command(k).is_some(),
        },
        Place {
            name: "help",
            enter: |app, _| overlay(app, Mode::Help),
            takes: |_, k| anywhere(k) || help::KEYS.command(k).is_some(),
        },
        Place {
            name: "profile picker",
            enter: |app, _| {
                let mut p = profile_picker(&app.options.profiles_dir, &app.origin);
                p.selected = 1;
                overlay(app, Mode::Profiles(p));
            },
            takes: |_, k| anywhere(k) || picker::KEYS.command(k).is_some(),
        },
        Place {
            name: "slack picker",
            enter: |app, _| {
                let mut p = slack::slack_picker(app.robot(), &SlackChoice::Auto);
                p.selected = 1;
                overlay(app, Mode::Slack(p));
            },
            takes: |_, k| anywhere(k) || picker::KEYS.command(k).is_some(),
        },
        Place {
            name: "export prompt",
            enter: |app, dir| {
                let path = dir.join("export.csv").display().to_string();
                let p = export::ExportPrompt::new(path, ExportFilter::All);
                overlay(app, Mode::Export(p));
            },
            takes: |_, k| anywhere(k) || export::KEYS.command(k).is_some(),
        },
        Place {
            name: "profile path prompt",
            enter: |app, _| {
                let p = profile_path::ProfilePathPrompt {
                    path: "profiles/mine.toml".into(),
                    error: None,
                };
                overlay(app, Mode::ProfilePath(p));
            },
            takes: |_, k| anywhere(k) || profile_path::KEYS.command(k).is_some(),
        },
        Place {
            name: "port prompt",
            enter: |app, _| {
                let listed = vec!["/dev/a".into(), "/dev/b".into(), "/dev/c".into()];
                let p = ports::PortPrompt::with_ports(listed, None, Some("/dev/b"), 9600);
                overlay(app, Mode::Ports(p));
            },
            takes: |_, k| anywhere(k) || ports::KEYS.command(k).is_some(),
        },
        Place {
            name: "send prompt",
            enter: |app, _| {
                let listed = vec!["d1 /dev/a".into(), "d2 /dev/b".into()];
                overlay(app, Mode::Send(send::SendPrompt::new(listed, 0, "1\\r")));
            },
            takes: |_, k| anywhere(k) || send::KEYS.command(k).is_some(),
        },
        Place {
            name: "bad lines",
            enter: |app, _| overlay(app, Mode::BadLines),
            takes: |_, k| anywhere(k) || bad_lines::KEYS.command(k).is_some(),
        },
        Place {
            name: "line monitor",
            enter: |app, _| overlay(app, Mode::Monitor(1)),
            takes: |_, k| anywhere(k) || monitor::KEYS.command(k).is_some(),
        },
        Place {
            name: "message log",
            enter: |app, _| overlay(app, Mode::Messages(1)),
            takes: |_, k| anywhere(k) || messages::KEYS.command(k).is_some(),
        },
        Place {
            name: "quit question",
            enter: |app, _| overlay(app, Mode::ConfirmQuit),
            takes: |_, k| anywhere(k) || quit::KEYS.command(k).is_some(),
        },
        Place {
            name: "tare question",
            enter: |app, _| {
                let why = "T1 is 2.61 +- 0.26 N".to_string();
                overlay(
                    app,
                    Mode::ConfirmTare(cablescope::session::TareKind::Unloaded, why),
                );
            },
            takes: |_, k| anywhere(k) || tare::KEYS.command(k).is_some(),
        },
        Place {
            name: "results list",
            enter: |app, _| overlay(app, Mode::Results(1)),
            takes: |_, k| anywhere(k) || results::KEYS.command(k).is_some(),
        },
        Place {
            name: "readings prompt",
            enter: |app, _| {
                let mut p = noise::NoisePrompt::new(None, None, ("a".into(), "b".into()));
                p.text = "0.05".into();
                overlay(app, Mode::Noise(p));
            },
            takes: |_, k| anywhere(k) || noise::KEYS.command(k).is_some(),
        },
        Place {
            name: "driven prompt",
            enter: |app, _| {
                let p = driven::DrivenPrompt::new(&SlackChoice::Driven(vec![1]));
                overlay(app, Mode::Driven(p));
            },
            takes: |_, k| anywhere(k) || driven::KEYS.command(k).is_some(),
        },
        Place {
            name: "calibration setup",
            enter: |app, _| {
                let profile = cablescope::model::Profile::builtin("single-3").unwrap();
                let p = fit_picker::FitPicker::new(&profile, &[FitItem::Mu], 3, 9);
                overlay(app, Mode::CalibrateSetup(p));
            },
            takes: |_, k| anywhere(k) || fit_picker::KEYS.command(k).is_some(),
        },
        Place {
            name: "calibration running",
            enter: |app, _| {
                app.calibrating = Some(Running {
                    id: 1,
                    rows: 3,
                    step: None,
                    fits: None,
                    cancel: Arc::new(AtomicBool::new(false)),
                });
                overlay(app, Mode::Calibration);
            },
            takes: calibration_takes,
        },
        Place {
            name: "calibration result",
            enter: |app, dir| show_calibration(app, calibration_result(app, dir, false)),
            takes: calibration_takes,
        },
        Place {
            name: "calibration question",
            enter: |app, dir| show_calibration(app, calibration_result(app, dir, true)),
            takes: calibration_takes,
        },
    ]
}

/// The table whose keys `place` lists, and each with a check that it is the one found.
fn listed(app: &App, place: &str) -> Vec<(Key, String)> {
    fn keys<C: Copy + PartialEq + Debug>(
        table: &KeyTable<C>,
        found: impl Fn(KeyEvent) -> Option<C>,
    ) -> Vec<(Key, String)> {
        table
            .keys()
            .map(|(key, command)| {
                let reached = found(key.example());
                assert_eq!(
                    reached,
                    Some(command),
                    "{key:?} is shadowed by an earlier entry"
                );
                (key, format!("{command:?}"))
            })
            .collect()
    }
    match place {
        "fields" => keys(&entry::KEYS, |k| entry::KEYS.command(k)),
        "commands" => {
            let mut all = keys(&commands::REPLAY, commands::command);
            all.extend(keys(&commands::COMMANDS, commands::command));
            all
        }
        "help" => keys(&help::KEYS, |k| help::KEYS.command(k)),
        "profile picker" | "slack picker" => keys(&picker::KEYS, |k| picker::KEYS.command(k)),
        "export prompt" => keys(&export::KEYS, |k| export::KEYS.command(k)),
        "port prompt" => keys(&ports::KEYS, |k| ports::KEYS.command(k)),
        "send prompt" => keys(&send::KEYS, |k| send::KEYS.command(k)),
        "profile path prompt" => keys(&profile_path::KEYS, |k| profile_path::KEYS.command(k)),
        "bad lines" => keys(&bad_lines::KEYS, |k| bad_lines::KEYS.command(k)),
        "message log" => keys(&messages::KEYS, |k| messages::KEYS.command(k)),
        "line monitor" => keys(&monitor::KEYS, |k| monitor::KEYS.command(k)),
        "quit question" => keys(&quit::KEYS, |k| quit::KEYS.command(k)),
        "results list" => keys(&results::KEYS, |k| results::KEYS.command(k)),
        "tare question" => keys(&tare::KEYS, |k| tare::KEYS.command(k)),
        "readings prompt" => keys(&noise::KEYS, |k| noise::KEYS.command(k)),
        "driven prompt" => keys(&driven::KEYS, |k| driven::KEYS.command(k)),
        "calibration setup" => keys(&fit_picker::KEYS, |k| fit_picker::KEYS.command(k)),
        _ => {
            let table = calibration::keys(app);
            keys(table, |k| table.command(k))
        }
    }
}

/// What a key can change, as text: two equal texts are the same state.
fn state(app: &App) -> String {
    format!(
        "{:?}",
        (
            (&app.mode, app.focus, app.last_focus, &app.fields),
            (&app.message, app.messages.len(), app.quit),
            (app.projection, app.glyphs, app.view_tab, app.history_cable),
            (app.history_inspect, app.history_chart),
            (&app.slack, app.paused, app.noise_mm, app.model_error_mm),
            (app.rows.len(), app.log_rows(), app.profile.name.as_str()),
            app.last.as_ref().map(|s| (s.old_row, s.at)),
            app.live.as_ref().map(|l| l.label()),
            (
                app.calibrating.as_ref().map(|r| r.id),
                app.calibrated.as_ref().map(|c| c.confirm),
            ),
        )
    )
}

/// A wide set of key presses: every printable ASCII character and a few others, and the
/// special keys, each alone and with Shift, Ctrl, Alt and Ctrl+Alt.
fn every_key() -> Vec<KeyEvent> {
    let mut codes: Vec<KeyCode> = (' '..='~')
        .chain(['é', 'ß', '\n', '\t', '\u{7f}'])
        .map(KeyCode::Char)
        .collect();
    codes.extend([
        KeyCode::Enter,
        KeyCode::Tab,
        KeyCode::BackTab,
        KeyCode::Backspace,
        KeyCode::Esc,
        KeyCode::Up,
        KeyCode::Down,
        KeyCode::Left,
        KeyCode::Right,
        KeyCode::Home,
        KeyCode::End,
        KeyCode::PageUp,
        KeyCode::PageDown,
        KeyCode::Delete,
        KeyCode::Insert,
        KeyCode::F(1),
        KeyCode::F(5),
        KeyCode::F(12),
        KeyCode::Null,
    ]);
    let modifiers = [
        KeyModifiers::NONE,
        KeyModifiers::SHIFT,
        KeyModifiers::CONTROL,
        KeyModifiers::ALT,
        KeyModifiers::CONTROL | KeyModifiers::ALT,
    ];
    codes
        .iter()
        .flat_map(|&c| modifiers.iter().map(move |&m| KeyEvent::new(c, m)))
        .collect()
}

/// The key as the app reads it: an LF (a caliper's, or Ctrl-J in raw mode) is an Enter.
fn as_read(key: KeyEvent) -> KeyEvent {
    let line_feed = key.code == KeyCode::Char('\n')
        || (key.modifiers == KeyModifiers::CONTROL && matches!(key.code, KeyCode::Char('j' | 'J')));
    if line_feed {
        KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE)
    } else {
        key
    }
}

#[test]
fn every_key_a_table_takes_does_something_there() {
    let dir = TempDir::new("key-tables-listed");
    for place in places() {
        let mut probe = new_app(dir.path());
        with_rows(&mut probe);
        (place.enter)(&mut probe, dir.path());
        for (key, command) in listed(&probe, place.name) {
            let mut app = new_app(dir.path());
            with_rows(&mut app);
            (place.enter)(&mut app, dir.path());
            let before = state(&app);
            let effects = app.on_key(key.example());
            assert!(
                !effects.is_empty() || state(&app) != before,
                "{}: {key:?} ({command}) did nothing",
                place.name
            );
        }
    }
}

#[test]
fn no_key_outside_the_tables_does_anything() {
    let dir = TempDir::new("key-tables-unlisted");
    let keys = every_key();
    for place in places() {
        let mut app = new_app(dir.path());
        with_rows(&mut app);
        (place.enter)(&mut app, dir.path());
        let before = state(&app);
        let mut walked = 0;
        for &key in &keys {
            if (place.takes)(&app, as_read(key)) {
                continue;
            }
            let effects = app.on_key(key);
            assert!(
                effects.is_empty() && state(&app) == before,
                "{}: {key:?} is in no table, but it did something",
                place.name
            );
            walked += 1;
        }
        assert!(walked > 200, "{}: only {walked} keys walked", place.name);
    }
}

/// Every key the help does not name, per table: a new one is a decision made here.
#[test]
fn the_keys_the_help_does_not_name_are_these() {
    fn unlisted<C: Debug>(table: &KeyTable<C>) -> Vec<String> {
        table
            .unlisted
            .iter()
            .map(|(k, c)| format!("{k:?} {c:?}"))
            .collect()
    }
    let all: Vec<(&str, Vec<String>)> = vec![
        ("anywhere", unlisted(&ANYWHERE_KEYS)),
        ("fields", unlisted(&entry::KEYS)),
        ("commands", unlisted(&commands::COMMANDS)),
        ("pickers", unlisted(&picker::KEYS)),
        ("export", unlisted(&export::KEYS)),
        ("ports", unlisted(&ports::KEYS)),
        ("send", unlisted(&send::KEYS)),
        ("profile path", unlisted(&profile_path::KEYS)),
        ("bad lines", unlisted(&bad_lines::KEYS)),
        ("messages", unlisted(&messages::KEYS)),
        ("monitor", unlisted(&monitor::KEYS)),
        ("quit", unlisted(&quit::KEYS)),
        ("results", unlisted(&results::KEYS)),
        ("readings", unlisted(&noise::KEYS)),
        ("driven", unlisted(&driven::KEYS)),
        ("calibration setup", unlisted(&fit_picker::KEYS)),
        ("calibrating", unlisted(&calibration::RUNNING_KEYS)),
        ("calibration", unlisted(&calibration::RESULT_KEYS)),
        ("calibration question", unlisted(&calibration::CONFIRM_KEYS)),
    ];
    let text: String = all
        .iter()
        .map(|(name, keys)| format!("{name}: {}\n", keys.join(", ")))
        .collect();
    let expected = "\
anywhere: Ctrl('c') (), Ctrl('C') ()
fields: Alt LeaveThen
commands: Code(BackTab) Fields, Code(Down) Fields, Code(Up) Fields, Code(Esc) ClearMessage
pickers: Code(Char('k')) Up, Code(BackTab) Up, Code(Char('j')) Down, Code(Tab) Down
export: Alt CloseThen, Code(BackTab) Toggle, Code(Backspace) Edit(Delete)
ports: Alt CloseThen, Code(BackTab) Switch, Code(Backspace) Delete, Ctrl('u') Clear, \
Code(Left) Keep, Code(Right) Keep, Code(Home) Keep, Code(End) Keep
send: Alt CloseThen, Code(BackTab) Previous, Code(Up) Previous, Code(Down) Next, \
Code(Backspace) Delete, Ctrl('u') Clear
profile path: Alt CloseThen, Code(Backspace) Edit(Delete)
bad lines: Code(Char('w')) Close
messages: Code(Char('k')) Older, Code(Char('j')) Newer, Code(Char('q')) Close
monitor: Code(Char('k')) Older, Code(Char('j')) Newer, Code(Char('q')) Close
quit: Code(Char('q')) Quit, Code(Char('n')) Stay
results: Code(Char('k')) Up, Code(Char('j')) Down, Code(Char('q')) Close
readings: Alt CloseThen, Code(BackTab) Switch, Code(Up) Switch, Code(Down) Switch, \
Code(Backspace) Delete, Ctrl('u') Clear
driven: Code(Backspace) Delete, Ctrl('u') Clear
calibration setup: Code(Tab) Down, Code(Char('x')) Toggle
calibrating: Code(Char('k')) Cancel, Code(Char('q')) Cancel
calibration: Code(Char('y')) Write, Code(Char('k')) Close, Code(Char('q')) Close
calibration question: Code(Char('k')) Close, Code(Char('q')) Close
";
    assert_eq!(text, expected);
}
