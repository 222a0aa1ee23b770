//! A gauge per channel in the bench app, without a terminal: the port prompt takes several
//! ports on its path line, the header shows every port's state, and the rows made while a
//! gauge is out are logged not estimated with the reason while the others go on.

use crate::support::{
    TempDir, app, app_remembering, key, logs_in, press, read_csv, screen, type_text,
};
use cablescope::session::Sample;
use cablescope::stream::ports::{Link, PortState};
use cablescope::stream::protocol::LineError;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Event, LiveSpec};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::Path;
use time::OffsetDateTime;

const SIZES: [(u16, u16); 4] = [(80, 24), (100, 30), (140, 40), (200, 60)];

fn messages(app: &App) -> Vec<String> {
    app.messages().iter().map(|(_, m)| m.text.clone()).collect()
}

/// Three files standing for the gauges' ports (the prompt checks they exist; no thread
/// opens them in these tests).
fn three_ports(dir: &Path) -> Vec<String> {
    (1..=3)
        .map(|k| {
            let p = dir.join(format!("gauge{k}"));
            std::fs::write(&p, "").unwrap();
            p.display().to_string()
        })
        .collect()
}

/// `s` from the commands (Esc leaves the reading fields), the path line as filled in.
fn open_prompt_filled(app: &mut App) {
    press(app, KeyCode::Esc);
    press(app, KeyCode::Char('s'));
    assert!(matches!(app.mode(), Mode::Ports(_)), "{:?}", app.mode());
}

/// `s` from the commands, the path line cleared.
fn open_prompt(app: &mut App) {
    open_prompt_filled(app);
    app.handle(Event::Key(KeyEvent::new(
        KeyCode::Char('u'),
        KeyModifiers::CONTROL,
    )));
}

/// The app's port prompt given `d1=PATH d2=PATH d3=PATH` of `ports` and Enter, connected.
fn connect_three(app: &mut App, ports: &[String]) {
    open_prompt(app);
    type_text(
        app,
        &format!("d1={} d2={} d3={}", ports[0], ports[1], ports[2]),
    );
    app.handle(Event::Key(key(KeyCode::Enter)));
    app.handle(Event::Source(SourceEvent::Connected("gauges".into())));
}

#[test]
fn the_port_prompt_takes_a_gauge_per_channel_separated_by_spaces() {
    let dir = TempDir::new("gauges-prompt");
    let ports = three_ports(dir.path());
    let mut app = app("single-3", dir.path());
    open_prompt(&mut app);
    type_text(
        &mut app,
        &format!(
            "d2={},format=mitutoyo d1={} d3={},baud=9600",
            ports[1], ports[0], ports[2]
        ),
    );
    app.handle(Event::Key(key(KeyCode::Enter)));
    let Some(LiveSpec::Gauges { ports: gauges, .. }) = app.live().map(|l| l.spec().clone()) else {
        panic!(
            "not a gauge per channel: {:?}",
            app.live().map(|l| l.spec())
        );
    };
    let got: Vec<(String, String, u32)> = gauges
        .iter()
        .map(|g| (g.channel.name(), g.format.name().to_string(), g.baud))
        .collect();
    assert_eq!(
        got,
        [
            ("d1".into(), "csv".into(), 115_200),
            ("d2".into(), "mitutoyo".into(), 9600),
            ("d3".into(), "csv".into(), 9600),
        ],
        "in the profile's channel order; the baud line not typed leaves each its format's"
    );
    assert!(
        messages(&app)
            .iter()
            .any(|m| m.starts_with("streaming from d1=")),
        "{:?}",
        messages(&app)
    );

    // Opened again, the prompt offers the gauges in use, as --port takes them.
    press(&mut app, KeyCode::Char('s'));
    let Mode::Ports(prompt) = app.mode() else {
        panic!("no prompt: {:?}", app.mode());
    };
    assert!(
        prompt
            .path
            .starts_with(&format!("d1={},format=csv,baud=115200", ports[0])),
        "{}",
        prompt.path
    );
    assert_eq!(prompt.path.split(' ').count(), 3, "{}", prompt.path);
}

