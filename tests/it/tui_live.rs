//! A live stream in the bench app, without a terminal: source events fed into the app give
//! one log row per sample with the warm-started estimate, bad lines are counted, listed and
//! written, link changes show in the header, a tare shifts the next readings, the port
//! prompt asks for a serial source, and the main loop drains a burst with few redraws.

use crate::support::estimator;
use crate::support::{
    START_UNIX_S, TempDir, app, key, logs_in, press, read_csv, screen, tare_anyway, type_text,
};
use crate::support::{six, streaming};
use cablescope::estimate::{Estimate, EstimatorOptions, SlackChoice, Tracker};
use cablescope::model::{Profile, Robot};
use cablescope::session::errors_log::errors_path;
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::protocol::{LineError, Sample};
use cablescope::stream::source::SourceEvent;
use cablescope::tui::mode::Mode;
use cablescope::tui::{Event, LiveSpec, run_loop};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// Far longer than q takes on a loaded machine: only a loop that does not end on q meets it.
const HANG: Duration = Duration::from_secs(60);

fn at_ms(ms: i64) -> OffsetDateTime {
    OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap() + time::Duration::milliseconds(ms)
}

fn sample(line_no: u64, values: &[f64], applied: Option<&[f64]>) -> Event {
    Event::Source(SourceEvent::Sample {
        received: at_ms(line_no as i64),
        line_no,
        sample: Sample {
            device_time: None,
            values: values.to_vec(),
            received_each: Vec::new(),
        },
        applied_n: applied.map(<[f64]>::to_vec),
    })
}

fn bad(line_no: u64) -> Event {
    Event::Source(SourceEvent::BadLine {
        received: at_ms(line_no as i64),
        line_no,
        bytes: b"1.5,2.5".to_vec(),
        error: LineError::FieldCount {
            expected: 3,
            got: 2,
            names: "d1..d3".into(),
        },
        channel: None,
    })
}

#[test]
fn every_streamed_sample_gives_one_row_with_the_warm_started_estimate() {
    let dir = TempDir::new("live-rows");
    let mut app = streaming(dir.path(), LiveSpec::Demo { rate_hz: 50.0 });
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 3);
    // 24 readings 2.5 s apart: a quarter of the sweep, across a sector edge.
    let readings: Vec<_> = (0..24).map(|k| demo.reading(2.5 * k as f64)).collect();
    for (k, r) in readings.iter().enumerate() {
        app.handle(sample(k as u64 + 1, &r.measured_mm, Some(&r.tensions_n)));
    }
    // The Connected event, then the samples.
    assert_eq!(app.source_pending(), 25);
    assert_eq!(app.process_source(None), 25);
    assert_eq!(app.source_pending(), 0);

    // The stream's estimates as the session makes them: one tracker warm-started along the
    // samples (the joint fit agrees with Estimator::estimate's nested one within 1e-6 N,
    // tests/speed_tracking.rs; the panes must show exactly the tracker's).
    let estimator = estimator("single-3", EstimatorOptions::default());
    let mut tracker = Tracker::new();
    let direct: Vec<Estimate> = readings
        .iter()
        .map(|r| {
            tracker
                .estimate(&estimator, &r.measured_mm, &SlackChoice::Auto)
                .unwrap()
                .clone()
        })
        .collect();

    let files = logs_in(dir.path());
    assert_eq!(files.len(), 1, "{files:?}");
    let rows = read_csv(&files[0]);
    assert_eq!(rows.len(), 24, "one row per sample");
    assert_eq!(app.live().unwrap().rows(), 24);
    assert_eq!(app.live().unwrap().not_estimated(), 0);
    for ((row, e), r) in rows.iter().zip(&direct).zip(&readings) {
        assert_eq!(row["source"], "demo");
        assert_eq!(row["status"], "converged");
        assert_eq!(row["d1"], six(r.measured_mm[0]));
        for j in 0..3 {
            assert_eq!(row[&format!("T{}", j + 1)], six(e.tensions_n[j]), "{row:?}");
            assert_eq!(row[&format!("applied_T{}", j + 1)], six(r.tensions_n[j]));
        }
        // The demo's tensions come back within 3 sd; under the profile's model error of 0.564
        // mm a cable pulling less than about 0.8 N does not earn its place (z^2 < 6.63, and
        // tracking releases it at 10.83): it is pinned, the others take its share.
        for j in 0..3 {
            match e.tensions_sd_n[j] {
                Some(sd) => assert!(
                    (e.tensions_n[j] - r.tensions_n[j]).abs() < 3.0 * sd,
                    "T{}: {row:?}",
                    j + 1
                ),
                None => assert!(r.tensions_n[j] < 1.0, "T{}: {row:?}", j + 1),
            }
        }
    }
    // The panes show the last sample's estimate.
    let shown = app.last().unwrap();
    assert!(shown.streamed && shown.logged);
    assert_eq!(shown.estimate.tensions_n, direct[23].tensions_n);
    assert!(
        !app.inputs_changed(),
        "a streamed estimate is not stale input"
    );
    let s = screen(&app, 120, 40);
    assert!(s.contains("source demo · "), "{s}");
    assert!(s.contains("rows 24 · not estimated 0 · bad lines 0"), "{s}");
    assert!(
        s.contains(&format!("T1  {:.3}", direct[23].tensions_n[0])),
        "{s}"
    );
}

