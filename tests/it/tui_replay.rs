//! A replay in the bench app, without a terminal: the new session log keeps the recorded rows'
//! notes, applied tensions and original timestamps exactly as `replay --headless` does; pause,
//! step and seek move `row k of N` and no recorded row reaches the new log twice (rows a
//! forward seek jumps over are named, never logged). And `k`'s calibration as the main loop
//! runs it: its progress (iteration, chi2) in the overlay, its result, Esc cancelling it
//! (the result discarded), and a stream logged meanwhile.

use crate::support::{Recorded, recorded_log};
use crate::support::{START_UNIX_S, TempDir, app, key, logs_in, press, read_csv, screen};
use cablescope::cli::replay::replay_headless;
use cablescope::estimate::EstimatorOptions;
use cablescope::estimate::calibrate::CalibrateError;
use cablescope::model::{Profile, Robot};
use cablescope::session::Sample;
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::calibration_job::CalibrationReport;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, Event, LiveSpec, run_loop, run_loop_with};
use crossterm::event::KeyCode;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use time::OffsetDateTime;

/// A session log of `n` demo rows of single-3 recorded `spacing_s` apart, with the applied
/// tensions, a device time, and a note on every seventh row; written in `dir` (with its
/// profile copy). Returns its path.
fn recorded(dir: &Path, n: usize, spacing_s: f64) -> PathBuf {
    let rows = (0..n).map(|i| {
        let t = i as f64 * spacing_s;
        Recorded {
            at_s: t,
            demo_t: 2.0 + 0.37 * i as f64,
            device_t: 1000.0 + t,
            note: if i % 7 == 3 {
                format!("event {i}, weight added")
            } else {
                String::new()
            },
        }
    });
    recorded_log(dir, "/dev/ttyUSB0", START_UNIX_S - 86_400, 3, rows)
}

/// The app replaying `log` at `speed` (no thread: the app feeds the rows).
fn replaying(logs: &Path, log: &Path, speed: f64) -> App {
    let mut app = app("single-3", logs);
    let effects = app.start_source(LiveSpec::Replay {
        log: log.to_path_buf(),
        speed,
    });
    assert!(effects.source().is_none(), "a replay starts no thread");
    assert!(app.replaying(), "{:?}", app.message());
    app
}

/// Feeds the replay until its last row (bounded: the test clock moves on every reading).
fn feed_to_end(app: &mut App) {
    for _ in 0..100_000 {
        if app.live().unwrap().replay().unwrap().finished() {
            return;
        }
        app.feed_replay(None);
    }
    panic!("the replay did not reach its end");
}

fn only_log(dir: &Path) -> Vec<HashMap<String, String>> {
    let logs = logs_in(dir);
    assert_eq!(logs.len(), 1, "{logs:?}");
    read_csv(&logs[0])
}

/// The columns the recording says of a reading, as both replays must keep them.
const KEPT: &[&str] = &[
    "timestamp",
    "elapsed_s",
    "device_t_s",
    "source",
    "note",
    "d1",
    "d2",
    "d3",
    "applied_T1",
    "applied_T2",
    "applied_T3",
];

#[test]
fn the_new_log_keeps_notes_applied_tensions_and_timestamps_as_headless_does() {
    let dir = TempDir::new("replay-keeps");
    let log = recorded(&dir.path().join("rec"), 15, 0.05);
    let source = read_csv(&log);
    assert_eq!(source[3]["note"], "event 3, weight added");
    assert!(!source[0]["applied_T1"].is_empty());

    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    feed_to_end(&mut app);
    let replayed = only_log(&logs);
    assert_eq!(replayed.len(), source.len());
    for (i, (new, old)) in replayed.iter().zip(&source).enumerate() {
        for col in KEPT {
            assert_eq!(new[*col], old[*col], "row {} column {col}", i + 1);
        }
        // The estimate is new and the same robot's: the tensions agree with the recording's.
        for j in 1..=3 {
            let (a, b): (f64, f64) = (
                new[&format!("T{j}")].parse().unwrap(),
                old[&format!("T{j}")].parse().unwrap(),
            );
            assert!((a - b).abs() < 1e-3, "row {} T{j}: {a} vs {b}", i + 1);
        }
    }
    let msg = app.message().unwrap().text.clone();
    assert_eq!(msg, "replay finished: 15 rows, 15 in the new log");
    assert!(screen(&app, 120, 40).contains("row 15 of 15"));

    // `replay --headless` keeps exactly the same of each row.
    let headless = dir.path().join("headless.csv");
    replay_headless(
        &log,
        &Profile::builtin("single-3").unwrap(),
        &headless,
        false,
        EstimatorOptions::default(),
        &cablescope::estimate::SlackChoice::Auto,
    )
    .unwrap();
    let headless = read_csv(&headless);
    assert_eq!(headless.len(), replayed.len());
    for (i, (app_row, batch_row)) in replayed.iter().zip(&headless).enumerate() {
        for col in KEPT {
            assert_eq!(app_row[*col], batch_row[*col], "row {} column {col}", i + 1);
        }
    }
}