#[test]
fn the_port_prompt_refuses_a_channel_twice_and_a_missing_one_in_one_line() {
    let dir = TempDir::new("gauges-refused");
    let ports = three_ports(dir.path());
    let mut app = app("single-3", dir.path());
    for (typed, says) in [
        (format!("d1={} d1={}", ports[0], ports[1]), "d1".to_string()),
        (format!("d1={} d2={}", ports[0], ports[1]), "d3".to_string()),
        (format!("d1={} d9={}", ports[0], ports[1]), "d9".to_string()),
        (
            format!("d1={},baud=fast d2={} d3={}", ports[0], ports[1], ports[2]),
            "fast".to_string(),
        ),
    ] {
        open_prompt(&mut app);
        type_text(&mut app, &typed);
        app.handle(Event::Key(key(KeyCode::Enter)));
        let Mode::Ports(prompt) = app.mode() else {
            panic!("{typed}: the prompt closed: {:?}", app.mode());
        };
        let error = prompt.error.clone().unwrap_or_default();
        assert!(error.contains(&says), "{typed}: {error}");
        assert!(!error.contains('\n'), "{typed}: {error}");
        for (w, h) in SIZES {
            let s = screen(&app, w, h);
            assert!(s.contains("Serial port"), "{typed} at {w}x{h}:\n{s}");
        }
        press(&mut app, KeyCode::Esc);
        assert!(app.live().is_none());
    }
}

/// [`connect_three`], the three ports live.
fn connect_three_live(app: &mut App, ports: &[String]) {
    connect_three(app, ports);
    app.set_ports(vec![
        state("d1", Link::Live),
        state("d2", Link::Live),
        state("d3", Link::Live),
    ]);
}

fn state(channel: &str, link: Link) -> PortState {
    PortState {
        channel: channel.into(),
        path: format!("/dev/gauge-{channel}"),
        link,
    }
}

fn gauge_sample(app: &mut App, k: i64, values: [f64; 3]) {
    let received = OffsetDateTime::from_unix_timestamp(crate::support::START_UNIX_S).unwrap()
        + time::Duration::milliseconds(400 * k);
    let received_each = values
        .iter()
        .map(|v| v.is_finite().then_some(received))
        .collect();
    app.handle(Event::Source(SourceEvent::Sample {
        received,
        line_no: k as u64 + 1,
        sample: Sample {
            device_time: None,
            values: values.to_vec(),
            received_each,
        },
        applied_n: None,
    }));
    app.process_source(None);
}

#[test]
fn an_unplugged_gauge_is_named_in_the_header_and_its_rows_are_not_estimated() {
    let dir = TempDir::new("gauges-out");
    let ports = three_ports(dir.path());
    let mut app = app("single-3", dir.path());
    connect_three_live(&mut app, &ports);
    let reading = [9.17, -4.48, -4.34];
    gauge_sample(&mut app, 0, reading);
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(s.contains("d1 live, d2 live, d3 live"), "{w}x{h}:\n{s}");
    }

    let since = OffsetDateTime::from_unix_timestamp(crate::support::START_UNIX_S).unwrap()
        + time::Duration::seconds(3725);
    let out = Link::Out {
        since,
        reconnected: false,
    };
    app.set_ports(vec![
        state("d1", Link::Live),
        state("d2", out),
        state("d3", Link::Live),
    ]);
    gauge_sample(&mut app, 1, [9.17, f64::NAN, -4.34]);
    gauge_sample(&mut app, 2, [9.18, f64::NAN, -4.33]);
    let hms = {
        let t = since.to_offset(time::UtcOffset::UTC);
        format!("{:02}:{:02}:{:02}", t.hour(), t.minute(), t.second())
    };
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        let header: String = s.lines().take(2).collect::<Vec<_>>().join("\n");
        assert!(
            header.contains(&format!("d2 OUT {hms}"))
                || header.contains(&format!("d2 OUT since {hms} UTC")),
            "{w}x{h}:\n{s}"
        );
        assert!(header.contains("d1 live"), "{w}x{h}:\n{header}");
        assert!(
            header.contains(&format!("stale since {hms} UTC")) || header.contains("stale"),
            "the estimate before d2 went out is not shown as live, at {w}x{h}:\n{header}"
        );
    }
    assert!(
        messages(&app).iter().any(|m| m.starts_with(&format!(
            "d2 OUT since {hms} UTC (/dev/gauge-d2): its rows are logged not estimated"
        ))),
        "{:?}",
        messages(&app)
    );

    app.set_ports(vec![
        state("d1", Link::Live),
        state("d2", Link::Live),
        state("d3", Link::Live),
    ]);
    gauge_sample(&mut app, 3, reading);
    assert!(!screen(&app, 100, 30).contains("stale"));
    assert!(
        messages(&app)
            .iter()
            .any(|m| m == "d2 live (/dev/gauge-d2) reads again"),
        "{:?}",
        messages(&app)
    );
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 4, "no row lost while d2 was out");
    let reasons: Vec<&str> = rows.iter().map(|r| r["reason"].as_str()).collect();
    assert!(reasons[1].contains("no reading of d2"), "{reasons:?}");
    assert!(reasons[2].contains("no reading of d2"), "{reasons:?}");
    assert!(!reasons[3].contains("no reading"), "{reasons:?}");
    assert_ne!(rows[3]["T1"], "", "the row after d2 came back is estimated");
}