#[test]
fn a_fixed_slack_choice_is_used_for_streamed_samples() {
    let dir = TempDir::new("live-slack");
    let mut app = streaming(dir.path(), LiveSpec::Demo { rate_hz: 50.0 });
    // `a`, then the third entry: automatic, cable 1, cable 2.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('a'));
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Down);
    press(&mut app, KeyCode::Enter);
    assert_eq!(*app.slack(), SlackChoice::Fixed(vec![1]));
    // A demo reading with cable 2 driven: the automatic choice would never make it slack, the
    // operator's fixed choice must.
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 5);
    let r = demo.reading(10.0);
    assert!(r.tensions_n[1] > 0.5, "{:?}", r.tensions_n);
    app.handle(sample(1, &r.measured_mm, None));
    app.process_source(None);
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["slack"], "2");
    assert_eq!(rows[0]["T2"], "0.000000");
}

#[test]
fn bad_lines_are_counted_listed_and_written_to_the_errors_log() {
    let dir = TempDir::new("live-bad");
    let mut app = streaming(
        dir.path(),
        crate::support::csv_port("/tmp/no-such-port", 115_200),
    );
    let reading = [9.17, -4.48, -4.34];
    let mut line = 0;
    for k in 0..7 {
        line += 1;
        app.handle(sample(line, &reading, None));
        line += 1;
        app.handle(bad(line));
        if k == 6 {
            line += 1;
            app.handle(sample(line, &reading, None));
        }
    }
    app.process_source(None);
    let live = app.live().unwrap();
    assert_eq!(live.bad_lines(), 7);
    assert_eq!(live.rows(), 8, "bad lines are not rows");
    let listed: Vec<u64> = live.recent_bad().map(|b| b.line_no).collect();
    assert_eq!(listed, [6, 8, 10, 12, 14], "the last five, oldest first");

    let csv = &logs_in(dir.path())[0];
    assert_eq!(read_csv(csv)[0]["source"], "/tmp/no-such-port");
    let errors = std::fs::read_to_string(errors_path(csv)).unwrap();
    assert_eq!(errors.lines().count(), 7, "{errors}");
    assert!(
        errors
            .lines()
            .next()
            .unwrap()
            .ends_with("line 2: expected 3 values (d1..d3), got 2: \"1.5,2.5\""),
        "{errors}"
    );

    let s = screen(&app, 120, 40);
    assert!(s.contains("bad lines 7"), "{s}");
    press(&mut app, KeyCode::Char('w'));
    assert_eq!(app.mode(), &Mode::BadLines);
    let s = screen(&app, 120, 40);
    assert!(
        s.contains("line 14: expected 3 values (d1..d3), got 2"),
        "{s}"
    );
    assert!(s.contains("7 bad lines; every one is in"), "{s}");
    assert!(s.contains(".errors.log"), "{s}");
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode(), &Mode::Normal);
}

#[test]
fn a_disconnect_and_the_reconnect_show_in_the_header() {
    let dir = TempDir::new("live-link");
    let mut app = streaming(
        dir.path(),
        crate::support::csv_port("/tmp/fake-port", 115_200),
    );
    app.handle(sample(1, &[9.17, -4.48, -4.34], None));
    app.process_source(None);
    let s = screen(&app, 80, 24);
    assert!(s.contains("source /tmp/fake-port · 1/s"), "{s}");

    app.handle(Event::Source(SourceEvent::Disconnected(
        "/tmp/fake-port: the device closed the line; retrying every second".into(),
    )));
    app.process_source(None);
    let s = screen(&app, 80, 24);
    assert!(s.contains("disconnected, retrying"), "{s}");
    assert!(s.contains("the device closed the line"), "{s}");
    assert_eq!(app.live().unwrap().rows(), 1);

    app.handle(Event::Source(SourceEvent::Connected(
        "/tmp/fake-port".into(),
    )));
    app.handle(sample(2, &[9.17, -4.48, -4.34], None));
    app.process_source(None);
    let s = screen(&app, 80, 24);
    assert!(!s.contains("disconnected"), "{s}");
    assert!(s.contains("source /tmp/fake-port · 2/s"), "{s}");
    assert!(s.contains("connected again, streaming"), "{s}");
    assert_eq!(app.live().unwrap().rows(), 2, "the stream resumed");
}

