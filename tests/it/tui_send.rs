//! Sending to a port from the bench app, without a terminal: `S` opens the send prompt (which
//! port, when there are several, and the text, with `\r` `\n` `\t` escapes); Enter asks the
//! loop to hand the bytes to that port's reader; what the reader says it sent is listed in the
//! line monitor; `^D`/`^R` toggle DTR/RTS, shown in the prompt and the header once the port
//! took them; a refusal (a port not open, a pty without modem lines) is one message line.

use crate::support::{self, TempDir, app, key, press, screen, start_streaming, type_text};
use cablescope::model::Profile;
use cablescope::stream::control::{CommandError, ModemLine, PortCommand};
use cablescope::stream::gauges::{PortDefaults, gauge_ports};
use cablescope::stream::source::SourceEvent;
use cablescope::tui::live::LineRead;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Effect, Effects, Event, LiveSpec};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::time::Duration;
use time::OffsetDateTime;

const SIZES: [(u16, u16); 4] = [(80, 24), (100, 30), (140, 40), (200, 60)];

fn gauges_app(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    let profile = Profile::builtin("single-3").unwrap();
    let specs: Vec<String> = (1..=3)
        .map(|j| format!("d{j}=/dev/gauge{j},format=mitutoyo"))
        .collect();
    let ports = gauge_ports(&specs, &profile, PortDefaults::default()).unwrap();
    start_streaming(
        &mut app,
        LiveSpec::Gauges {
            ports,
            max_skew: Duration::from_millis(100),
        },
    );
    app
}

fn ctrl(app: &mut App, c: char) -> Effects {
    app.handle(Event::Key(KeyEvent::new(
        KeyCode::Char(c),
        KeyModifiers::CONTROL,
    )))
}

/// The one port command `effects` ask the loop for.
fn asked(effects: &Effects) -> (usize, PortCommand) {
    let commands: Vec<_> = effects
        .iter()
        .filter_map(|e| match e {
            Effect::PortCommand { port, command } => Some((*port, command.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(commands.len(), 1, "{effects:?}");
    commands[0].clone()
}

/// The reader of port `port` reporting `command` done (or refused with `outcome`).
fn reported(app: &mut App, port: usize, command: PortCommand, outcome: Result<(), CommandError>) {
    app.handle(Event::Source(SourceEvent::Command {
        at: OffsetDateTime::from_unix_timestamp(support::START_UNIX_S).unwrap(),
        port,
        command,
        outcome,
    }));
    app.process_source(None);
}

fn last_message(app: &App) -> String {
    app.message().map(|m| m.text.clone()).unwrap_or_default()
}

#[test]
fn s_capital_sends_the_typed_text_to_the_chosen_gauge_and_the_monitor_lists_it() {
    let dir = TempDir::new("send-gauge");
    let mut app = gauges_app(&dir);
    press(&mut app, KeyCode::Char('S'));
    let Mode::Send(prompt) = app.mode() else {
        panic!("no send prompt: {:?}", app.mode());
    };
    assert_eq!(
        prompt.ports,
        ["d1 /dev/gauge1", "d2 /dev/gauge2", "d3 /dev/gauge3"]
    );
    press(&mut app, KeyCode::Tab);
    type_text(&mut app, "1\\r");
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(s.contains("Send to a port"), "{w}x{h}:\n{s}");
        assert!(
            s.contains("> d2 /dev/gauge2  DTR ?  RTS ?"),
            "{w}x{h}:\n{s}"
        );
        assert!(s.contains("text  1\\r"), "{w}x{h}:\n{s}");
    }
    let effects = app.handle(Event::Key(key(KeyCode::Enter)));
    let (port, command) = asked(&effects);
    assert_eq!((port, &command), (1, &PortCommand::Send(b"1\r".to_vec())));
    assert_eq!(app.mode(), &Mode::Normal, "Enter sends and closes");

    reported(&mut app, port, command, Ok(()));
    assert_eq!(last_message(&app), "d2 /dev/gauge2: sent \"1\\r\"");
    let sent = app.live().unwrap().monitor().back().unwrap().clone();
    assert_eq!(sent.from, "d2 /dev/gauge2");
    assert_eq!(sent.read, LineRead::Sent("1\\r".into()));
    press(&mut app, KeyCode::Char('L'));
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(s.contains("d2 /dev/gauge2  sent \"1\\r\""), "{w}x{h}:\n{s}");
    }
    press(&mut app, KeyCode::Esc);

    // S again offers the port and text last sent: Enter sends them again.
    press(&mut app, KeyCode::Char('S'));
    let effects = app.handle(Event::Key(key(KeyCode::Enter)));
    assert_eq!(asked(&effects), (1, PortCommand::Send(b"1\r".to_vec())));
}

#[test]
fn dtr_and_rts_toggle_on_the_chosen_port_and_a_refusal_is_one_line() {
    let dir = TempDir::new("send-lines");
    let mut app = gauges_app(&dir);
    press(&mut app, KeyCode::Char('S'));
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    // A port opens with DTR raised: the first toggle drops it; the prompt stays open.
    let (port, command) = asked(&ctrl(&mut app, 'd'));
    assert_eq!(
        (port, &command),
        (2, &PortCommand::Set(ModemLine::Dtr, false))
    );
    assert!(matches!(app.mode(), Mode::Send(_)));
    // Pressed again before the port answered: the other way.
    let (_, again) = asked(&ctrl(&mut app, 'd'));
    assert_eq!(again, PortCommand::Set(ModemLine::Dtr, true));
    reported(&mut app, 2, command, Ok(()));
    reported(
        &mut app,
        2,
        again.clone(),
        Err(CommandError::Modem {
            path: "/dev/gauge3".into(),
            line: ModemLine::Dtr,
            on: true,
            message: "Not a typewriter".into(),
        }),
    );
    let said = last_message(&app);
    assert_eq!(
        said,
        "/dev/gauge3: cannot set DTR on (Not a typewriter); a pseudo-terminal and some adapters have no modem lines"
    );
    assert_eq!(app.live().unwrap().modem_lines(2), [Some(false), None]);
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(
            s.contains("> d3 /dev/gauge3  DTR off  RTS ?"),
            "{w}x{h}:\n{s}"
        );
    }
    press(&mut app, KeyCode::Esc);
    for (w, h) in SIZES[1..].iter().copied() {
        let s = screen(&app, w, h);
        assert!(s.contains("d3 DTR off"), "the header at {w}x{h}:\n{s}");
        assert!(!s.contains("d1 DTR"), "{w}x{h}:\n{s}");
    }
    // The next toggle, from the state the port took, raises it.
    press(&mut app, KeyCode::Char('S'));
    assert_eq!(
        asked(&ctrl(&mut app, 'r')),
        (2, PortCommand::Set(ModemLine::Rts, false))
    );
    assert_eq!(
        asked(&ctrl(&mut app, 'd')),
        (2, PortCommand::Set(ModemLine::Dtr, true))
    );
}

#[test]
fn a_stream_without_a_port_and_a_bad_escape_send_nothing_and_say_why() {
    let dir = TempDir::new("send-none");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('S'));
    assert_eq!(app.mode(), &Mode::Normal);
    assert_eq!(
        last_message(&app),
        "no port to send to: stream from one first (s, or --port)"
    );
    start_streaming(&mut app, LiveSpec::Demo { rate_hz: 50.0 });
    press(&mut app, KeyCode::Char('S'));
    assert_eq!(app.mode(), &Mode::Normal);
    assert!(last_message(&app).starts_with("this stream has no port to send to"));

    let mut app = gauges_app(&dir);
    press(&mut app, KeyCode::Char('S'));
    type_text(&mut app, "Z\\q");
    let effects = app.handle(Event::Key(key(KeyCode::Enter)));
    assert!(effects.is_empty(), "{effects:?}");
    let Mode::Send(prompt) = app.mode() else {
        panic!("closed: {:?}", app.mode());
    };
    assert!(
        prompt
            .error
            .as_deref()
            .unwrap()
            .starts_with("\\q is no escape")
    );
    let s = screen(&app, 80, 24);
    assert!(s.contains("! \\q is no escape"), "{s}");

    // A refusal of the loop (the reader ended) is one line too.
    app.handle(Event::CommandRefused(
        "/dev/gauge1: the port's reader has ended; nothing sent".into(),
    ));
    assert_eq!(
        last_message(&app),
        "/dev/gauge1: the port's reader has ended; nothing sent"
    );
}