#[test]
fn the_ports_of_a_complete_sample_are_remembered_and_offered_next_time() {
    let dir = TempDir::new("gauges-remember");
    let ports = three_ports(dir.path());
    let settings = dir.path().join("config/cablescope/settings.toml");
    let mut app = app_remembering(dir.path(), &settings);
    open_prompt_filled(&mut app);
    let Mode::Ports(prompt) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    assert!(
        !prompt.path.contains('='),
        "nothing remembered yet: {}",
        prompt.path
    );
    press(&mut app, KeyCode::Esc);
    open_prompt(&mut app);
    type_text(
        &mut app,
        &format!(
            "d1={} d2={},format=mitutoyo d3={}",
            ports[0], ports[1], ports[2]
        ),
    );
    app.handle(Event::Key(key(KeyCode::Enter)));
    app.handle(Event::Source(SourceEvent::Connected("gauges".into())));
    // A sample without d2's reading does not show that the ports work together.
    gauge_sample(&mut app, 0, [9.17, f64::NAN, -4.34]);
    assert!(!settings.exists());
    gauge_sample(&mut app, 1, [9.17, -4.48, -4.34]);
    let text = std::fs::read_to_string(&settings).unwrap();
    assert_eq!(text.matches("[[port]]").count(), 3, "{text}");
    assert!(text.contains("format = \"mitutoyo\""), "{text}");

    // The next app offers them on the prompt's path line, as --port takes them.
    let mut next = app_remembering(dir.path(), &settings);
    open_prompt_filled(&mut next);
    let Mode::Ports(prompt) = next.mode() else {
        panic!("{:?}", next.mode());
    };
    assert_eq!(
        prompt.path,
        format!(
            "d1={},format=csv,baud=115200,bits=8,parity=none,stop=1 \
             d2={},format=mitutoyo,baud=9600,bits=8,parity=none,stop=1 \
             d3={},format=csv,baud=115200,bits=8,parity=none,stop=1",
            ports[0], ports[1], ports[2]
        )
    );
    for (w, h) in SIZES {
        let s = screen(&next, w, h);
        assert!(s.contains("path  "), "{w}x{h}:\n{s}");
    }
    // Enter takes them as they are.
    next.handle(Event::Key(key(KeyCode::Enter)));
    assert!(
        matches!(next.live().map(|l| l.spec()), Some(LiveSpec::Gauges { ports, .. }) if ports.len() == 3)
    );
}