#[test]
fn tare_takes_the_current_reading_as_zero_and_is_logged() {
    let dir = TempDir::new("live-tare");
    let mut app = streaming(dir.path(), LiveSpec::Demo { rate_hz: 50.0 });
    let a = [1.0, -0.5, -0.5];
    let b = [1.2, -0.4, -0.7];
    let c = [3.0, -1.0, -2.0];
    app.handle(sample(1, &a, None));
    app.process_source(None);
    tare_anyway(&mut app, 'z');
    app.handle(sample(2, &b, None));
    app.handle(sample(3, &c, None));
    app.process_source(None);
    tare_anyway(&mut app, 'Z');
    app.handle(sample(4, &c, None));
    app.handle(sample(5, &a, None));
    app.process_source(None);

    let rest: Vec<f64> = estimator("single-3", EstimatorOptions::default())
        .rest()
        .eval
        .sensing_mm();
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 5);
    let d = |r: usize, i: usize| rows[r][&format!("d{}", i + 1)].clone();
    for i in 0..3 {
        assert_eq!(d(0, i), six(a[i]), "before the tare: as read");
        assert_eq!(
            d(1, i),
            six(rest[i]),
            "the tared reading is the unloaded shape"
        );
        assert_eq!(d(2, i), six(c[i] - b[i] + rest[i]));
        assert_eq!(d(3, i), six(0.0), "tare straight: the reading is zero");
        assert_eq!(d(4, i), six(a[i] - c[i]));
    }
    assert!(rows[1]["note"].starts_with("tare unloaded: reading 1.200000;"));
    assert!(rows[3]["note"].starts_with("tare straight: reading 3.000000;"));
    assert_eq!(rows[2]["note"], "");
    assert!(app.message().unwrap().text.contains("tare straight"));
}

#[test]
fn tare_without_a_stream_says_what_it_needs() {
    let dir = TempDir::new("live-notare");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('z'));
    assert!(
        app.message()
            .unwrap()
            .text
            .contains("taring needs a stream")
    );
    assert!(app.live().is_none());
}

#[test]
fn the_port_prompt_takes_a_typed_path_and_baud() {
    let dir = TempDir::new("live-port");
    let mut app = app("single-3", dir.path());
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('s'));
    assert!(matches!(app.mode(), Mode::Ports(_)));
    let ctrl_u = KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL);
    app.on_key(ctrl_u);
    type_text(&mut app, "/tmp/cablescope-pty");
    press(&mut app, KeyCode::Tab);
    app.on_key(ctrl_u);
    type_text(&mut app, "96x00");
    press(&mut app, KeyCode::Enter);
    let Mode::Ports(prompt) = app.mode() else {
        panic!("a bad baud keeps the prompt open");
    };
    assert!(prompt.error.as_deref().unwrap().contains("96x00"));
    app.on_key(ctrl_u);
    type_text(&mut app, "9600");
    // A path that does not exist is taken on a second Enter (a link that will appear).
    press(&mut app, KeyCode::Enter);
    let Mode::Ports(prompt) = app.mode() else {
        panic!("a missing path keeps the prompt open");
    };
    assert!(prompt.error.as_deref().unwrap().contains("does not exist"));
    let effects = app.on_key(key(KeyCode::Enter));
    assert_eq!(app.mode(), &Mode::Normal);
    assert_eq!(
        effects.source(),
        Some(&crate::support::csv_port("/tmp/cablescope-pty", 9600))
    );
    assert_eq!(app.live().unwrap().label(), "/tmp/cablescope-pty");
}

#[test]
fn a_burst_of_500_samples_is_drained_with_far_fewer_redraws_and_q_answers_at_once() {
    let dir = TempDir::new("live-burst");
    let mut app = streaming(dir.path(), LiveSpec::Demo { rate_hz: 500.0 });
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let (done, loop_ended) = std::sync::mpsc::channel::<()>();
    let feeder = std::thread::spawn(move || {
        let reading = [9.17, -4.48, -4.34];
        let start = Instant::now();
        for k in 1..=500u64 {
            tx.send(sample(k, &reading, None)).unwrap();
            // 500 a second for a second.
            let due = Duration::from_millis(2 * k);
            std::thread::sleep(due.saturating_sub(start.elapsed()));
        }
        tx.send(Event::Key(key(KeyCode::Char('q')))).unwrap();
        let sent_q = Instant::now();
        // Keep the channel open until the loop has ended: it must end on q, not on a closed
        // channel (a loop that never ends runs into the deadline, the channel then closes).
        let _ = loop_ended.recv_timeout(HANG);
        drop(tx);
        sent_q
    });
    let stats = run_loop(&mut terminal, &mut app, &rx).unwrap();
    let _ = done.send(());
    let sent_q = feeder.join().unwrap();
    let answered = stats.stopped.unwrap().saturating_duration_since(sent_q);
    // q ends the loop. How soon (at most half a frame of estimating stands between a key and
    // its handling) is `CABLESCOPE_BENCH=app_keys cargo bench --bench speed`'s measure: here
    // only a hang fails.
    assert!(answered < HANG, "q took {answered:?}");
    assert!(app.should_quit());
    let live = app.live().unwrap();
    assert_eq!(live.rows(), 500, "every sample logged");
    assert_eq!(read_csv(&logs_in(dir.path())[0]).len(), 500);
    // One draw at the start, then at most one per 33 ms over about a second.
    assert!(stats.draws <= 40, "{} draws for 500 samples", stats.draws);
    assert!(stats.draws >= 2, "the screen followed the stream");
    assert_eq!(stats.events, 501);
}