/// The replay reads each row again from the file as it feeds it: a recording cut short under
/// it pauses the replay at the first row it no longer has, says so, and the new log keeps
/// every row fed before.
#[test]
fn a_recording_cut_short_during_the_replay_pauses_it_and_keeps_the_rows_fed() {
    let dir = TempDir::new("replay-cut");
    let log = recorded(&dir.path().join("rec"), 15, 0.05);
    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    // The header and the first 7 rows are left.
    let text = std::fs::read_to_string(&log).unwrap();
    let kept: String = text.split_inclusive('\n').take(8).collect();
    std::fs::write(&log, kept).unwrap();
    for _ in 0..100 {
        app.feed_replay(None);
    }
    let replay = app.live().unwrap().replay().unwrap();
    assert!(replay.paused() && !replay.finished());
    assert_eq!(replay.position(), 7);
    let msg = app.message().unwrap().text.clone();
    assert!(
        msg.starts_with("replay paused before row 8: ")
            && msg.ends_with("line 9 changed since the replay read it"),
        "{msg}"
    );
    drop(app);
    let replayed = only_log(&logs);
    let source = read_csv(&log);
    assert_eq!(replayed.len(), 7);
    for (new, old) in replayed.iter().zip(&source) {
        assert_eq!(new["d1"], old["d1"]);
        assert_eq!(new["note"], old["note"]);
    }
}

#[test]
fn pause_step_and_seek_move_row_k_of_n_and_no_row_is_logged_twice() {
    let dir = TempDir::new("replay-seek");
    let log = recorded(&dir.path().join("rec"), 40, 0.05);
    let source = read_csv(&log);
    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    press(&mut app, KeyCode::Esc);
    // Paused before the first row: nothing is fed.
    press(&mut app, KeyCode::Char(' '));
    assert!(app.paused());
    assert_eq!(app.feed_replay(None), 0);
    let s = screen(&app, 120, 40);
    assert!(s.contains("row 0 of 40") && s.contains("paused"), "{s}");
    for _ in 0..5 {
        press(&mut app, KeyCode::Char('.'));
    }
    assert_eq!(app.feed_replay(None), 0, "paused: no row is fed");
    assert!(screen(&app, 120, 40).contains("row 5 of 40"));
    assert_eq!(app.log_rows(), 5);
    // The message follows the step (it does not keep the row the replay was paused at).
    assert_eq!(
        app.message().unwrap().text,
        "paused at row 5 of 40: . , step, space resumes"
    );

    // 10 % of 40 rows on: row 9, rows 6-8 skipped and said so.
    press(&mut app, KeyCode::Char(']'));
    assert!(screen(&app, 120, 40).contains("row 9 of 40"));
    assert_eq!(
        app.message().unwrap().text,
        "seek to row 9 of 40: rows 6-8 skipped, not in the new log"
    );
    assert_eq!(app.log_rows(), 6);
    // Back: rows 5 and 4 are shown again, not logged again.
    press(&mut app, KeyCode::Char('['));
    assert!(screen(&app, 120, 40).contains("row 5 of 40"));
    press(&mut app, KeyCode::Char(','));
    assert!(screen(&app, 120, 40).contains("row 4 of 40"));
    assert_eq!(
        app.message().unwrap().text,
        "paused at row 4 of 40, not logged (the new log only moves forward): . , step, space resumes"
    );
    assert_eq!(app.log_rows(), 6);
    let shown = app.last().unwrap();
    let d1: f64 = source[3]["d1"].parse().unwrap();
    assert!(shown.streamed);
    assert_eq!(
        format!("{:.6}", shown.estimate.measured_mm[0]),
        format!("{d1:.6}"),
        "row 4's reading is on screen"
    );

    press(&mut app, KeyCode::Char(' '));
    assert!(!app.paused());
    feed_to_end(&mut app);
    let replayed = only_log(&logs);
    let stamps: Vec<&str> = replayed.iter().map(|r| r["timestamp"].as_str()).collect();
    let want: Vec<&str> = source
        .iter()
        .enumerate()
        .filter(|(i, _)| !(5..8).contains(i))
        .map(|(_, r)| r["timestamp"].as_str())
        .collect();
    assert_eq!(
        stamps, want,
        "every row once, in order, but the skipped 6-8"
    );
    assert_eq!(
        app.message().unwrap().text,
        "replay finished: 40 rows, 37 in the new log, 3 skipped by seeking"
    );
    assert!(
        app.messages()
            .iter()
            .any(|(_, m)| m.text.contains("rows 6-8 skipped"))
    );
}