#[test]
fn a_single_port_is_remembered_with_its_baud() {
    let dir = TempDir::new("gauges-remember-one");
    let ports = three_ports(dir.path());
    let settings = dir.path().join("settings.toml");
    let mut app = app_remembering(dir.path(), &settings);
    open_prompt(&mut app);
    type_text(&mut app, &ports[0]);
    press(&mut app, KeyCode::Tab);
    app.handle(Event::Key(KeyEvent::new(
        KeyCode::Char('u'),
        KeyModifiers::CONTROL,
    )));
    type_text(&mut app, "9600");
    press(&mut app, KeyCode::Enter);
    assert!(app.live().is_some(), "{:?}", app.mode());
    crate::support::stream_sample(&mut app, 0, &[9.17, -4.48, -4.34], None);
    app.process_source(None);
    let mut next = app_remembering(dir.path(), &settings);
    open_prompt_filled(&mut next);
    let Mode::Ports(prompt) = next.mode() else {
        panic!("{:?}", next.mode());
    };
    assert_eq!(
        (prompt.path.as_str(), prompt.baud.as_str()),
        (ports[0].as_str(), "9600")
    );
}

#[test]
fn a_broken_settings_file_is_one_line_in_the_message_log_and_is_never_overwritten() {
    let dir = TempDir::new("gauges-broken");
    let ports = three_ports(dir.path());
    let settings = dir.path().join("settings.toml");
    let broken = "[[port]]\npath = \"/dev/ttyUSB0\"\nbaud = \"fast\"\n";
    std::fs::write(&settings, broken).unwrap();
    let mut app = app_remembering(dir.path(), &settings);
    let said: Vec<String> = messages(&app)
        .into_iter()
        .filter(|m| m.contains("settings.toml"))
        .collect();
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(said[0].contains("the settings are not used"), "{said:?}");
    assert!(!said[0].contains('\n'));

    // The app works: the prompt takes ports, a whole sample is estimated and logged.
    connect_three(&mut app, &ports);
    gauge_sample(&mut app, 0, [9.17, -4.48, -4.34]);
    gauge_sample(&mut app, 1, [9.17, -4.48, -4.34]);
    assert_eq!(read_csv(&logs_in(dir.path())[0]).len(), 2);
    assert_eq!(std::fs::read_to_string(&settings).unwrap(), broken);
    let said = messages(&app)
        .iter()
        .filter(|m| m.contains("settings.toml"))
        .count();
    assert_eq!(said, 1, "{:?}", messages(&app));
    for (w, h) in SIZES {
        assert!(screen(&app, w, h).contains("d1=") || w < 100);
    }
}

#[test]
fn the_help_says_how_to_type_several_ports() {
    let dir = TempDir::new("gauges-help");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('?'));
    // The notes where the help has room for them; the key everywhere.
    let s = screen(&app, 200, 60);
    assert!(s.contains("d1=PATH d2=PATH ..."), "{s}");
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(s.contains("s/S serial port(s)/send"), "{w}x{h}:\n{s}");
    }
}

/// A bad line of the gauge of channel `channel` (sensing, 0-based), as the source gives it.
fn bad_line(app: &mut App, k: i64, channel: usize, bytes: &[u8], error: LineError) {
    let received = OffsetDateTime::from_unix_timestamp(crate::support::START_UNIX_S).unwrap()
        + time::Duration::milliseconds(400 * k);
    app.handle(Event::Source(SourceEvent::BadLine {
        received,
        line_no: k as u64 + 1,
        bytes: bytes.to_vec(),
        error,
        channel: Some(cablescope::model::ChannelKind::Sensing(channel)),
    }));
    app.process_source(None);
}