#[test]
fn the_send_prompt_80x24() {
    let dir = TempDir::new("send-snap");
    let mut app = gauges_app(&dir);
    press(&mut app, KeyCode::Char('S'));
    type_text(&mut app, "?\\r");
    let text = screen(&app, 80, 24);
    support::snapshots().bind(|| insta::assert_snapshot!("tui_send__the_send_prompt_80x24", text));
}

/// `src/tui/components/send.rs`, unit by unit: the prompt's keys.
mod prompt {
    use cablescope::stream::control::ModemLine;
    use cablescope::tui::components::send::*;
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

    fn press(p: &mut SendPrompt, code: KeyCode, modifiers: KeyModifiers) -> SendAction {
        p.key(KeyEvent::new(code, modifiers))
    }

    #[test]
    fn enter_sends_the_text_with_its_escapes_to_the_chosen_port() {
        let mut p = SendPrompt::new(vec!["d1 /a".into(), "d2 /b".into()], 0, "");
        for c in "1\\r".chars() {
            press(&mut p, KeyCode::Char(c), KeyModifiers::NONE);
        }
        assert_eq!(
            press(&mut p, KeyCode::Tab, KeyModifiers::NONE),
            SendAction::Stay
        );
        assert_eq!(
            press(&mut p, KeyCode::Enter, KeyModifiers::NONE),
            SendAction::Send {
                port: 1,
                bytes: b"1\r".to_vec()
            }
        );
        assert_eq!(
            press(&mut p, KeyCode::Char('d'), KeyModifiers::CONTROL),
            SendAction::Toggle {
                port: 1,
                line: ModemLine::Dtr
            }
        );
        press(&mut p, KeyCode::Up, KeyModifiers::NONE);
        assert_eq!(p.port, 0);
        press(&mut p, KeyCode::Char('u'), KeyModifiers::CONTROL);
        press(&mut p, KeyCode::Char('\\'), KeyModifiers::NONE);
        press(&mut p, KeyCode::Char('q'), KeyModifiers::NONE);
        assert_eq!(
            press(&mut p, KeyCode::Enter, KeyModifiers::NONE),
            SendAction::Stay
        );
        assert!(p.error.as_deref().unwrap().starts_with("\\q is no escape"));
    }
}