#[test]
fn the_replay_keys_are_in_the_help_bar_and_overlay_only_while_a_replay_runs() {
    let dir = TempDir::new("replay-keys");
    let log = recorded(&dir.path().join("rec"), 5, 0.05);
    let mut plain = app("single-3", &dir.path().join("a"));
    press(&mut plain, KeyCode::Esc);
    let keys: Vec<&str> = plain.active_keys().iter().map(|k| k.key).collect();
    assert!(!keys.contains(&"[/]") && !keys.contains(&"."), "{keys:?}");
    press(&mut plain, KeyCode::Char('?'));
    assert!(!screen(&plain, 120, 40).contains("seek 10 %"));

    let mut app = replaying(&dir.path().join("b"), &log, 1.0);
    press(&mut app, KeyCode::Esc);
    let hints = app.active_keys();
    let keys: Vec<(&str, &str)> = hints.iter().map(|k| (k.key, k.action)).collect();
    assert_eq!(
        keys[..4],
        [
            ("space", "pause replay"),
            (".", "step"),
            (",", "step back"),
            ("[/]", "seek 10 %")
        ],
        "first in the help bar"
    );
    assert!(!keys.contains(&("space", "pause display")), "{keys:?}");
    let bar = screen(&app, 80, 24);
    assert!(
        bar.contains("space pause replay") && bar.contains("[/] seek 10 %"),
        "{bar}"
    );
    press(&mut app, KeyCode::Char('?'));
    let help = screen(&app, 80, 24);
    assert!(
        help.contains("Replay") && help.contains("[/] seek 10 %"),
        "{help}"
    );
    // space is listed once, with what it does in a replay (issue 26: it was listed twice).
    let help = screen(&app, 120, 40);
    assert_eq!(help.matches("space").count(), 1, "{help}");
    assert!(
        help.contains("pause replay") && !help.contains("pause display"),
        "{help}"
    );
}

fn demo_sample(line_no: u64, demo: &mut DemoGenerator) -> Event {
    let r = demo.reading(1.7 * line_no as f64);
    Event::Source(SourceEvent::Sample {
        received: OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap()
            + time::Duration::milliseconds(line_no as i64),
        line_no,
        sample: Sample {
            device_time: None,
            values: r.measured_mm,
            received_each: Vec::new(),
        },
        applied_n: Some(r.tensions_n),
    })
}