#[test]
fn the_line_monitor_lists_every_line_with_its_time_port_and_how_it_was_read() {
    let dir = TempDir::new("gauges-monitor");
    let ports = three_ports(dir.path());
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('L'));
    assert_eq!(app.mode(), &Mode::Monitor(0));
    assert!(screen(&app, 100, 30).contains("no stream: start with --demo"));
    press(&mut app, KeyCode::Esc);

    connect_three_live(&mut app, &ports);
    gauge_sample(&mut app, 0, [9.17, -4.48, -4.34]);
    bad_line(
        &mut app,
        1,
        1,
        b"01B+0000.000",
        LineError::Device("Mitutoyo status B".into()),
    );
    bad_line(
        &mut app,
        2,
        2,
        b"01A+00x0.000",
        LineError::NotANumber {
            field: 1,
            text: "01A+00x0.000".into(),
        },
    );
    press(&mut app, KeyCode::Char('L'));
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(
            s.contains("Line monitor (5 of the last 500)"),
            "{w}x{h}:\n{s}"
        );
        assert!(
            s.contains("14:05:09.000  d1 /dev/gauge-d1  value 9.17"),
            "{w}x{h}:\n{s}"
        );
        assert!(s.contains("d3 /dev/gauge-d3  value -4.34"), "{w}x{h}:\n{s}");
        assert!(
            s.contains("d2 /dev/gauge-d2  device error"),
            "{w}x{h}:\n{s}"
        );
        assert!(
            s.contains("d3 /dev/gauge-d3  bad line \"01A+00x0.000\""),
            "{w}x{h}:\n{s}"
        );
    }
    // Up scrolls to older lines: the newest leaves the bottom.
    press(&mut app, KeyCode::Up);
    assert_eq!(app.mode(), &Mode::Monitor(1));
    assert!(!screen(&app, 100, 30).contains("bad line"));
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode(), &Mode::Normal);

    // Bounded: the last 500 lines (a sample of three gauges is three lines).
    for k in 3..300 {
        gauge_sample(&mut app, k, [9.17, -4.48, -4.34]);
    }
    let live = app.live().unwrap();
    assert_eq!(live.monitor().len(), 500);
    assert_eq!(app.live().unwrap().rows(), 298);
    press(&mut app, KeyCode::Char('L'));
    let s = screen(&app, 100, 30);
    assert!(s.contains("Line monitor (500 of the last 500)"), "{s}");
}

#[test]
fn the_line_monitor_shows_a_port_of_every_channel_one_line_a_sample() {
    let dir = TempDir::new("monitor-one");
    let mut app = crate::support::streaming(
        dir.path(),
        crate::support::csv_port("/tmp/fake-port", 115_200),
    );
    crate::support::stream_sample(&mut app, 0, &[9.17, -4.48, -4.34], None);
    app.process_source(None);
    press(&mut app, KeyCode::Char('L'));
    let s = screen(&app, 80, 24);
    assert!(
        s.contains("/tmp/fake-port  value d1=9.17 d2=-4.48 d3=-4.34"),
        "{s}"
    );
}

#[test]
fn the_apps_command_line_takes_the_device_options_of_stream_with_their_meaning() {
    use crate::support::run_cli;
    let gauges = ["--port", "d1=/a", "--port", "d2=/b", "--port", "d3=/c"];
    let with = |more: &[&'static str]| -> Vec<&'static str> { [&gauges[..], more].concat() };
    for (args, says) in [
        (
            with(&["--max-skew-ms", "0"]),
            "--max-skew-ms must be from 0.1 to 60000 ms (got 0)",
        ),
        (
            with(&["--format", "morse"]),
            "--format morse: unknown format",
        ),
        (
            with(&["--poll", "100"]),
            "a csv device sends on its own and has no request to poll it with",
        ),
        (
            with(&["--data-bits", "9"]),
            "--data-bits must be 5, 6, 7 or 8 (got 9)",
        ),
        (
            vec!["--port", "/a", "--poll", "100"],
            "--poll is for a gauge per channel (--port CH=PATH ...), not a port of every channel",
        ),
        (
            vec!["--port", "/a", "--format", "mitutoyo"],
            "--format mitutoyo sends one reading a line: give a port per channel",
        ),
        (
            vec!["--demo", "--format", "csv"],
            "--format is of --port, not of --demo",
        ),
        (
            vec!["--parity", "even", "stream", "--demo"],
            "--parity before a subcommand is the bench app's: give it after stream",
        ),
    ] {
        let (code, out, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // Taken: the app goes as far as asking for a terminal.
    for args in [
        with(&[
            "--format",
            "mitutoyo",
            "--poll",
            "100",
            "--max-skew-ms",
            "50",
        ]),
        vec![
            "--port",
            "/a",
            "--data-bits",
            "7",
            "--parity",
            "even",
            "--stop-bits",
            "2",
        ],
        vec!["--format", "sylvac", "--poll", "20"],
    ] {
        let (code, out, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains("needs a terminal"), "{args:?}: {err}");
    }
}

#[test]
fn the_port_prompt_opens_ports_as_the_command_line_says_unless_its_line_says_otherwise() {
    use cablescope::stream::formats::DeviceFormat;
    use cablescope::stream::gauges::PortDefaults;
    use cablescope::stream::serial::Parity;
    use cablescope::stream::spec::PortOptions;
    use std::time::Duration;
    let dir = TempDir::new("gauges-options");
    let ports = three_ports(dir.path());
    let options = |format| PortOptions {
        defaults: PortDefaults {
            format,
            poll: Some(Duration::from_millis(100)),
            parity: Some(Parity::Odd),
            ..PortDefaults::default()
        },
        max_skew: Duration::from_millis(50),
    };
    let mut app = crate::support::app_with(
        "single-3",
        cablescope::tui::AppOptions {
            log_dir: dir.path().to_path_buf(),
            profiles_dir: dir.path().join("no-profiles-here"),
            ports: options(DeviceFormat::Mitutoyo),
            ..Default::default()
        },
    );
    open_prompt(&mut app);
    type_text(
        &mut app,
        &format!(
            "d1={} d2={},format=sylvac,poll=20 d3={}",
            ports[0], ports[1], ports[2]
        ),
    );
    app.handle(Event::Key(key(KeyCode::Enter)));
    let Some(LiveSpec::Gauges {
        ports: gauges,
        max_skew,
    }) = app.live().map(|l| l.spec().clone())
    else {
        panic!("{:?}", app.live().map(|l| l.spec()));
    };
    assert_eq!(max_skew, Duration::from_millis(50));
    let got: Vec<(&str, u32, String, Option<Duration>)> = gauges
        .iter()
        .map(|g| (g.format.name(), g.baud, g.framing.label(), g.poll))
        .collect();
    let ms = |n| Some(Duration::from_millis(n));
    assert_eq!(
        got,
        [
            ("mitutoyo", 9600, "8O1".to_string(), ms(100)),
            ("sylvac", 4800, "7O2".to_string(), ms(20)),
            ("mitutoyo", 9600, "8O1".to_string(), ms(100)),
        ]
    );

    // One port of every channel takes the command line's framing (its poll is a gauge's).
    let mut app = crate::support::app_with(
        "single-3",
        cablescope::tui::AppOptions {
            log_dir: dir.path().to_path_buf(),
            ports: options(DeviceFormat::Csv),
            ..Default::default()
        },
    );
    open_prompt(&mut app);
    type_text(&mut app, &ports[0]);
    app.handle(Event::Key(key(KeyCode::Enter)));
    let Some(LiveSpec::Serial { framing, baud, .. }) = app.live().map(|l| l.spec().clone()) else {
        panic!("{:?}", app.live().map(|l| l.spec()));
    };
    assert_eq!((baud, framing.label()), (115_200, "8O1".to_string()));
}

#[test]
fn a_silent_gauge_is_named_in_the_header_and_the_message_log() {
    let dir = TempDir::new("gauges-silent");
    let ports = three_ports(dir.path());
    let mut app = app("single-3", dir.path());
    connect_three_live(&mut app, &ports);
    let since = OffsetDateTime::from_unix_timestamp(crate::support::START_UNIX_S).unwrap();
    app.set_ports(vec![
        state("d1", Link::Live),
        state("d2", Link::Silent { since }),
        state("d3", Link::Live),
    ]);
    for (w, h) in SIZES[1..].iter().copied() {
        let s = screen(&app, w, h);
        assert!(
            s.contains("d2 silent since 14:05:09 UTC") || s.contains("d2 silent 14:05:09"),
            "{w}x{h}:\n{s}"
        );
    }
    assert!(
        messages(&app).iter().any(|m| m
            == "d2 silent since 14:05:09 UTC (/dev/gauge-d2): nothing received; the samples \
                wait for its next reading"),
        "{:?}",
        messages(&app)
    );
    assert!(app.stale_since().is_none(), "a silent gauge is not out");
}