#[test]
fn calibration_reports_progress_finishes_and_a_stream_is_logged_meanwhile() {
    let dir = TempDir::new("calibrate-thread");
    let mut app = app("single-3", dir.path());
    assert!(
        app.start_source(LiveSpec::Demo { rate_hz: 50.0 })
            .source()
            .is_some()
    );
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 11);
    for k in 1..=12 {
        app.handle(demo_sample(k, &mut demo));
    }
    app.process_source(None);
    assert_eq!(app.log_rows(), 12);

    press(&mut app, KeyCode::Char('k'));
    // First the parameters to fit (mu, stiffness and the offsets checked), then Enter.
    assert!(
        matches!(app.mode(), Mode::CalibrateSetup(_)),
        "{:?}",
        app.mode()
    );
    let mut effects = app.on_key(key(KeyCode::Enter));
    assert!(matches!(app.mode(), Mode::Calibration));
    assert_eq!(app.calibrating().unwrap().rows, 12);
    let job = effects.take_calibration().unwrap().spawn().unwrap();
    // The stream goes on being logged while the calibration runs.
    for k in 13..=17 {
        app.handle(demo_sample(k, &mut demo));
    }
    app.process_source(None);
    assert_eq!(app.log_rows(), 17);
    assert!(matches!(app.mode(), Mode::Calibration));

    let mut steps = 0;
    let mut last_chi2: Option<f64> = None;
    let mut saw_progress_on_screen = false;
    loop {
        let (id, report) = job
            .reports()
            .recv_timeout(std::time::Duration::from_secs(120))
            .expect("the calibration reports within two minutes");
        let done = matches!(report, CalibrationReport::Done(_));
        if let CalibrationReport::Step { iteration, chi2 } = &report {
            assert_eq!(*iteration, steps, "the start (0), then each step in order");
            assert!(chi2.is_finite() && *chi2 >= 0.0);
            // chi2 only goes down.
            assert!(
                last_chi2.is_none_or(|c| *chi2 < c),
                "{chi2} after {last_chi2:?}"
            );
            last_chi2 = Some(*chi2);
            steps += 1;
        }
        app.calibration_report(id, report);
        if !done && app.calibrating().and_then(|r| r.step).is_some() {
            let s = screen(&app, 120, 40);
            assert!(s.contains("Calibrating from 12 rows"), "{s}");
            saw_progress_on_screen |= s.contains("iteration 1, chi2");
        }
        if done {
            break;
        }
    }
    assert!(steps >= 2 && saw_progress_on_screen);
    assert!(app.calibrating().is_none());
    let c = app.calibrated().expect("the calibration's result");
    assert_eq!(c.calibration.rows, 12);
    assert_eq!(c.calibration.iterations + 1, steps);
    assert_eq!(c.calibration.after.chi2, last_chi2.unwrap());
    // The RMS left (chi2 is weighed by the sigma before and after, which differ).
    let sum_sq = |v: &[f64]| v.iter().map(|r| r * r).sum::<f64>();
    assert!(sum_sq(&c.calibration.after.rms_mm) <= sum_sq(&c.calibration.before.rms_mm));
    assert!(screen(&app, 120, 40).contains("Calibration from 12 rows"));
}

#[test]
fn esc_cancels_a_running_calibration_and_its_result_is_discarded() {
    let dir = TempDir::new("calibrate-cancel");
    let log = recorded(&dir.path().join("rec"), 14, 0.05);
    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    feed_to_end(&mut app);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('k'));
    let mut effects = app.on_key(key(KeyCode::Enter));
    assert_eq!(app.calibrating().unwrap().rows, 14);
    let s = screen(&app, 120, 40);
    assert!(
        s.contains("Calibrating from 14 rows") && s.contains("Esc cancels"),
        "{s}"
    );
    let request = effects.take_calibration().unwrap();
    press(&mut app, KeyCode::Esc);
    assert!(app.calibrating().is_none());
    assert!(matches!(app.mode(), Mode::Normal));
    assert_eq!(
        app.message().unwrap().text,
        "calibration cancelled: its result is discarded, nothing written"
    );
    // The run sees the flag and stops without a result; its late reports change nothing.
    let (tx, rx) = std::sync::mpsc::channel();
    request.run(tx);
    let reports: Vec<(u64, CalibrationReport)> = rx.try_iter().collect();
    match &reports.last().unwrap().1 {
        CalibrationReport::Done(result) => {
            assert!(
                matches!(**result, Err(CalibrateError::Cancelled)),
                "{result:?}"
            )
        }
        other => panic!("the last report is not the end: {other:?}"),
    }
    for (id, report) in reports {
        app.calibration_report(id, report);
    }
    assert!(app.calibrated().is_none());
    assert!(matches!(app.mode(), Mode::Normal));
    let calibrated = std::fs::read_dir(&logs)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("calibrated")
        })
        .count();
    assert_eq!(calibrated, 0, "no calibrated profile is written");
}

#[test]
fn the_main_loop_runs_a_replay_and_a_calibration_to_their_end_with_the_screen_drawn() {
    let dir = TempDir::new("replay-loop");
    let log = recorded(&dir.path().join("rec"), 12, 0.05);
    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    // No input at all: the loop feeds the replay to its end, then stops.
    let (tx, rx) = std::sync::mpsc::channel::<Event>();
    drop(tx);
    run_loop(&mut terminal, &mut app, &rx).unwrap();
    assert_eq!(read_csv(&logs_in(&logs)[0]).len(), 12);
    assert!(app.live().unwrap().replay().unwrap().finished());

    // k: the loop starts the calibration on its thread and hands its reports to the app.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('k'));
    let effects = app.on_key(key(KeyCode::Enter));
    assert!(app.calibrating().is_some());
    let (tx, rx) = std::sync::mpsc::channel::<Event>();
    drop(tx);
    // The request is the loop's: moved into it with the effects of the Enter.
    run_loop_with(&mut terminal, &mut app, &rx, effects).unwrap();
    assert!(app.calibrating().is_none());
    assert_eq!(app.calibrated().unwrap().calibration.rows, 12);
}

#[test]
fn a_tare_during_a_replay_is_noted_on_its_one_row_beside_the_recorded_notes() {
    let dir = TempDir::new("replay-tare");
    let log = recorded(&dir.path().join("rec"), 15, 0.05);
    let logs = dir.path().join("logs");
    let mut app = replaying(&logs, &log, 1e6);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char(' '));
    press(&mut app, KeyCode::Char('.'));
    crate::support::tare_anyway(&mut app, 'z');
    for _ in 0..4 {
        press(&mut app, KeyCode::Char('.'));
    }
    let rows = only_log(&logs);
    assert_eq!(rows.len(), 5);
    assert!(
        rows[1]["note"].starts_with("tare unloaded: reading "),
        "{}",
        rows[1]["note"]
    );
    assert_eq!(
        rows[3]["note"], "event 3, weight added",
        "the recorded note, no tare"
    );
    assert_eq!(rows[2]["note"], "");
    let said = app
        .messages()
        .iter()
        .filter(|(_, m)| m.text.ends_with("(in the log)"))
        .count();
    assert_eq!(said, 1, "the tare is said once, on its row");
}

/// `src/stream/replay.rs`, unit by unit.
mod replay {
    use cablescope::session::Recording;
    use cablescope::stream::replay::*;
    use std::time::Duration;

    /// A recorded log of `n` rows 0.1 s apart, read back (`tag` names its file).
    fn recording(tag: &str, n: usize) -> Recording {
        let path = std::env::temp_dir().join(format!(
            "cablescope-replay-{tag}-{}.csv",
            std::process::id()
        ));
        let rows: String = (0..n)
            .map(|i| format!("{},0,0,0\n", i as f64 * 0.1))
            .collect();
        std::fs::write(&path, format!("elapsed_s,d1,d2,d3\n{rows}")).unwrap();
        let recording = cablescope::session::read_recording(
            &path,
            &cablescope::session::Columns::sensing_only(3, 3, 12),
        )
        .unwrap();
        // The recording keeps the file open; these tests read no row.
        std::fs::remove_file(&path).unwrap();
        assert_eq!(recording.len(), n);
        recording
    }

    #[test]
    fn rows_are_due_at_the_recorded_pace_times_the_speed() {
        let mut r = Replay::new(recording("pace", 3), 2.0);
        let t0 = Duration::from_secs(10);
        assert_eq!(r.due(t0), Some(0));
        r.advance();
        // Row 2 was recorded 0.1 s after row 1: due 50 ms later at speed 2.
        assert_eq!(r.due(t0 + Duration::from_millis(49)), None);
        assert_eq!(r.due(t0 + Duration::from_millis(50)), Some(1));
    }

    #[test]
    fn a_paused_replay_feeds_nothing_and_resumes_at_once() {
        let mut r = Replay::new(recording("pause", 3), 1.0);
        let t0 = Duration::from_secs(1);
        r.due(t0);
        r.advance();
        assert!(r.toggle_pause(t0));
        assert_eq!(r.due(t0 + Duration::from_secs(60)), None);
        assert!(!r.toggle_pause(t0 + Duration::from_secs(60)));
        assert_eq!(r.due(t0 + Duration::from_secs(60)), Some(1));
    }

    #[test]
    fn seeking_forward_skips_rows_and_back_does_not_log_again() {
        let mut r = Replay::new(recording("seek", 40), 1.0);
        let now = Duration::ZERO;
        for _ in 0..5 {
            assert!(r.advance().unwrap().log);
        }
        // Row 5 shown; 10 % of 40 rows is 4: row 9 next, rows 6..8 skipped.
        let jump = r.jump_to(r.seek_target(1), now);
        assert_eq!(jump.to, 9);
        assert_eq!(jump.skipped, Some(6..=8));
        assert_eq!(
            r.advance(),
            Some(Fed {
                index: 8,
                log: true
            })
        );
        assert_eq!(r.position(), 9);
        let back = r.jump_to(r.seek_target(-1), now);
        assert_eq!((back.to, back.skipped), (5, None));
        let again: Vec<bool> = (0..5).map(|_| r.advance().unwrap().log).collect();
        // Rows 5..8 are logged or skipped already; row 9 was logged: none of them again.
        assert_eq!(again, [false, false, false, false, false]);
        assert_eq!(
            r.advance(),
            Some(Fed {
                index: 9,
                log: true
            })
        );
        assert_eq!((r.logged(), r.skipped()), (7, 3));
    }
}
